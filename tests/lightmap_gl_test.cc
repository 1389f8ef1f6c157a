// The baked lighting model on both GL backends: frames are the same bytes
// whatever the bake's thread count and the dataset's --jobs, geometry
// buffers are those of the vertex model, glossy materials add a highlight.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"
#include "renderer/scene_renderer.h"
#include "tests/test_util.h"
#include "tools/dataset_command.h"
#include "worlds/scene_mesh.h"
#include "worlds/world_loader.h"

namespace monofrontier::renderer {
namespace {

namespace fs = std::filesystem;

// A 3 x 2 m room with a door, skirting, a fixture and glossy tiles.
std::string Room(double specular) {
  return "name: room\n"
         "materials:\n"
         "  paint: {kind: painted, color: [0.8, 0.78, 0.74]}\n"
         "  tiles: {kind: tiles, color: [0.6, 0.6, 0.58], specular: " +
         std::to_string(specular) +
         ", shininess: 60}\n"
         "  white: {kind: painted, color: [0.95, 0.95, 0.95]}\n"
         "walls:\n"
         "  - {name: box, points: [[0, 0], [3, 0], [3, 2], [0, 2]], closed: true,\n"
         "     thickness: 0.1, height: 2.5, material: paint}\n"
         "doors: [{wall: box, segment: 1, offset: 1.0, width: 0.8, frame_width: 0.05}]\n"
         "skirting: {height: 0.1, material: white}\n"
         "architrave: {width: 0.06}\n"
         "lighting:\n"
         "  model: baked\n"
         "  ambient: 0.15\n"
         "  lights:\n"
         "    - {type: point, position: [1.5, 1, 2.4], radius: 0.1,\n"
         "       fixture: {size: [0.5, 0.5], material: white}}\n"
         "floor: {material: tiles}\n"
         "ceiling: {height: 2.5, material: white}\n"
         "start: {x: 0.4, y: 1.0}\n";
}

class LightmapGlTest : public ::testing::TestWithParam<GlBackend> {
 protected:
  void SetUp() override {
    auto ctx = TryCreateGlContext(GetParam());
    ASSERT_TRUE(ctx.ok()) << ctx.error().message;
    context_ = std::move(*ctx);
  }

  // `pitch`: camera pitch, radians, positive looks down.
  RenderBuffers Render(const std::string& yaml, LightingChoice lighting, int bake_threads,
                       const Pose2& pose, double pitch = 0.0) {
    auto world = worlds::LoadWorldFromString(yaml, "room.yaml");
    EXPECT_TRUE(world.ok()) << world.error().message;
    auto mesh = worlds::BuildSceneMesh(*world);
    EXPECT_TRUE(mesh.ok());
    RendererOptions options;
    options.camera = CameraIntrinsics{};
    options.camera.width = 160;
    options.camera.height = 120;
    options.camera.fx = options.camera.fy = 131.25;
    options.camera.cx = 79.5;
    options.camera.cy = 59.5;
    options.lighting = lighting;
    options.bake.texel_m = 0.1;
    options.bake.gather_samples = 16;
    options.bake.light_samples = 8;
    options.bake.threads = bake_threads;
    auto renderer = SceneRenderer::Create(context_.get(), *world, *mesh, options);
    EXPECT_TRUE(renderer.ok()) << renderer.error().message;
    RenderBuffers out;
    if (!renderer.ok()) return out;
    EXPECT_EQ((*renderer)->baked(), lighting != LightingChoice::kVertex);
    CameraMount mount;
    mount.pitch = pitch;
    EXPECT_TRUE((*renderer)->Render(WorldFromCamera(pose, mount), &out).ok());
    return out;
  }

