// The canonical worlds through the real loader, mesh builder and renderer.
// Driver: Mesa 22.3 llvmpipe (OSMesa and EGL surfaceless), Debian 12.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "renderer/gl_context.h"
#include "renderer/scene_renderer.h"
#include "tests/test_util.h"
#include "tools/commands.h"
#include "worlds/scene_mesh.h"
#include "worlds/world_loader.h"

namespace monofrontier {
namespace {

using renderer::GlBackend;
using worlds::ClassId;

worlds::World LoadCanonical(const std::string& name) {
  auto world = worlds::LoadWorld(testing::SourcePath("worlds/" + name + ".yaml"));
  EXPECT_TRUE(world.ok()) << (world.ok() ? "" : world.error().message);
  return world.ok() ? *world : worlds::World{};
}

struct Rendered {
  renderer::RenderBuffers buffers;
  worlds::SceneMesh mesh;
};

Rendered RenderWorld(const worlds::World& world, GlBackend backend, const Pose2& pose,
                     const renderer::RendererOptions& options = {},
                     const CameraMount& mount = {}) {
  Rendered r;
  auto mesh = worlds::BuildSceneMesh(world);
  EXPECT_TRUE(mesh.ok()) << (mesh.ok() ? "" : mesh.error().message);
  if (!mesh.ok()) return r;
  r.mesh = *mesh;
  auto ctx = renderer::TryCreateGlContext(backend);
  EXPECT_TRUE(ctx.ok()) << (ctx.ok() ? "" : ctx.error().message);
  if (!ctx.ok()) return r;
  auto renderer = renderer::SceneRenderer::Create(ctx->get(), world, *mesh, options);
  EXPECT_TRUE(renderer.ok()) << (renderer.ok() ? "" : renderer.error().message);
  if (!renderer.ok()) return r;
  const Status s = (*renderer)->Render(WorldFromCamera(pose, mount), &r.buffers);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return r;
}

std::string InstanceName(const worlds::SceneMesh& mesh, uint16_t id) {
  for (const auto& i : mesh.instances) {
    if (i.id == id) return i.name;
  }
  return "<none>";
}

bool InsidePolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) /
                        (poly[j].y() - poly[i].y()) +
                    poly[i].x()) {
      inside = !inside;
    }
  }
  return inside;
}

// A robot pose `distance` metres in front of an opening's centre, on the
// building's side, facing it.
Pose2 FacingOpening(const worlds::World& world, const worlds::OpeningPlacement& at,
                    double distance) {
  const worlds::Wall& wall = world.walls[at.wall];
  const Eigen::Vector2d a = worlds::SegmentStart(wall, at.segment);
  const Eigen::Vector2d dir = (worlds::SegmentEnd(wall, at.segment) - a).normalized();
  const Eigen::Vector2d centre = a + dir * at.offset;
  Eigen::Vector2d n = worlds::SegmentLeftNormal(wall, at.segment);
  if (!InsidePolygon(world.floor.polygon, centre + n * distance)) n = -n;
  const Eigen::Vector2d p = centre + n * distance;
  return Pose2{p.x(), p.y(), std::atan2(-n.y(), -n.x())};
}

class CanonicalWorldGlTest : public ::testing::TestWithParam<std::string> {};

TEST_P(CanonicalWorldGlTest, LoadsAndRendersFromStart) {
  const worlds::World world = LoadCanonical(GetParam());
  const Rendered r = RenderWorld(world, GlBackend::kOsMesa, world.start);
  ASSERT_EQ(r.buffers.rgb.size(), cv::Size(640, 480));
  // From any start pose inside a building the bottom rows are floor, at the
  // analytic floor depth, and nothing is left unhit below the horizon.
  int floor_pixels = 0;
  for (int u = 0; u < 640; u += 4) {
    if (r.buffers.class_mask.at<uint8_t>(479, u) == static_cast<uint8_t>(ClassId::kFloor)) {
      ++floor_pixels;
      EXPECT_NEAR(r.buffers.depth.at<float>(479, u), 0.30 * 525.0 / (479 - 239.5), 1e-3);
    }
  }
  EXPECT_GT(floor_pixels, 100);
  // The image is not flat: walls and floor differ (the detector needs edges).
  cv::Scalar mean, stddev;
  cv::meanStdDev(r.buffers.rgb, mean, stddev);
  EXPECT_GT(stddev[0], 5.0);
  // Every instance id in the buffer is one the mesh declares.
  double max_id = 0;
  cv::minMaxLoc(r.buffers.instance, nullptr, &max_id);
  EXPECT_LE(max_id, r.mesh.instances.size());
}

