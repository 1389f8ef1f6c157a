// The world format's architectural detail and realism keys (worlds/README.md
// "Architectural detail"): skirting boards, door architraves, ceiling light
// fixtures, glossy and emissive materials, light radius, lighting model.

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "tests/test_util.h"
#include "worlds/scene_mesh.h"
#include "worlds/world_loader.h"

namespace monofrontier::worlds {
namespace {

using monofrontier::testing::SourcePath;

std::string LoadError(const std::string& yaml) {
  Result<World> result = LoadWorldFromString(yaml, "test.yaml");
  return result.ok() ? "<loaded>" : result.error().message;
}

World LoadOk(const std::string& yaml) {
  Result<World> result = LoadWorldFromString(yaml, "test.yaml");
  EXPECT_TRUE(result.ok()) << result.error().message;
  return result.ok() ? *result : World{};
}

// A 4 m straight wall with a door at 2 m (0.9 wide, 5 cm casing).
const std::string kWallWithDoor =
    "name: t\n"
    "materials:\n"
    "  paint: {kind: painted}\n"
    "  white: {kind: painted, color: [0.9, 0.9, 0.9]}\n"
    "walls:\n"
    "  - name: w\n"
    "    points: [[0, 0], [4, 0]]\n"
    "    thickness: 0.1\n"
    "    material: paint\n"
    "doors:\n"
    "  - {wall: w, offset: 2.0, width: 0.9, height: 2.0, frame_width: 0.05}\n"
    "floor: {polygon: [[-1, -2], [5, -2], [5, 2], [-1, 2]]}\n"
    "start: {x: 1, y: 1}\n";

TEST(WorldDetail, OldFilesLoadWithoutDetail) {
  for (const char* name : {"corridor_t", "corridor_l", "door_open", "door_closed", "desk",
                           "window", "office"}) {
    Result<World> world = LoadWorld(SourcePath(std::string("worlds/") + name + ".yaml"));
    ASSERT_TRUE(world.ok()) << world.error().message;
    EXPECT_EQ(world->lighting.model, Lighting::Model::kVertex) << name;
    for (const Wall& w : world->walls) EXPECT_EQ(w.skirting.height, 0.0) << name;
    for (const Door& d : world->doors) EXPECT_EQ(d.architrave.width, 0.0) << name;
    for (const Light& l : world->lighting.lights) {
      EXPECT_EQ(l.radius, 0.0) << name;
      EXPECT_EQ(l.fixture_size, Eigen::Vector2d(0, 0)) << name;
    }
    for (const auto& [key, m] : world->materials) {
      EXPECT_EQ(m.specular, 0.0) << name << " " << key;
      EXPECT_EQ(m.emission, Eigen::Vector3d::Zero()) << name << " " << key;
    }
    Result<SceneMesh> mesh = BuildSceneMesh(*world);
    ASSERT_TRUE(mesh.ok());
    for (const MeshBatch& b : mesh->batches) EXPECT_EQ(b.light, -1) << name;
  }
}

TEST(WorldDetail, RealisticVariantsLoadWithDetail) {
  for (const char* name : {"corridor_t", "corridor_l", "door_open", "door_closed", "desk",
                           "window", "office"}) {
    Result<World> world = LoadWorld(SourcePath(std::string("worlds/realistic/") + name + ".yaml"));
    ASSERT_TRUE(world.ok()) << world.error().message;
    EXPECT_EQ(world->lighting.model, Lighting::Model::kBaked) << name;
    EXPECT_GT(world->walls[0].skirting.height, 0.0) << name;
    int fixtures = 0;
    for (const Light& l : world->lighting.lights) fixtures += l.fixture_size.x() > 0;
    EXPECT_GT(fixtures, 0) << name;
  }
}

TEST(WorldDetail, KeysAreRead) {
  const World world = LoadOk(
      "name: t\n"
      "materials:\n"
      "  tiles: {kind: tiles, specular: 0.3, shininess: 80}\n"
      "  panel: {kind: painted, emission: [2, 2, 1.5]}\n"
      "  white: {kind: painted}\n"
      "skirting: {height: 0.1, depth: 0.02, material: white}\n"
      "architrave: {width: 0.07}\n"
      "walls:\n"
      "  - {name: a, points: [[0, 0], [4, 0]]}\n"
      "  - {name: b, points: [[0, 1], [4, 1]], skirting: {height: 0.15}}\n"
      "  - {name: c, points: [[0, 2], [4, 2]], skirting: {height: 0}}\n"
      "doors:\n"
      "  - {wall: a, offset: 2.0, architrave: {width: 0.09, depth: 0.02, material: panel}}\n"
      "  - {wall: b, offset: 2.0}\n"
      "lighting:\n"
      "  model: baked\n"
      "  lights:\n"
      "    - {type: point, position: [1, 0.5, 2.4], radius: 0.1,\n"
      "       fixture: {size: [0.6, 0.3], depth: 0.05, material: white}}\n"
      "start: {x: 1, y: 0.5}\n");
  EXPECT_EQ(world.materials.at("tiles").specular, 0.3);
  EXPECT_EQ(world.materials.at("tiles").shininess, 80.0);
  EXPECT_EQ(world.materials.at("panel").emission, Eigen::Vector3d(2, 2, 1.5));
  EXPECT_EQ(world.lighting.model, Lighting::Model::kBaked);
  // Per-wall skirting keys override the world default, the rest inherit it.
  EXPECT_EQ(world.walls[0].skirting.height, 0.1);
  EXPECT_EQ(world.walls[0].skirting.depth, 0.02);
  EXPECT_EQ(world.walls[0].skirting.material, "white");
  EXPECT_EQ(world.walls[1].skirting.height, 0.15);
  EXPECT_EQ(world.walls[1].skirting.depth, 0.02);
  EXPECT_EQ(world.walls[1].skirting.material, "white");
  EXPECT_EQ(world.walls[2].skirting.height, 0.0);
  EXPECT_EQ(world.doors[0].architrave.width, 0.09);
  EXPECT_EQ(world.doors[0].architrave.depth, 0.02);
  EXPECT_EQ(world.doors[0].architrave.material, "panel");
  EXPECT_EQ(world.doors[1].architrave.width, 0.07);
  EXPECT_EQ(world.doors[1].architrave.material, "");
  const Light& light = world.lighting.lights[0];
  EXPECT_EQ(light.radius, 0.1);
  EXPECT_EQ(light.fixture_size, Eigen::Vector2d(0.6, 0.3));
  EXPECT_EQ(light.fixture_depth, 0.05);
  EXPECT_EQ(light.fixture_material, "white");
}

TEST(WorldDetail, LocatedErrors) {
  const std::string base = kWallWithDoor;
  EXPECT_EQ(LoadError(base + "skirting: {height: 2}\n"),
            "test.yaml:14:20: skirting.height: must be in [0, 1], got 2");
  EXPECT_EQ(LoadError(base + "skirting: {height: 0.1, depth: 0}\n"),
            "test.yaml:14:32: skirting.depth: must be in (0, 0.2], got 0");
  EXPECT_EQ(LoadError(base + "skirting: {height: 0.1, material: gold}\n"),
            "test.yaml:14:35: skirting.material: unknown material 'gold'");
  EXPECT_EQ(LoadError(base + "skirting: {hieght: 0.1}\n"),
            "test.yaml:14:12: skirting.hieght: unknown key (did you mean 'height'?)");
  EXPECT_EQ(LoadError(base + "architrave: {width: 0.6}\n"),
            "test.yaml:14:21: architrave.width: must be in [0, 0.5], got 0.6");
  EXPECT_EQ(LoadError(base + "lighting: {model: raytraced}\n"),
            "test.yaml:14:19: lighting.model: must be one of: vertex, baked; got 'raytraced'");
  EXPECT_EQ(LoadError(base +
                      "lighting:\n"
                      "  lights:\n"
                      "    - {type: point, radius: -0.1}\n"),
            "test.yaml:16:29: lighting.lights[0].radius: must be in [0, 2], got -0.1");
  EXPECT_EQ(LoadError(base +
                      "lighting:\n"
                      "  lights:\n"
                      "    - {type: point, fixture: {depth: 0.05}}\n"),
            "test.yaml:16:30: lighting.lights[0].fixture.size: missing (required)");
  EXPECT_EQ(LoadError(base +
                      "lighting:\n"
                      "  lights:\n"
                      "    - {type: directional, radius: 0.1}\n"),
            "test.yaml:16:27: lighting.lights[0].radius: unknown key (expected one of: type, "
            "direction, color, intensity)");
  EXPECT_EQ(LoadError("name: t\n"
                      "materials:\n"
                      "  m: {kind: tiles, specular: 1.5}\n"
                      "start: {x: 0, y: 0}\n"
                      "floor: {polygon: [[-1, -1], [1, -1], [1, 1]]}\n"),
            "test.yaml:3:30: materials.m.specular: must be in [0, 1], got 1.5");
  EXPECT_EQ(LoadError("name: t\n"
                      "materials:\n"
                      "  m: {kind: painted, emission: [1, -1, 1]}\n"
                      "start: {x: 0, y: 0}\n"
                      "floor: {polygon: [[-1, -1], [1, -1], [1, 1]]}\n"),
            "test.yaml:3:36: materials.m.emission[1]: must be in [0, 100], got -1");
  // Per-wall and per-door keys are located where they stand.
  std::string yaml = kWallWithDoor;
  yaml.replace(yaml.find("    material: paint\n"), 20, "    skirting: {depth: 0.5}\n");
  EXPECT_EQ(LoadError(yaml), "test.yaml:9:23: walls[0].skirting.depth: must be in (0, 0.2], got 0.5");
}

// Bounds of the vertices of the batches of `mesh` whose class is `id` and
// whose instance name is `instance`, excluding batch `skip`.
struct Bounds {
  Eigen::Vector3f lo{1e9f, 1e9f, 1e9f}, hi{-1e9f, -1e9f, -1e9f};
};

TEST(WorldDetail, SkirtingStopsAtTheDoorAndJoinsTheWallInstance) {
  std::string yaml = kWallWithDoor + "skirting: {height: 0.1, depth: 0.02, material: white}\n"
                                     "architrave: {width: 0.07, depth: 0.015}\n";
  const World world = LoadOk(yaml);
  Result<SceneMesh> mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  const MeshBatch* skirting = nullptr;
  const MeshBatch* architrave = nullptr;
  for (const MeshBatch& b : mesh->batches) {
    if (b.material == "white" && b.class_id == ClassId::kWall) skirting = &b;
    if (b.class_id == ClassId::kDoorFrame && &b != &mesh->batches[0]) architrave = &b;
  }
  ASSERT_NE(skirting, nullptr);
  ASSERT_NE(architrave, nullptr);
  EXPECT_EQ(mesh->instances[skirting->instance_id - 1].name, "walls[0]");
  EXPECT_EQ(mesh->instances[architrave->instance_id - 1].name, "doors[0].frame");
  // Gap: the opening, the casing and the architrave: [1.43, 2.57] m.
  const float gap_lo = 2.0f - 0.45f - 0.05f - 0.07f, gap_hi = 2.0f + 0.45f + 0.05f + 0.07f;
  float zmax = 0, ymax = 0, xmin = 1e9f, xmax = -1e9f;
  for (const MeshVertex& v : skirting->vertices) {
    EXPECT_FALSE(v.position[0] > gap_lo + 1e-5f && v.position[0] < gap_hi - 1e-5f)
        << v.position[0];
    zmax = std::max(zmax, v.position[2]);
    ymax = std::max(ymax, std::abs(v.position[1]));
    xmin = std::min(xmin, v.position[0]);
    xmax = std::max(xmax, v.position[0]);
  }
  EXPECT_FLOAT_EQ(zmax, 0.1f);
  EXPECT_FLOAT_EQ(ymax, 0.05f + 0.02f);  // half the thickness + depth
  // The open wall's free ends: the strip runs around the end cap.
  EXPECT_FLOAT_EQ(xmin, -0.02f);
  EXPECT_FLOAT_EQ(xmax, 4.02f);
  // Architrave: 7 cm outside the casing, up to the head's top.
  float ax_lo = 1e9f, ax_hi = -1e9f, az = 0;
  for (const MeshVertex& v : architrave->vertices) {
    ax_lo = std::min(ax_lo, v.position[0]);
    ax_hi = std::max(ax_hi, v.position[0]);
    az = std::max(az, v.position[2]);
  }
  EXPECT_FLOAT_EQ(ax_lo, gap_lo);
  EXPECT_FLOAT_EQ(ax_hi, gap_hi);
  EXPECT_FLOAT_EQ(az, 2.0f + 0.05f + 0.07f);
}

TEST(WorldDetail, FixtureHangsFromTheCeilingAndEmitsTheLight) {
  const World world = LoadOk(kWallWithDoor +
                             "ceiling: {height: 2.5}\n"
                             "lighting:\n"
                             "  lights:\n"
                             "    - {type: point, position: [1, 1, 2.4], intensity: 0.8,\n"
                             "       color: [1, 0.5, 0.25], fixture: {size: [0.6, 0.4], depth: 0.05}}\n");
  Result<SceneMesh> mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  int tied = 0;
  for (const MeshBatch& b : mesh->batches) {
    if (b.light != 0) continue;
    ++tied;
    EXPECT_EQ(b.class_id, ClassId::kCeiling);
    EXPECT_EQ(mesh->instances[b.instance_id - 1].name, "lighting.lights[0].fixture");
    for (const MeshVertex& v : b.vertices) {
      EXPECT_GE(v.position[2], 2.45f - 1e-6f);
      EXPECT_LE(v.position[2], 2.5f + 1e-6f);
      EXPECT_LE(std::abs(v.position[0] - 1.0f), 0.3f + 1e-6f);
      EXPECT_LE(std::abs(v.position[1] - 1.0f), 0.2f + 1e-6f);
    }
    if (b.emission != Eigen::Vector3f::Zero()) {  // the diffuser, facing down
      EXPECT_EQ(b.emission, Eigen::Vector3f(0.8f, 0.4f, 0.2f));
      for (const MeshVertex& v : b.vertices) {
        EXPECT_FLOAT_EQ(v.position[2], 2.45f);
        EXPECT_EQ(v.normal[2], -1.0f);
      }
    }
  }
  EXPECT_EQ(tied, 2);  // housing and diffuser
}

}  // namespace
}  // namespace monofrontier::worlds
