// bench realism against the cached Cycles references of tests/data/realism
// (README "Checked against a path tracer"): no Blender needed; the renderer
// runs for real and must give the figures recorded beside each reference.

#include "tools/realism_command.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "core/files.h"
#include "tests/test_util.h"
#include "tools/commands.h"
#include "worlds/world_loader.h"

namespace monofrontier::tools {
namespace {

namespace fs = std::filesystem;

BenchRealismOptions CachedOnly(const testing::TempDir& dir) {
  BenchRealismOptions o;
  o.reference_dir = testing::SourcePath("tests/data/realism");
  o.out = dir.File("out");
  o.lightmap_cache_dir = dir.File("lightmaps");
  o.blender = "";  // never render: the cache must do
  return o;
}

// Every canonical world has its three poses cached.
TEST(Realism, EveryCanonicalWorldHasItsThreeReferences) {
  for (const std::string& name : CanonicalWorlds()) {
    auto world = worlds::LoadWorld(testing::SourcePath("worlds/realistic/" + name + ".yaml"));
    ASSERT_TRUE(world.ok()) << world.error().message;
    const auto poses = RealismPoses(*world);
    ASSERT_EQ(poses.size(), 3u) << name;
    EXPECT_EQ(poses[0].first, "start");
    for (const auto& [pose, unused] : poses) {
      const std::string base = testing::SourcePath("tests/data/realism/" + name + "/" + pose);
      EXPECT_TRUE(fs::exists(base + ".yaml")) << base << ".yaml";
      EXPECT_TRUE(fs::exists(base + ".png")) << base << ".png";
    }
  }
}

TEST(Realism, PosesAreStartNamedThenTurned) {
  auto world = worlds::LoadWorld(testing::SourcePath("worlds/realistic/corridor_l.yaml"));
  ASSERT_TRUE(world.ok());
  const auto poses = RealismPoses(*world);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[1].first, "corner");
  EXPECT_EQ(poses[2].first, "start_left35");
  EXPECT_NEAR(poses[2].second.yaw - world->start.yaw, 35.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(poses[2].second.x, world->start.x);
}

// The renderer against every cached reference gives the recorded figures.
TEST(Realism, CachedReferencesReproduceTheRecordedFigures) {
  testing::TempDir dir;
  const fs::path root = testing::SourcePath("tests/data/realism");
  ASSERT_TRUE(fs::is_directory(root));
  int checked = 0;
  for (const std::string& name : CanonicalWorlds()) {
    for (const auto& entry : fs::directory_iterator(root / name)) {
      if (entry.path().extension() != ".yaml") continue;
      const YAML::Node y = YAML::LoadFile(entry.path().string());
      BenchRealismOptions o = CachedOnly(dir);
      o.world_path = testing::SourcePath("worlds/realistic/" + y["world_file"].as<std::string>());
      o.pose = y["pose_name"].as<std::string>();
      o.samples = y["samples"].as<int>();
      o.renders = y["renders"].as<int>();
      o.width = y["width"].as<int>();
      o.height = y["height"].as<int>();
      std::ostringstream log;
      auto r = RunBenchRealism(o, log);
      ASSERT_TRUE(r.ok()) << entry.path() << ": " << r.error().message;
      const std::string what = name + " " + o.pose;
      EXPECT_FALSE(r->rendered) << what;
      EXPECT_NEAR(r->luminance_error, y["ours"]["luminance_error"].as<double>(), 0.002) << what;
      EXPECT_NEAR(r->exposure, y["ours"]["exposure"].as<double>(),
                  0.01 * y["ours"]["exposure"].as<double>())
          << what;
      if (y["edges"].size() == 0) {
        EXPECT_TRUE(std::isnan(r->edge_contrast_within)) << what;  // no edge: no share
      } else {
        EXPECT_NEAR(r->edge_contrast_within, y["ours"]["edge_contrast_within"].as<double>(), 1e-9)
            << what;
      }
      ASSERT_EQ(r->edges.size(), y["edges"].size()) << what;
      int within = 0;
      for (size_t k = 0; k < r->edges.size(); ++k) {
        const RealismEdge& e = r->edges[k];
        EXPECT_EQ(e.id, y["edges"][k]["id"].as<int>()) << what;
        EXPECT_NEAR(e.ours, y["edges"][k]["ours"].as<double>(), 0.003) << what << " edge " << e.id;
        EXPECT_NEAR(e.reference, y["edges"][k]["reference"].as<double>(), 1e-3)
            << what << " edge " << e.id;
        const double ratio = e.ours / e.reference;
        EXPECT_EQ(e.within, ratio >= 0.8 && ratio <= 1.25) << what << " edge " << e.id;
        within += e.within;
      }
      if (!r->edges.empty()) {
        EXPECT_DOUBLE_EQ(r->edge_contrast_within, static_cast<double>(within) / r->edges.size());
      }
      // The last line is the luminance error.
      const std::string text = log.str();
      const size_t last = text.rfind("luminance_error=");
      ASSERT_NE(last, std::string::npos);
      EXPECT_EQ(text.find('\n', last), text.size() - 1) << what;
      EXPECT_TRUE(fs::exists(r->side_by_side_path));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3 * static_cast<int>(CanonicalWorlds().size()));
}

// A world that no longer matches its reference is detected as stale.
TEST(Realism, AChangedWorldMakesItsReferenceStale) {
  testing::TempDir dir;
  auto text = ReadFile(testing::SourcePath("worlds/realistic/corridor_t.yaml"));
  ASSERT_TRUE(text.ok());
  std::string changed = *text;
  const std::string from = "wall_paint: {kind: painted, color: [0.82, 0.80, 0.75]";
  const size_t at = changed.find(from);
  ASSERT_NE(at, std::string::npos);
  changed.replace(at, from.size(), "wall_paint: {kind: painted, color: [0.70, 0.80, 0.75]");
  const std::string path = dir.File("corridor_t.yaml");
  ASSERT_TRUE(WriteFileAtomic(path, changed).ok());
  BenchRealismOptions o = CachedOnly(dir);
  o.world_path = path;
  auto r = RunBenchRealism(o, std::cout);
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message;
  EXPECT_NE(m.find("bench realism: " + testing::SourcePath("tests/data/realism") +
                   "/corridor_t/start.yaml is stale: scene_hash "),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("(world, export, camera, lights or the Cycles script changed)"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("rendering it needs Blender (`make realism` installs it) and --blender is empty"),
            std::string::npos)
      << m;

  // Other samples than the cached ones are stale too.
  o.world_path = testing::SourcePath("worlds/realistic/corridor_t.yaml");
  o.samples = 7;
  r = RunBenchRealism(o, std::cout);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/corridor_t/start.yaml is stale: samples 32, asked 7; "),
            std::string::npos)
      << r.error().message;
}

TEST(Realism, UnknownPoseIsAnError) {
  testing::TempDir dir;
  BenchRealismOptions o = CachedOnly(dir);
  o.world_path = testing::SourcePath("worlds/realistic/corridor_t.yaml");
  o.pose = "attic";
  auto r = RunBenchRealism(o, std::cout);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            "bench realism: --pose \"attic\" is not a pose of " + o.world_path +
                " (known: start, east_end, junction)");
}

TEST(Realism, TheCompiledScriptIsTheSourceFile) {
  auto text = ReadFile(testing::SourcePath("tools/cycles_reference.py"));
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(CyclesReferenceScript(), *text);
  // The importer fix for Debian's Blender 3.4 with numpy >= 1.24.
  EXPECT_NE(text->find("numpy.bool = bool"), std::string::npos);
}

}  // namespace
}  // namespace monofrontier::tools