INSTANTIATE_TEST_SUITE_P(Worlds, CanonicalWorldGlTest,
                         ::testing::ValuesIn(tools::CanonicalWorlds()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

TEST(RenderClassesGl, ClosedDoorCentreIsDoorLeaf) {
  const worlds::World world = LoadCanonical("door_closed");
  ASSERT_FALSE(world.doors.empty());
  const worlds::Door& door = world.doors[0];
  const Pose2 pose = FacingOpening(world, door.at, 1.5);
  const Rendered r = RenderWorld(world, GlBackend::kOsMesa, pose);
  // Facing the opening centre: the image centre column hits the leaf at the
  // camera's height; depth = 1.5 m minus half the wall thickness... the leaf
  // sits centred in the wall, so its face is thickness/2 - leaf/2 closer.
  const int v = 240, u = 320;
  EXPECT_EQ(r.buffers.class_mask.at<uint8_t>(v, u), static_cast<uint8_t>(ClassId::kDoor));
  EXPECT_EQ(InstanceName(r.mesh, r.buffers.instance.at<uint16_t>(v, u)), "doors[0].leaf");
  const double expected = 1.5 - door.leaf_thickness / 2;
  EXPECT_NEAR(r.buffers.depth.at<float>(v, u), expected, 5e-3);
  // Beside the opening (well outside the frame) it is the wall.
  const double beside = (door.at.width / 2 + door.frame_width + 0.3);  // metres
  const int u_wall = static_cast<int>(std::lround(319.5 + 525.0 * beside / expected));
  ASSERT_LT(u_wall, 640);
  EXPECT_EQ(r.buffers.class_mask.at<uint8_t>(v, u_wall), static_cast<uint8_t>(ClassId::kWall));
}

TEST(RenderClassesGl, OpenDoorShowsRoomBehind) {
  // Degenerate counterpart: the same view through an open door hits no leaf.
  const worlds::World world = LoadCanonical("door_open");
  ASSERT_FALSE(world.doors.empty());
  const Pose2 pose = FacingOpening(world, world.doors[0].at, 1.5);
  const Rendered r = RenderWorld(world, GlBackend::kOsMesa, pose);
  EXPECT_NE(r.buffers.class_mask.at<uint8_t>(240, 320), static_cast<uint8_t>(ClassId::kDoor));
  EXPECT_GT(r.buffers.depth.at<float>(240, 320), 2.0);
}

TEST(RenderClassesGl, WindowShowsOutsideBackdrop) {
  const worlds::World world = LoadCanonical("window");
  ASSERT_FALSE(world.windows.empty());
  const worlds::Window& window = world.windows[0];
  const Pose2 pose = FacingOpening(world, window.at, 1.5);
  // The window is above the camera: tilt it up 35 degrees.
  CameraMount mount;
  mount.pitch = -35.0 * M_PI / 180.0;
  const Rendered r = RenderWorld(world, GlBackend::kOsMesa, pose, {}, mount);
  const Eigen::Isometry3d cam_from_world = WorldFromCamera(pose, mount).inverse();
  const CameraIntrinsics cam;
  const worlds::Wall& wall = world.walls[window.at.wall];
  const Eigen::Vector2d a = worlds::SegmentStart(wall, window.at.segment);
  const Eigen::Vector2d centre =
      a + (worlds::SegmentEnd(wall, window.at.segment) - a).normalized() * window.at.offset;
  auto pixel_of = [&](double z) {
    const Eigen::Vector2d px = cam.Project(cam_from_world * Eigen::Vector3d(centre.x(), centre.y(), z));
    return cv::Point(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
  };
  const cv::Point glass = pixel_of(window.sill + window.height / 2);
  ASSERT_TRUE(cv::Rect(0, 0, 640, 480).contains(glass));
  EXPECT_EQ(r.buffers.class_mask.at<uint8_t>(glass), static_cast<uint8_t>(ClassId::kWindow));
  // Further than the wall: the backdrop stands backdrop_distance outside.
  const double wall_depth = (cam_from_world * Eigen::Vector3d(centre.x(), centre.y(),
                                                              window.sill + window.height / 2)).z();
  EXPECT_GT(r.buffers.depth.at<float>(glass), wall_depth + 0.5 * window.backdrop_distance);
  // Below the sill, the wall.
  const cv::Point below = pixel_of(window.sill - window.frame_width - 0.1);
  ASSERT_TRUE(cv::Rect(0, 0, 640, 480).contains(below));
  EXPECT_EQ(r.buffers.class_mask.at<uint8_t>(below), static_cast<uint8_t>(ClassId::kWall));
}

TEST(RenderBackendsGl, OsMesaAndEglAgree) {
  const worlds::World world = LoadCanonical("office");
  const Rendered a = RenderWorld(world, GlBackend::kOsMesa, world.start);
  const Rendered b = RenderWorld(world, GlBackend::kEgl, world.start);
  ASSERT_FALSE(a.buffers.rgb.empty());
  ASSERT_FALSE(b.buffers.rgb.empty());
  // Both are llvmpipe here; thresholds allow another rasteriser's rounding:
  // colour max 8 levels / mean 0.5, labels equal on >= 99.9 % of pixels.
  cv::Mat diff;
  cv::absdiff(a.buffers.rgb, b.buffers.rgb, diff);
  double max_diff = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 8.0);
  EXPECT_LE(cv::mean(diff)[0], 0.5);
  const double n = 640.0 * 480.0;
  EXPECT_GE(1.0 - cv::countNonZero(a.buffers.class_mask != b.buffers.class_mask) / n, 0.999);
  EXPECT_GE(1.0 - cv::countNonZero(a.buffers.instance != b.buffers.instance) / n, 0.999);
  cv::Mat depth_diff;
  cv::absdiff(a.buffers.depth, b.buffers.depth, depth_diff);
  EXPECT_LE(cv::mean(depth_diff)[0], 1e-3);
}

TEST(RenderDeterminismGl, SameBytesWhateverLpNumThreads) {
  testing::TempDir tmp;
  const std::string world = testing::SourcePath("worlds/office.yaml");
  auto run = [&](const std::string& threads, const std::string& out) {
    const std::string cmd = "LP_NUM_THREADS=" + threads + " " + testing::ProgramPath() +
                            " render " + world + " --seed 7 --out " + out + " > /dev/null";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run("1", tmp.File("t1")), 0);
  ASSERT_EQ(run("2", tmp.File("t2")), 0);
  ASSERT_EQ(run("4", tmp.File("t4")), 0);
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  for (const char* file : {"rgb.png", "depth.png", "class.png", "instance.png", "camera.yaml"}) {
    const std::string one = bytes(tmp.File(std::string("t1/") + file));
    ASSERT_FALSE(one.empty()) << file;
    EXPECT_EQ(one, bytes(tmp.File(std::string("t2/") + file))) << file;
    EXPECT_EQ(one, bytes(tmp.File(std::string("t4/") + file))) << file;
  }
}

TEST(RenderSeedsGl, DifferentSeedChangesTexturesNotLabels) {
  const worlds::World world = LoadCanonical("corridor_t");
  renderer::RendererOptions seed1, seed2;
  seed1.seed = 1;
  seed2.seed = 2;
  const Rendered a = RenderWorld(world, GlBackend::kOsMesa, world.start, seed1);
  const Rendered b = RenderWorld(world, GlBackend::kOsMesa, world.start, seed2);
  EXPECT_GT(cv::norm(a.buffers.rgb, b.buffers.rgb, cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::countNonZero(a.buffers.class_mask != b.buffers.class_mask), 0);
}

}  // namespace
}  // namespace monofrontier