  std::unique_ptr<GlContext> context_;
};

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST_P(LightmapGlTest, FramesAreTheSameBytesForAnyBakeThreads) {
  const Pose2 pose{0.4, 1.0, 0.0};
  const RenderBuffers one = Render(Room(0.3), LightingChoice::kWorld, 1, pose);
  const RenderBuffers two = Render(Room(0.3), LightingChoice::kWorld, 2, pose);
  EXPECT_TRUE(Same(one.rgb, two.rgb));
  EXPECT_TRUE(Same(one.depth, two.depth));
  // Geometry is the vertex model's (drawn untessellated, so depth may differ
  // in the last bits and an edge pixel may flip).
  const RenderBuffers vertex = Render(Room(0.3), LightingChoice::kVertex, 1, pose);
  EXPECT_LT(cv::norm(one.depth, vertex.depth, cv::NORM_INF), 1e-4);
  EXPECT_LE(cv::countNonZero(one.class_mask != vertex.class_mask), one.class_mask.total() / 1000);
  EXPECT_LE(cv::countNonZero(one.instance != vertex.instance), one.instance.total() / 1000);
  EXPECT_FALSE(Same(one.rgb, vertex.rgb));
}

TEST_P(LightmapGlTest, GlossyFloorAddsAViewDependentHighlight) {
  // Looking down at the floor between the camera and the light, where the
  // light's mirror image falls.
  const Pose2 pose{0.4, 1.0, 0.0};
  const double down = 45.0 * M_PI / 180.0;
  const RenderBuffers glossy = Render(Room(0.5), LightingChoice::kWorld, 2, pose, down);
  const RenderBuffers matte = Render(Room(0.0), LightingChoice::kWorld, 2, pose, down);
  cv::Mat diff;
  cv::absdiff(glossy.rgb, matte.rgb, diff);
  cv::Mat grey;
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  double floor_max = 0, other_max = 0;
  for (int r = 0; r < grey.rows; ++r) {
    for (int c = 0; c < grey.cols; ++c) {
      const bool floor = glossy.class_mask.at<uint8_t>(r, c) == 1;
      double& m = floor ? floor_max : other_max;
      m = std::max(m, static_cast<double>(grey.at<uint8_t>(r, c)));
    }
  }
  EXPECT_GT(floor_max, 10.0);
  EXPECT_EQ(other_max, 0.0);
  // The highlight moves with the camera: the glossy-minus-matte difference
  // is not the same from another pose.
  const Pose2 other{1.2, 0.6, 20.0 * M_PI / 180.0};
  const RenderBuffers g2 = Render(Room(0.5), LightingChoice::kWorld, 2, other, down);
  const RenderBuffers m2 = Render(Room(0.0), LightingChoice::kWorld, 2, other, down);
  cv::Mat diff2;
  cv::absdiff(g2.rgb, m2.rgb, diff2);
  EXPECT_FALSE(Same(diff, diff2));
}

INSTANTIATE_TEST_SUITE_P(Backends, LightmapGlTest,
                         ::testing::Values(GlBackend::kOsMesa, GlBackend::kEgl),
                         [](const ::testing::TestParamInfo<GlBackend>& info) {
                           return std::string(GlBackendName(info.param));
                         });

// FNV-1a over every file of a tree, keyed by relative path.
std::map<std::string, std::string> Files(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    files[fs::relative(entry.path(), root).string()] = ss.str();
  }
  return files;
}

// A two-run suite on a baked world: the dataset is the same bytes with
// --jobs 1 and 2, each baking into its own (empty) cache.
TEST(BakedDataset, ByteIdenticalWhateverJobs) {
  testing::TempDir tmp;
  {
    std::ofstream world(tmp.File("room.yaml"));
    world << Room(0.3);
    std::ofstream scenario(tmp.File("room_run.yaml"));
    scenario << "name: room_run\n"
                "world: room.yaml\n"
                "seed: 1\n"
                "fps: 30\n"
                "camera: {width: 160, height: 120, fx: 131.25, fy: 131.25, cx: 79.5, cy: 59.5}\n"
                "sensor: ideal\n"
                "trajectory:\n"
                "  waypoints:\n"
                "    start: {x: 0.5, y: 1.0, yaw_deg: 0}\n"
                "    segments: [{straight: 0.5}]\n";
    std::ofstream suite(tmp.File("suite.yaml"));
    suite << "name: rooms\n"
             "matrix:\n"
             "  - scenario: {room: room_run.yaml}\n"
             "    seeds: [1, 2]\n";
  }
  const char* saved = std::getenv("MONOFRONTIER_CACHE_DIR");
  const std::string restore = saved ? saved : "";
  std::map<std::string, std::string> results[2];
  for (int jobs = 1; jobs <= 2; ++jobs) {
    setenv("MONOFRONTIER_CACHE_DIR", tmp.File("cache" + std::to_string(jobs)).c_str(), 1);
    tools::DatasetCommandOptions o;
    o.input = tmp.File("suite.yaml");
    o.out = tmp.File("out" + std::to_string(jobs));
    o.jobs = jobs;
    o.max_frames = 3;
    std::ostringstream log;
    auto r = tools::RunDataset(o, log);
    ASSERT_TRUE(r.ok()) << r.error().message << "\n" << log.str();
    EXPECT_EQ(r->runs, 2);
    results[jobs - 1] = Files(o.out);
    // Each run's world was baked once into this pass's cache.
    EXPECT_FALSE(fs::is_empty(tmp.File("cache" + std::to_string(jobs)) + "/lightmaps"));
  }
  if (saved) {
    setenv("MONOFRONTIER_CACHE_DIR", restore.c_str(), 1);
  } else {
    unsetenv("MONOFRONTIER_CACHE_DIR");
  }
  ASSERT_GT(results[0].size(), 2u * 3u * 4u);
  EXPECT_EQ(results[0], results[1]);
}

}  // namespace
}  // namespace monofrontier::renderer
