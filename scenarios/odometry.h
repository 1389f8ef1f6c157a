#pragma once

// Wheel-odometry model: what a robot's odometry reports while it drives a
// ground-truth trajectory. Per step, the travelled distance and the rotation
// are corrupted by zero-mean Gaussian noise whose standard deviation grows
// with the motion (the usual odometry motion model, Thrun et al. §5.4), plus
// a slowly drifting bias: a random walk on the scale of the distance and on
// the yaw rate. Odometry poses are integrated from the corrupted increments,
// starting at the true start pose.

#include <cstdint>
#include <random>
#include <vector>

#include "core/camera.h"
#include "core/status.h"

namespace monofrontier::scenarios {

struct OdometryNoise {
  // Standard deviation of the travelled-distance error per metre driven
  // (fraction; default 0.01 = 1 %).
  double distance_sigma_per_m = 0.01;
  // Standard deviation of the rotation error per radian turned (default 0.02).
  double rotation_sigma_per_rad = 0.02;
  // Standard deviation of the rotation error per metre driven, radians/m
  // (wheel slip while going straight; default 0.002).
  double rotation_sigma_per_m = 0.002;
  // Random-walk rate of the distance scale bias, 1/sqrt(s) (default 0.0005):
  // after t seconds the bias has standard deviation rate * sqrt(t).
  double scale_bias_walk = 0.0005;
  // Random-walk rate of the yaw-rate bias, rad/s/sqrt(s) (default 0.0002).
  double yaw_bias_walk = 0.0002;

  Status Check() const;  // all >= 0 and finite; message names the field
  static OdometryNoise Zero();  // a perfect odometry
};

// Integrates noisy odometry along a ground-truth pose sequence.
class OdometryModel {
 public:
  OdometryModel(const OdometryNoise& noise, uint64_t seed);

  // First call: returns `truth` unchanged (odometry starts at the true pose).
  // Later calls: the motion from the previous true pose to `truth`, over
  // `dt` seconds, corrupted and added to the previous odometry pose.
  Pose2 Step(const Pose2& truth, double dt);

  // Current biases (for tests and the resolved scenario record).
  double scale_bias() const { return scale_bias_; }
  double yaw_rate_bias() const { return yaw_rate_bias_; }

 private:
  OdometryNoise noise_;
  std::mt19937_64 rng_;
  bool started_ = false;
  Pose2 last_truth_;
  Pose2 odom_;
  double scale_bias_ = 0.0;
  double yaw_rate_bias_ = 0.0;
};

}  // namespace monofrontier::scenarios
