// The lightmap bake (renderer/lightmap_bake.h) and its cache
// (renderer/lightmap_cache.h) on tiny worlds at coarse texels.

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "core/files.h"
#include "core/hash.h"
#include "renderer/light_baking.h"
#include "renderer/lightmap_bake.h"
#include "renderer/lightmap_cache.h"
#include "tests/test_util.h"
#include "worlds/scene_mesh.h"
#include "worlds/world_loader.h"

namespace monofrontier::renderer {
namespace {

using monofrontier::testing::TempDir;
using worlds::ClassId;

struct Baked {
  worlds::World world;
  worlds::SceneMesh mesh;
  Lightmap lightmap;
};

worlds::World Load(const std::string& yaml) {
  auto world = worlds::LoadWorldFromString(yaml, "test.yaml");
  EXPECT_TRUE(world.ok()) << world.error().message;
  return world.ok() ? *world : worlds::World{};
}

BakeSettings Coarse() {
  BakeSettings s;
  s.texel_m = 0.1;
  s.light_samples = 8;
  s.gather_samples = 16;
  s.threads = 2;
  return s;
}

Baked Bake(const std::string& yaml, const BakeSettings& settings = Coarse()) {
  Baked b;
  b.world = Load(yaml);
  auto mesh = worlds::BuildSceneMesh(b.world);
  EXPECT_TRUE(mesh.ok());
  if (mesh.ok()) b.mesh = *mesh;
  auto lightmap = BakeLightmap(b.world, b.mesh, settings);
  EXPECT_TRUE(lightmap.ok()) << lightmap.error().message;
  if (lightmap.ok()) b.lightmap = *lightmap;
  return b;
}

// The baked light at plan point (x, y) of the first batch of class `id`
// facing `normal_z` (floor: +1), read as the renderer does: the corner uvs
// of the triangle holding the point, interpolated, nearest texel.
Eigen::Vector3d LightAt(const Baked& b, ClassId id, double x, double y) {
  for (size_t bi = 0; bi < b.mesh.batches.size(); ++bi) {
    const worlds::MeshBatch& batch = b.mesh.batches[bi];
    if (batch.class_id != id) continue;
    for (size_t t = 0; t + 2 < batch.indices.size(); t += 3) {
      Eigen::Vector2d p[3];
      for (int k = 0; k < 3; ++k) {
        const float* q = batch.vertices[batch.indices[t + k]].position;
        p[k] = {q[0], q[1]};
      }
      const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
        return u.x() * v.y() - u.y() * v.x();
      };
      const double area = cross(p[1] - p[0], p[2] - p[0]);
      if (std::abs(area) < 1e-12) continue;
      const Eigen::Vector2d q(x, y);
      const double w1 = cross(q - p[0], p[2] - p[0]) / area;
      const double w2 = cross(p[1] - p[0], q - p[0]) / area;
      const double w0 = 1 - w1 - w2;
      if (w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9) continue;
      const std::vector<float>& uv = b.lightmap.layout.corner_uv[bi];
      const size_t c = t / 3 * 6;
      const double u = w0 * uv[c] + w1 * uv[c + 2] + w2 * uv[c + 4];
      const double v = w0 * uv[c + 1] + w1 * uv[c + 3] + w2 * uv[c + 5];
      const int i = std::clamp(static_cast<int>(u * b.lightmap.layout.width), 0,
                               b.lightmap.layout.width - 1);
      const int j = std::clamp(static_cast<int>(v * b.lightmap.layout.height), 0,
                               b.lightmap.layout.height - 1);
      const float* texel = &b.lightmap.texels[3 * (static_cast<size_t>(j) * b.lightmap.layout.width + i)];
      return {texel[0], texel[1], texel[2]};
    }
  }
  ADD_FAILURE() << "no " << worlds::ClassName(id) << " at (" << x << ", " << y << ")";
  return Eigen::Vector3d::Zero();
}

// A 3 x 2 m room, 2.5 m high, closed by four walls and a ceiling.
std::string Room(const std::string& extra, const std::string& lighting,
                 const std::string& ceiling_material = "paint") {
  return "name: room\n"
         "materials:\n"
         "  paint: {kind: painted, color: [0.8, 0.8, 0.8]}\n"
         "  red: {kind: painted, color: [0.9, 0.1, 0.1]}\n"
         "  black: {kind: painted, color: [0, 0, 0]}\n"
         "  panel: {kind: painted, color: [0.8, 0.8, 0.8], emission: [1, 1, 1]}\n"
         "walls:\n"
         "  - {name: box, points: [[0, 0], [3, 0], [3, 2], [0, 2]], closed: true,\n"
         "     thickness: 0.1, height: 2.5, material: paint}\n" +
         extra + "lighting:\n" + lighting + "floor: {material: paint}\n" +
         "ceiling: {height: 2.5, material: " + ceiling_material + "}\n" +
         "start: {x: 1, y: 1}\n";
}

TEST(LightmapBake, EveryCornerLandsInTheAtlas) {
  const Baked b = Bake(Room("", "  lights: [{type: point, position: [1.5, 1, 2.3]}]\n"));
  ASSERT_EQ(b.lightmap.layout.corner_uv.size(), b.mesh.batches.size());
  EXPECT_EQ(b.lightmap.texels.size(),
            3u * b.lightmap.layout.width * b.lightmap.layout.height);
  for (size_t bi = 0; bi < b.mesh.batches.size(); ++bi) {
    const std::vector<float>& uv = b.lightmap.layout.corner_uv[bi];
    EXPECT_EQ(uv.size(), b.mesh.batches[bi].indices.size() * 2);
    for (const float x : uv) {
      EXPECT_GT(x, 0.0f);
      EXPECT_LT(x, 1.0f);
    }
  }
}

TEST(LightmapBake, SameBytesForAnyThreadCount) {
  const std::string yaml =
      Room("desks: [{center: [1.5, 1], width: 0.8, depth: 0.5, material: red}]\n",
           "  ambient: 0.1\n"
           "  bounces: 4\n"
           "  lights: [{type: point, position: [1.5, 1, 2.3], radius: 0.2}]\n");
  BakeSettings one = Coarse(), three = Coarse();
  one.threads = 1;
  three.threads = 3;
  const Baked a = Bake(yaml, one), b = Bake(yaml, three);
  ASSERT_EQ(a.lightmap.texels.size(), b.lightmap.texels.size());
  EXPECT_EQ(std::memcmp(a.lightmap.texels.data(), b.lightmap.texels.data(),
                        a.lightmap.texels.size() * sizeof(float)),
            0);
  EXPECT_EQ(a.lightmap.layout.corner_uv, b.lightmap.layout.corner_uv);
}

// Floor and a black desk (nothing bounces, no ambient): the floor's light
// is the direct light alone. Along a line out of the desk's shadow, the
// share of the unshadowed light goes from 0 to 1 in one texel with a point
// light and over several with a light of 0.4 m radius.
// A 6 x 6 m floor without walls or ceiling under one light 2 m above its
// centre, of `radius`; `desk` (a YAML line or "") stands on it.
std::string OpenFloor(const std::string& desk, double radius) {
  return "name: open\n"
         "materials:\n"
         "  black: {kind: painted, color: [0, 0, 0]}\n" +
         desk +
         "lighting:\n"
         "  ambient: 0\n"
         "  lights: [{type: point, position: [0, 0, 2.0], range: 20, radius: " +
         std::to_string(radius) +
         "}]\n"
         "floor: {polygon: [[-3, -3], [3, -3], [3, 3], [-3, 3]]}\n"
         "ceiling: {enabled: false}\n"
         "start: {x: 2.5, y: 2.5}\n";
}

// A black 1 m cube of a desk at the centre (nothing bounces off it).
const std::string kBlackDesk =
    "desks: [{center: [0, 0], width: 1.0, depth: 1.0, height: 1.0, style: panels, "
    "material: black}]\n";

TEST(LightmapBake, LightRadiusMakesSoftShadows) {
  BakeSettings settings = Coarse();
  settings.light_samples = 64;
  const Baked hard = Bake(OpenFloor(kBlackDesk, 0.0), settings);
  const Baked soft = Bake(OpenFloor(kBlackDesk, 0.4), settings);
  const Baked open = Bake(OpenFloor("", 0.4), settings);
  int hard_partial = 0, soft_partial = 0;
  for (double x = 0.05; x < 2.9; x += 0.1) {
    const double full = LightAt(open, ClassId::kFloor, x, 0.05).x();
    ASSERT_GT(full, 0.0);
    const double h = LightAt(hard, ClassId::kFloor, x, 0.05).x() / full;
    const double s = LightAt(soft, ClassId::kFloor, x, 0.05).x() / full;
    hard_partial += h > 0.05 && h < 0.95;
    soft_partial += s > 0.05 && s < 0.95;
  }
  EXPECT_EQ(LightAt(hard, ClassId::kFloor, 0.05, 0.05).x(), 0.0);  // under the desk
  EXPECT_LE(hard_partial, 1);
  EXPECT_GE(soft_partial, 3);
}

// No lights, ambient 1: the light is the share of rays that travel farther
// than ao_distance_m, lowest in the corners.
TEST(LightmapBake, AmbientOcclusionDarkensCorners) {
  const Baked b = Bake(Room("", "  ambient: 1.0\n  lights: []\n"));
  const double centre = LightAt(b, ClassId::kFloor, 1.5, 1.0).x();
  const double edge = LightAt(b, ClassId::kFloor, 1.5, 0.1).x();
  const double corner = LightAt(b, ClassId::kFloor, 0.1, 0.1).x();
  EXPECT_GT(centre, 0.9);
  EXPECT_LE(centre, 1.0 + 1e-6);
  EXPECT_LT(edge, centre - 0.1);
  EXPECT_LT(corner, edge - 0.05);
}

// No lights, no ambient: an emissive ceiling lights the floor through the
// bounce; a plain one leaves it black.
TEST(LightmapBake, EmissiveSurfacesAreSources) {
  const Baked lit = Bake(Room("", "  ambient: 0\n  lights: []\n", "panel"));
  const Baked dark = Bake(Room("", "  ambient: 0\n  lights: []\n", "paint"));
  EXPECT_GT(LightAt(lit, ClassId::kFloor, 1.5, 1.0).x(), 0.1);
  EXPECT_EQ(LightAt(dark, ClassId::kFloor, 1.5, 1.0), Eigen::Vector3d::Zero());
}

// A red wall tints the floor through the bounce; a grey one does not.
TEST(LightmapBake, DiffuseBounceBleedsColour) {
  const std::string red_wall =
      "  - {name: red, points: [[0.1, 0.06], [2.9, 0.06]], thickness: 0.02, height: 2.5,\n"
      "     material: red}\n";
  std::string yaml = Room("", "  ambient: 0\n  lights: [{type: point, position: [1.5, 1, 2.3]}]\n");
  yaml.replace(yaml.find("     thickness: 0.1, height: 2.5, material: paint}\n"),
               std::string("     thickness: 0.1, height: 2.5, material: paint}\n").size(),
               "     thickness: 0.1, height: 2.5, material: paint}\n" + red_wall);
  const Baked b = Bake(yaml);
  std::string grey_yaml = yaml;
  grey_yaml.replace(grey_yaml.find("     material: red}"), 19, "     material: paint}");
  const Baked grey = Bake(grey_yaml);
  const Eigen::Vector3d red_room = LightAt(b, ClassId::kFloor, 1.5, 0.25);
  const Eigen::Vector3d grey_room = LightAt(grey, ClassId::kFloor, 1.5, 0.25);
  EXPECT_GT(red_room.x() / red_room.y(), 1.05);
  EXPECT_NEAR(grey_room.x() / grey_room.y(), 1.0, 1e-6);
}

// A light inside its own fixture still lights the room: fixtures are left
// out of the ray-traced scene.
TEST(LightmapBake, FixturesDoNotShadowTheirLight) {
  const Baked b = Bake(Room("",
                            "  ambient: 0\n"
                            "  lights:\n"
                            "    - {type: point, position: [1.5, 1, 2.4], radius: 0.05,\n"
                            "       fixture: {size: [0.6, 0.6], depth: 0.2}}\n"));
  const Eigen::Vector3d floor = LightAt(b, ClassId::kFloor, 1.5, 1.0);
  worlds::Light light = b.world.lighting.lights[0];
  // Directly below: about the unshadowed direct light (plus a small bounce).
  const double direct = PointLightFalloff(light, 2.4 * 2.4);
  EXPECT_GT(floor.x(), 0.9 * direct);
}

// The furnace: a closed room whose every surface has albedo rho and emits
// E, no lights, no ambient. Every gather ray then sees the same light, so
// the bake has no noise and its answer is exact: after K bounces the light
// factor is E (rho + rho^2 + ... + rho^K), everywhere.
std::string Furnace(int bounces, const std::string& floor_material = "glow") {
  return "name: furnace\n"
         "materials:\n"
         "  glow: {kind: painted, color: [0.5, 0.5, 0.5], emission: [1, 1, 1]}\n"
         "  glossy: {kind: painted, color: [0.5, 0.5, 0.5], emission: [1, 1, 1], specular: 0.2}\n"
         "walls:\n"
         "  - {name: box, points: [[0, 0], [3, 0], [3, 2], [0, 2]], closed: true,\n"
         "     thickness: 0.1, height: 2.5, material: glow}\n"
         "lighting:\n"
         "  ambient: 0\n"
         "  bounces: " + std::to_string(bounces) + "\n"
         "  lights: []\n"
         "floor: {material: " + floor_material + "}\n"
         "ceiling: {height: 2.5, material: glow}\n"
         "start: {x: 1, y: 1}\n";
}

double FurnaceAnswer(int bounces, double rho = 0.5) {
  double sum = 0, power = 1;
  for (int k = 1; k <= bounces; ++k) sum += (power *= rho);
  return sum;
}

TEST(LightmapBake, BouncesConvergeToTheFurnaceAnswer) {
  for (const int bounces : {1, 2, 3, 12}) {
    SCOPED_TRACE("bounces " + std::to_string(bounces));
    const Baked b = Bake(Furnace(bounces));
    ASSERT_EQ(b.world.lighting.bounces, bounces);
    for (const auto& [x, y] : {std::pair{1.5, 1.0}, {0.15, 0.15}, {2.85, 1.85}}) {
      const Eigen::Vector3d f = LightAt(b, ClassId::kFloor, x, y);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(f[a], FurnaceAnswer(bounces), 1e-5) << x << ", " << y;
    }
  }
  // 12 bounces leave 0.5^12 of the infinite series' light (rho / (1 - rho) = 1).
  EXPECT_NEAR(FurnaceAnswer(12), 1.0 - std::pow(0.5, 12), 1e-12);
}

// A glossy floor in the furnace reflects its surroundings: specular times
// the light arriving from them, over its albedo (the shader multiplies the
// lightmap by the albedo). What it passes on to the walls is unchanged.
TEST(LightmapBake, GlossyMaterialsReflectTheirSurroundings) {
  const Baked matte = Bake(Furnace(3));
  const Baked glossy = Bake(Furnace(3, "glossy"));
  const double f = FurnaceAnswer(3);
  EXPECT_NEAR(LightAt(matte, ClassId::kFloor, 1.5, 1.0).x(), f, 1e-5);
  EXPECT_NEAR(LightAt(glossy, ClassId::kFloor, 1.5, 1.0).x(), f * (1 + 0.2 / 0.5), 1e-5);
  EXPECT_NEAR(LightAt(glossy, ClassId::kCeiling, 1.5, 1.0).x(), f, 1e-5);
}

// The shadow probes skip the rays whose answer they predict: with no
// occluder every texel is the same bytes as tracing every sample. Beside a
// desk (a penumbra about 0.8 m wide) the texels whose probes all agree
// while some other sample does not differ: by less than a tenth of the
// peak light, a hundredth on average over the lit texels.
TEST(LightmapBake, ShadowProbesSkipOnlyTheRaysTheyPredict) {
  BakeSettings every = Coarse(), probed = Coarse();
  every.light_samples = probed.light_samples = 16;
  every.shadow_probes = 0;
  probed.shadow_probes = 4;
  const std::string open = OpenFloor("", 0.4), desk = OpenFloor(kBlackDesk, 0.4);
  EXPECT_EQ(Bake(open, every).lightmap.texels, Bake(open, probed).lightmap.texels);
  const Baked a = Bake(desk, every), b = Bake(desk, probed);
  ASSERT_EQ(a.lightmap.texels.size(), b.lightmap.texels.size());
  size_t lit = 0, same = 0;
  double peak = 0, worst = 0, sum = 0;
  for (size_t i = 0; i < a.lightmap.texels.size(); i += 3) {
    peak = std::max(peak, double{a.lightmap.texels[i]});
    if (a.lightmap.texels[i] <= 0 && b.lightmap.texels[i] <= 0) continue;
    ++lit;
    same += a.lightmap.texels[i] == b.lightmap.texels[i];
    const double d = std::abs(double{a.lightmap.texels[i]} - b.lightmap.texels[i]);
    worst = std::max(worst, d);
    sum += d;
  }
  ASSERT_GT(lit, 1000u);
  EXPECT_GT(static_cast<double>(same) / lit, 0.5) << same << " of " << lit;
  EXPECT_LT(same, lit);  // the desk does cast a penumbra the probes see
  EXPECT_LT(worst, 0.1 * peak) << worst / peak;
  EXPECT_LT(sum / lit, 0.01 * peak) << sum / lit / peak;
}

TEST(BakeSettings, Check) {
  BakeSettings s;
  EXPECT_TRUE(s.Check().ok());
  s.texel_m = 0.001;
  EXPECT_EQ(s.Check().error().message, "bake.texel_m: must be in [0.01, 1] m, got 0.001");
  s = BakeSettings{};
  s.gather_samples = 0;
  EXPECT_EQ(s.Check().error().message, "bake.gather_samples: must be in 1..1024, got 0");
  s = BakeSettings{};
  s.shadow_probes = 65;
  EXPECT_EQ(s.Check().error().message, "bake.shadow_probes: must be in 0..64, got 65");
}

TEST(LightmapBake, TexelLimitIsAnError) {
  BakeSettings s = Coarse();
  s.max_texels = 100;
  const worlds::World world = Load(Room("", "  lights: []\n"));
  auto mesh = worlds::BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  auto r = BakeLightmap(world, *mesh, s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("lightmap: "), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("raise bake.texel_m"), std::string::npos);
}

// ---- cache -----------------------------------------------------------------

const std::string kCacheWorld = Room("", "  lights: [{type: point, position: [1.5, 1, 2.3]}]\n");

struct Cached {
  worlds::World world;
  worlds::SceneMesh mesh;
};

Cached CacheInputs(const std::string& yaml = kCacheWorld) {
  Cached c;
  c.world = Load(yaml);
  c.mesh = *worlds::BuildSceneMesh(c.world);
  return c;
}

TEST(LightmapCache, SecondLoadComesFromTheCache) {
  TempDir dir;
  const Cached c = CacheInputs();
  auto first = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(first->source, LightmapSource::kBaked);
  EXPECT_TRUE(std::filesystem::exists(first->path));
  auto second = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->source, LightmapSource::kCache);
  EXPECT_EQ(second->path, first->path);
  EXPECT_EQ(second->lightmap.texels, first->lightmap.texels);
  EXPECT_EQ(second->lightmap.layout.corner_uv, first->lightmap.layout.corner_uv);
}

