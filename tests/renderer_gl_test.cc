// Renderer checks against analytic geometry. Driver: Mesa 22.3 llvmpipe
// (OSMesa and EGL surfaceless), Debian 12.

#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "renderer/gl_context.h"
#include "renderer/light_baking.h"
#include "renderer/scene_renderer.h"
#include "tests/test_scenes.h"
#include "tests/test_util.h"
#include "worlds/scene_mesh.h"

namespace monofrontier::renderer {
namespace {

using testing::AddQuad;

using worlds::ClassId;
using worlds::MeshBatch;
using worlds::SceneMesh;

// A 40 m x 40 m floor around the origin.
MeshBatch FloorBatch() {
  MeshBatch floor;
  floor.class_id = ClassId::kFloor;
  floor.instance_id = 1;
  AddQuad(&floor, {-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, 20, 0});
  return floor;
}

// A box occupying [x0,x1]x[y0,y1]x[0,h] as one batch (four sides and top).
MeshBatch BoxBatch(float x0, float x1, float y0, float y1, float h, ClassId cls,
                   uint16_t instance) {
  MeshBatch box;
  box.class_id = cls;
  box.instance_id = instance;
  AddQuad(&box, {x0, y0, 0}, {x1, y0, 0}, {x1, y0, h}, {x0, y0, h});
  AddQuad(&box, {x1, y0, 0}, {x1, y1, 0}, {x1, y1, h}, {x1, y0, h});
  AddQuad(&box, {x1, y1, 0}, {x0, y1, 0}, {x0, y1, h}, {x1, y1, h});
  AddQuad(&box, {x0, y1, 0}, {x0, y0, 0}, {x0, y0, h}, {x0, y1, h});
  AddQuad(&box, {x0, y0, h}, {x1, y0, h}, {x1, y1, h}, {x0, y1, h});
  return box;
}

worlds::World BareWorld() {
  worlds::World world;
  world.name = "bare";
  world.lighting.ambient = 0.8;
  return world;
}

class RendererGlTest : public ::testing::TestWithParam<GlBackend> {
 protected:
  void SetUp() override {
    auto ctx = TryCreateGlContext(GetParam());
    ASSERT_TRUE(ctx.ok()) << ctx.error().message;
    context_ = std::move(ctx).value();
  }

  std::unique_ptr<SceneRenderer> MakeRenderer(const SceneMesh& mesh,
                                              const RendererOptions& options = {}) {
    auto r = SceneRenderer::Create(context_.get(), BareWorld(), mesh, options);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? std::move(r).value() : nullptr;
  }

