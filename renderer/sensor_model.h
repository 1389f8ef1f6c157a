#pragma once

// Camera sensor effects applied to rendered frames: named profiles of shot
// and read noise, optics blur, auto-exposure, motion blur (accumulating
// sub-frame renders) and rolling shutter (rows exposed at different times).
// Depth, class and instance buffers are never altered: they stay exact
// ground truth; only the colour image is degraded.

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/status.h"
#include "renderer/scene_renderer.h"

namespace monofrontier::renderer {

struct SensorProfile {
  std::string name = "ideal";
  // Photon shot noise: sigma = shot_noise * sqrt(intensity), intensity in
  // [0,255] units (0 = off).
  double shot_noise = 0.0;
  // Read noise sigma in 8-bit levels, added to every pixel (0 = off).
  double read_noise = 0.0;
  // Gaussian optics blur sigma in pixels (0 = off).
  double blur_sigma_px = 0.0;
  // Auto-exposure: the gain moves the frame's mean intensity towards
  // `exposure_target` (8-bit levels) with first-order response time
  // `exposure_time_constant_s` (0 = fixed gain 1).
  double exposure_target = 118.0;
  double exposure_time_constant_s = 0.0;
  // Exposure time in seconds; with motion_blur_samples > 1 the frame is the
  // mean of that many renders spread over the exposure.
  double exposure_s = 0.0;
  int motion_blur_samples = 1;
  // Rolling shutter: time between the first and the last row's exposure
  // start, seconds (0 = global shutter).
  double rolling_shutter_s = 0.0;

  Status Check() const;
  bool NeedsSubframes() const { return motion_blur_samples > 1 || rolling_shutter_s > 0.0; }
};

// The named profiles: "ideal" (no effect) and "kinect_v1" (shot and read
// noise, slight blur, auto-exposure, 30 Hz rolling shutter) at least;
// the error lists the known names.
Result<SensorProfile> SensorProfileByName(const std::string& name);
std::vector<std::string> SensorProfileNames();

// Renders a frame at time `t` (seconds) with `pose_at(time)` giving
// world_from_camera at any time, applying the profile's motion blur and
// rolling shutter (sub-frame renders), then noise, blur and exposure.
// `state` carries the auto-exposure gain from frame to frame; `rng` is the
// run's noise generator (same seed, same bytes). Depth, class and instance
// come from the render at time t exactly.
class SensorSimulator {
 public:
  SensorSimulator(const SensorProfile& profile, uint64_t seed);
  Status Capture(SceneRenderer* renderer,
                 const std::function<Eigen::Isometry3d(double)>& pose_at, double t,
                 RenderBuffers* out);
  double gain() const { return gain_; }

 private:
  SensorProfile profile_;
  std::mt19937_64 rng_;
  double gain_ = 1.0;
  double last_t_ = 0.0;
  bool started_ = false;
  RenderBuffers scratch_;
};

}  // namespace monofrontier::renderer