TEST(LightmapCache, CorruptEntryIsRebuilt) {
  TempDir dir;
  const Cached c = CacheInputs();
  auto first = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(first.ok());
  std::string bytes = *ReadFile(first->path);
  bytes[bytes.size() / 2] ^= 0x55;
  ASSERT_TRUE(WriteFileAtomic(first->path, bytes).ok());
  auto second = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->source, LightmapSource::kRebuiltCorrupt);
  EXPECT_EQ(second->reason, "corrupt: checksum mismatch");
  EXPECT_EQ(second->lightmap.texels, first->lightmap.texels);
  // Truncated.
  ASSERT_TRUE(WriteFileAtomic(first->path, bytes.substr(0, 12)).ok());
  auto third = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->source, LightmapSource::kRebuiltCorrupt);
  EXPECT_EQ(third->reason, "corrupt: not a lightmap file or truncated");
  // The rebuilt entry is whole again.
  auto fourth = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(fourth.ok());
  EXPECT_EQ(fourth->source, LightmapSource::kCache);
}

TEST(LightmapCache, StaleEntryIsRebuilt) {
  TempDir dir;
  const Cached c = CacheInputs();
  auto first = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(first.ok());
  const uint64_t key = LightmapKey(c.world, c.mesh, Coarse());
  // Another key's bytes under this key's name.
  ASSERT_TRUE(WriteFileAtomic(first->path, EncodeLightmap(first->lightmap, key ^ 1)).ok());
  auto second = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->source, LightmapSource::kRebuiltStale);
  EXPECT_EQ(second->reason, "stale: another key");
  // An older format version (with a valid checksum).
  std::string bytes = EncodeLightmap(first->lightmap, key);
  bytes.resize(bytes.size() - 8);
  const uint32_t old_version = 0;
  std::memcpy(&bytes[10], &old_version, 4);
  Fnv1a h;
  h.Add(bytes.data(), bytes.size());
  const uint64_t sum = h.value();
  bytes.append(reinterpret_cast<const char*>(&sum), 8);
  ASSERT_TRUE(WriteFileAtomic(first->path, bytes).ok());
  auto third = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->source, LightmapSource::kRebuiltStale);
  EXPECT_EQ(third->reason, "stale: format version 0, expected 2");
  // An atlas of another size.
  Lightmap other = first->lightmap;
  other.layout.width += 1;
  other.texels.resize(other.texels.size() + 3 * other.layout.height);
  EXPECT_EQ(DecodeLightmap(EncodeLightmap(other, key), key, first->lightmap.layout).error().message,
            "stale: atlas " + std::to_string(other.layout.width) + " x " +
                std::to_string(other.layout.height) + ", the mesh gives " +
                std::to_string(first->lightmap.layout.width) + " x " +
                std::to_string(first->lightmap.layout.height));
}