  std::unique_ptr<GlContext> context_;
};

// Level camera 0.30 m above a bare floor looking along world +x.
Eigen::Isometry3d LevelCamera(double height = 0.30) {
  return WorldFromCamera(Pose2{0.0, 0.0, 0.0}, CameraMount{height, 0.0, 0.0, 0.18});
}

TEST_P(RendererGlTest, FloorDepthMatchesCameraHeight) {
  SceneMesh mesh;
  mesh.batches.push_back(FloorBatch());
  auto renderer = MakeRenderer(mesh);
  ASSERT_NE(renderer, nullptr);
  RenderBuffers out;
  ASSERT_TRUE(renderer->Render(LevelCamera(0.30), &out).ok());
  ASSERT_EQ(out.depth.type(), CV_32FC1);
  ASSERT_EQ(out.depth.rows, 480);
  const CameraIntrinsics cam;
  // Rows from 20 px below the horizon to the bottom; floor depth is
  // h * fy / (v - cy) along the optical axis, whatever the column.
  for (int v = 260; v < 480; v += 7) {
    const double expected = 0.30 * cam.fy / (v - cam.cy);
    if (expected > 20.0) continue;  // beyond the floor quad
    for (int u : {0, 100, 320, 639}) {
      EXPECT_NEAR(out.depth.at<float>(v, u), expected, 1e-3) << "row " << v << " col " << u;
      EXPECT_EQ(out.class_mask.at<uint8_t>(v, u), static_cast<uint8_t>(ClassId::kFloor));
      EXPECT_EQ(out.instance.at<uint16_t>(v, u), 1);
    }
  }
  // Above the horizon nothing is hit: depth 0, class none.
  EXPECT_EQ(out.depth.at<float>(100, 320), 0.0f);
  EXPECT_EQ(out.class_mask.at<uint8_t>(100, 320), 0);
}

TEST_P(RendererGlTest, FloorDepthDegenerateTallMount) {
  // Degenerate case beside the nominal one: a camera 2 m up sees the floor
  // much closer at the bottom row.
  SceneMesh mesh;
  mesh.batches.push_back(FloorBatch());
  auto renderer = MakeRenderer(mesh);
  ASSERT_NE(renderer, nullptr);
  RenderBuffers out;
  ASSERT_TRUE(renderer->Render(LevelCamera(2.0), &out).ok());
  EXPECT_NEAR(out.depth.at<float>(479, 320), 2.0 * 525.0 / (479 - 239.5), 1e-3);
}

// Finds, on row v, the first column where the instance id becomes `id`
// scanning from the left, and returns the sub-pixel edge estimate (midway
// between the last pixel outside and the first inside), or -1.
double LeftEdgeOf(const cv::Mat& instance, int v, uint16_t id) {
  for (int u = 1; u < instance.cols; ++u) {
    if (instance.at<uint16_t>(v, u) == id && instance.at<uint16_t>(v, u - 1) != id) {
      return u - 0.5;
    }
  }
  return -1.0;
}

TEST_P(RendererGlTest, WallCornerProjectsToPinholePrediction) {
  // A box whose near-left vertical edge is at world (3, 0.4); the camera at
  // the origin looks along +x, so that edge is the box's left silhouette.
  SceneMesh mesh;
  mesh.batches.push_back(FloorBatch());
  mesh.batches.push_back(BoxBatch(3.0f, 4.0f, -1.0f, 0.4f, 1.0f, ClassId::kWall, 2));
  auto renderer = MakeRenderer(mesh);
  ASSERT_NE(renderer, nullptr);
  RenderBuffers out;
  const Eigen::Isometry3d world_from_camera = LevelCamera();
  ASSERT_TRUE(renderer->Render(world_from_camera, &out).ok());
  const CameraIntrinsics cam;
  const Eigen::Vector3d corner_in_cam = world_from_camera.inverse() * Eigen::Vector3d(3, 0.4, 1.0);
  const Eigen::Vector2d predicted = cam.Project(corner_in_cam);
  // The box spans rows ~117 (top, z = 1 m) to ~292 (bottom at 3 m).
  for (int v : {130, 200, 240, 285}) {
    EXPECT_NEAR(LeftEdgeOf(out.instance, v, 2), predicted.x(), 0.5) << "row " << v;
    EXPECT_EQ(out.class_mask.at<uint8_t>(v, static_cast<int>(predicted.x()) + 3),
              static_cast<uint8_t>(ClassId::kWall));
  }
  // The box's front face is at x = 3 m: camera depth 3 exactly.
  EXPECT_NEAR(out.depth.at<float>(240, static_cast<int>(predicted.x()) + 10), 3.0, 1e-4);
  // Its top edge (z = 1 m) at the column of the face centre.
  const Eigen::Vector2d top = cam.Project(world_from_camera.inverse() * Eigen::Vector3d(3, 0.0, 1.0));
  const int col = static_cast<int>(std::lround(top.x()));
  int first_wall_row = -1;
  for (int v = 0; v < 480; ++v) {
    if (out.instance.at<uint16_t>(v, col) == 2) {
      first_wall_row = v;
      break;
    }
  }
  // The top edge projects exactly onto row 117's centre: GL's top-left
  // rule makes that row covered, so the bound is inclusive.
  EXPECT_LE(std::abs(first_wall_row - 0.5 - top.y()), 0.5 + 1e-9);
}

TEST_P(RendererGlTest, DistortedCornerMatchesOpenCvProjectPoints) {
  SceneMesh mesh;
  mesh.batches.push_back(FloorBatch());
  mesh.batches.push_back(BoxBatch(3.0f, 4.0f, -1.0f, 0.4f, 1.0f, ClassId::kWall, 2));
  RendererOptions options;
  options.camera.distortion = Distortion{-0.28, 0.09, 0.001, -0.0005, 0.0};
  auto renderer = MakeRenderer(mesh, options);
  ASSERT_NE(renderer, nullptr);
  RenderBuffers out;
  const Eigen::Isometry3d world_from_camera = LevelCamera();
  ASSERT_TRUE(renderer->Render(world_from_camera, &out).ok());
  ASSERT_EQ(out.instance.cols, 640);
  const Eigen::Isometry3d cam_from_world = world_from_camera.inverse();
  const cv::Matx33d K(525, 0, 319.5, 0, 525, 239.5, 0, 0, 1);
  const std::vector<double> dist = {-0.28, 0.09, 0.001, -0.0005, 0.0};
  // The distorted image of the vertical edge x = 3, y = 0.4 is a curve. For
  // each image row it crosses, find by bisection the height z whose
  // projection lands on that row, project that point with OpenCV and compare
  // with the rendered silhouette on the row.
  auto project = [&](double z) {
    const Eigen::Vector3d p = cam_from_world * Eigen::Vector3d(3, 0.4, z);
    std::vector<cv::Point2d> image;
    cv::projectPoints(std::vector<cv::Point3d>{{p.x(), p.y(), p.z()}}, cv::Vec3d(0, 0, 0),
                      cv::Vec3d(0, 0, 0), K, dist, image);
    return image[0];
  };
  for (int v = 130; v <= 280; v += 5) {
    double lo = 0.0, hi = 1.0;  // v decreases with z
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (project(mid).y > v ? lo : hi) = mid;
    }
    const cv::Point2d expected = project(0.5 * (lo + hi));
    ASSERT_NEAR(expected.y, v, 1e-6);
    const double error = std::abs(LeftEdgeOf(out.instance, v, 2) - expected.x);
    // Half a pixel of silhouette quantisation plus at most half a virtual
    // pixel (2x supersampled: a quarter image pixel) of nearest-neighbour
    // resampling.
    EXPECT_LT(error, 0.75) << "row " << v;
  }
}

TEST_P(RendererGlTest, RerenderIsByteIdentical) {
  SceneMesh mesh;
  mesh.batches.push_back(FloorBatch());
  mesh.batches.push_back(BoxBatch(3.0f, 4.0f, -1.0f, 0.4f, 1.0f, ClassId::kWall, 2));
  auto renderer = MakeRenderer(mesh);
  ASSERT_NE(renderer, nullptr);
  RenderBuffers a, b;
  ASSERT_TRUE(renderer->Render(LevelCamera(), &a).ok());
  ASSERT_TRUE(renderer->Render(LevelCamera(), &b).ok());
  EXPECT_EQ(cv::norm(a.rgb, b.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.class_mask, b.class_mask, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.instance, b.instance, cv::NORM_INF), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, RendererGlTest,
                         ::testing::Values(GlBackend::kOsMesa, GlBackend::kEgl),
                         [](const ::testing::TestParamInfo<GlBackend>& info) {
                           return std::string(GlBackendName(info.param));
                         });

// The triangle limit is checked from the estimate, before anything is
// tessellated: the estimate for a 40 m floor at 1 m light cells is 7052
// triangles (an estimate from above, from each triangle's bounding box).
TEST_P(RendererGlTest, TrianglesPastTheLimitAreAnErrorBeforeTessellating) {
  SceneMesh mesh;
  mesh.batches.push_back(FloorBatch());
  ASSERT_EQ(TessellatedTrianglesEstimate(mesh.batches[0], 1.0), 7052.0);
  RendererOptions options;
  options.max_triangles = 7051;
  auto r = SceneRenderer::Create(context_.get(), BareWorld(), mesh, options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            "world 'bare': about 7052 triangles after light tessellation, more than "
            "renderer.max_triangles (7051): make the world smaller or raise renderer.light_cell_m");
  options.max_triangles = 7052;
  EXPECT_NE(MakeRenderer(mesh, options), nullptr);
}

TEST(ParseGlBackend, RejectsUnknownName) {
  auto r = ParseGlBackend("glx");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "--gl: must be one of: osmesa, egl; got 'glx'");
  EXPECT_EQ(*ParseGlBackend("egl"), GlBackend::kEgl);
}

}  // namespace
}  // namespace monofrontier::renderer
