#pragma once

// Renders a world mesh from a camera pose into the four buffers the harness
// needs, all top-down (row 0 at the top) in OpenCV layout:
//   rgb        CV_8UC3, BGR (as cv::imwrite expects)
//   depth      CV_32FC1, metres along the optical axis (camera z); 0 = no hit
//   class_mask CV_8UC1, worlds::ClassId
//   instance   CV_16UC1, worlds::InstanceInfo::id; 0 = none
//
// Projection is the exact pinhole model of CameraIntrinsics: a point X in the
// optical frame lands at u = fx X/Z + cx, v = fy Y/Z + cy, pixel centres at
// integer coordinates. With distortion, the scene is rendered through a
// larger virtual pinhole camera covering every distorted ray and resampled
// per pixel by the exact inverse of the Brown model (nearest neighbour for
// depth, class and instance so that they stay consistent; bilinear for rgb).
// Depth is unchanged by the resampling (the same ray has the same camera z).

#include <cstdint>
#include <memory>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"
#include "renderer/gl_context.h"
#include "renderer/lightmap_cache.h"
#include "worlds/scene_mesh.h"
#include "worlds/world.h"

namespace monofrontier::renderer {

// Which lighting model renders: the world's `lighting.model`, or either one
// whatever the world says.
enum class LightingChoice { kWorld, kVertex, kBaked };
// "world", "vertex", "baked"; ParseLightingChoice's errors list them.
const char* LightingChoiceName(LightingChoice choice);
Result<LightingChoice> ParseLightingChoice(const std::string& text);

struct RendererOptions {
  CameraIntrinsics camera;   // default Kinect v1 RGB, 640x480
  LightingChoice lighting = LightingChoice::kWorld;
  // Baked lighting (renderer/lightmap_bake.h): the bake and its cache
  // folder ("" = no cache: baked at every Create).
  BakeSettings bake;
  std::string lightmap_cache_dir;
  uint64_t seed = 0;         // seeds the procedural material textures
  int texture_size = 256;    // pixels per side of each material texture
  double light_cell_m = 1.0;  // metres, grid spacing of the baked vertex lighting
  double near_m = 0.05;      // metres, near clip plane
  double far_m = 100.0;      // metres, far clip plane
  // Largest virtual-camera size, as a multiple of the image size, that
  // distortion may require; beyond it Create() fails (extreme distortion).
  double max_virtual_scale = 3.0;
  // Virtual pixels per image pixel (per axis) when resampling through
  // distortion: 2 halves the nearest-neighbour error of depth/class/instance.
  int distortion_supersample = 2;
  // Most triangles the light tessellation may make (DESIGN §8.3), estimated
  // by TessellatedTrianglesEstimate before tessellating; Create() fails past
  // it. 4 000 000 triangles are about 670 MB of vertices. >= 1.
  long long max_triangles = 4000000;

  Status Check() const;
};

struct RenderBuffers {
  cv::Mat rgb;
  cv::Mat depth;
  cv::Mat class_mask;
  cv::Mat instance;
};

class SceneRenderer {
 public:
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // `context` must outlive the renderer and be current on this thread.
  static Result<std::unique_ptr<SceneRenderer>> Create(GlContext* context,
                                                       const worlds::World& world,
                                                       const worlds::SceneMesh& mesh,
                                                       const RendererOptions& options);

  // Renders from `world_from_camera` (camera optical frame in the world).
  // Reuses the Mats in `out` when their size and type already match.
  Status Render(const Eigen::Isometry3d& world_from_camera, RenderBuffers* out);
  // Same, but only image rows [row_begin, row_end) are drawn (scissor) and
  // read back; the other rows of `out` keep their previous content (they
  // are allocated full size). Used for rolling-shutter bands. With lens
  // distortion the whole image is rendered.
  Status RenderRows(const Eigen::Isometry3d& world_from_camera, int row_begin, int row_end,
                    RenderBuffers* out);

  const RendererOptions& options() const { return options_; }
  // True when the baked lighting model renders; then lightmap() says where
  // the lightmap came from and how long it took.
  bool baked() const;
  const LightmapLoad& lightmap() const;

 private:
  struct Impl;
  explicit SceneRenderer(std::unique_ptr<Impl> impl, const RendererOptions& options);
  std::unique_ptr<Impl> impl_;
  RendererOptions options_;
};

}  // namespace monofrontier::renderer