TEST(LightmapCache, KeyFollowsWhatTheBakeReads) {
  const Cached c = CacheInputs();
  const uint64_t key = LightmapKey(c.world, c.mesh, Coarse());
  BakeSettings threads = Coarse();
  threads.threads = 7;
  EXPECT_EQ(LightmapKey(c.world, c.mesh, threads), key);
  BakeSettings texel = Coarse();
  texel.texel_m = 0.2;
  EXPECT_NE(LightmapKey(c.world, c.mesh, texel), key);
  BakeSettings gather = Coarse();
  gather.gather_samples += 1;
  EXPECT_NE(LightmapKey(c.world, c.mesh, gather), key);
  BakeSettings probes = Coarse();
  probes.shadow_probes = 0;
  EXPECT_NE(LightmapKey(c.world, c.mesh, probes), key);
  worlds::World bounces = c.world;
  bounces.lighting.bounces = 12;
  EXPECT_NE(LightmapKey(bounces, c.mesh, Coarse()), key);
  worlds::World brighter = c.world;
  brighter.lighting.lights[0].intensity = 2.0;
  EXPECT_NE(LightmapKey(brighter, c.mesh, Coarse()), key);
  worlds::World radius = c.world;
  radius.lighting.lights[0].radius = 0.1;
  EXPECT_NE(LightmapKey(radius, c.mesh, Coarse()), key);
  // Geometry: a wider room (a parameter or jitter changes the triangles).
  const Cached wider = CacheInputs(
      Room("", "  lights: [{type: point, position: [1.5, 1, 2.3]}]\n").replace(
          kCacheWorld.find("[3, 0], [3, 2]"), 14, "[3.1, 0], [3.1, 2]"));
  EXPECT_NE(LightmapKey(wider.world, wider.mesh, Coarse()), key);
}

TEST(LightmapCache, ParallelWorkersShareOneEntry) {
  TempDir dir;
  const Cached c = CacheInputs();
  std::vector<Result<LightmapLoad>> results(4, Error{"not run"});
  std::vector<std::thread> workers;
  for (size_t i = 0; i < results.size(); ++i) {
    workers.emplace_back([&, i] {
      BakeSettings s = Coarse();
      s.threads = 1;
      results[i] = LoadOrBakeLightmap(c.world, c.mesh, s, dir.path());
    });
  }
  for (std::thread& t : workers) t.join();
  for (const auto& r : results) {
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->lightmap.texels, results[0]->lightmap.texels);
  }
  // One complete entry, no temporary files left behind.
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    files.push_back(e.path().filename().string());
  }
  ASSERT_EQ(files.size(), 1u);
  auto again = LoadOrBakeLightmap(c.world, c.mesh, Coarse(), dir.path());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->source, LightmapSource::kCache);
}

}  // namespace
}  // namespace monofrontier::renderer
