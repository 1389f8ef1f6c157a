#pragma once

// Wheel-odometry model: what a robot's odometry reports while it drives a
// ground-truth trajectory. Odometry poses are integrated from corrupted
// increments, starting at the true start pose.
//
// Formulation (per Step, from the previous true pose to the current one):
// the true planar increment is decomposed as in the odometry motion model of
// Thrun, Burgard & Fox, Probabilistic Robotics §5.4: a rotation rot1 towards
// the direction of travel, a translation trans (negative when driving
// backwards), a rotation rot2 to the final heading; a turn in place
// (trans < 1 µm) is all rot2. Each part gets zero-mean Gaussian noise, but
// unlike the book's variances (quadratic in the motion, so that the error
// over a path would shrink as the frame rate grows) the variances here are
// LINEAR in the motion: every error is a random walk in distance or angle,
// and the error accumulated over a path is the same at any frame rate:
//
//   trans' = trans * (1 + scale_bias) + N(0, s_d^2 * |trans| * 1 m)
//   rot1'  = rot1 + N(0, s_r^2 * |rot1| * 1 rad + s_m^2 * |trans| * 1 m / 2)
//   rot2'  = rot2 + N(0, s_r^2 * |rot2| * 1 rad + s_m^2 * |trans| * 1 m / 2)
//            + yaw_rate_bias * dt
//
// with s_d = distance_sigma_per_m, s_r = rotation_sigma_per_rad,
// s_m = rotation_sigma_per_m. Hence, for the biases off:
//   - after driving D metres straight, the along-track error has standard
//     deviation s_d * sqrt(D / 1 m) metres (s_d is the std after one metre);
//   - after turning in place by A radians, the heading error has standard
//     deviation s_r * sqrt(A / 1 rad) radians;
//   - driving D metres adds s_m * sqrt(D / 1 m) radians of heading error.
// The biases random-walk once per Step, before they are applied, with
// increments N(0, walk^2 * dt): after T seconds, scale_bias ~ N(0,
// scale_bias_walk^2 * T) and yaw_rate_bias ~ N(0, yaw_bias_walk^2 * T). The
// yaw-rate bias acts even while the robot stands still, as a gyro-aided
// odometry such as the TurtleBot 1's drifts.
//
// The odometry heading is not wrapped: it accumulates the (wrapped) per-step
// heading changes, so a step must turn by less than pi. With all noise zero
// the odometry reproduces the truth to rounding (1e-12 over thousands of
// steps), up to multiples of 2 pi in yaw when the truth's yaw wraps.

#include <cstdint>
#include <random>
#include <vector>

#include "core/camera.h"
#include "core/status.h"

namespace monofrontier::scenarios {

struct OdometryNoise {
  // Standard deviation of the travelled-distance error accumulated over one
  // metre driven, metres (fraction of a metre; default 0.01 = 1 cm after
  // 1 m, 10 m give sqrt(10) cm).
  double distance_sigma_per_m = 0.01;
  // Standard deviation of the rotation error accumulated over one radian
  // turned, radians (default 0.02).
  double rotation_sigma_per_rad = 0.02;
  // Standard deviation of the rotation error accumulated over one metre
  // driven, radians (wheel slip while going straight; default 0.002).
  double rotation_sigma_per_m = 0.002;
  // Random-walk rate of the distance scale bias, 1/sqrt(s) (default 0.0005):
  // after t seconds the bias has standard deviation rate * sqrt(t).
  double scale_bias_walk = 0.0005;
  // Random-walk rate of the yaw-rate bias, rad/s/sqrt(s) (default 0.0002).
  double yaw_bias_walk = 0.0002;

  // All fields >= 0 and finite; the message names the field, e.g.
  // "odometry.distance_sigma_per_m: must be >= 0, got -1".
  Status Check() const;
  static OdometryNoise Zero();  // a perfect odometry
};

// Integrates noisy odometry along a ground-truth pose sequence.
class OdometryModel {
 public:
  // `noise` must pass Check() (asserted). Same noise and seed, same poses.
  OdometryModel(const OdometryNoise& noise, uint64_t seed);

  // First call: returns `truth` unchanged (odometry starts at the true pose).
  // Later calls: the motion from the previous true pose to `truth`, over
  // `dt` seconds (>= 0, asserted), corrupted and added to the previous
  // odometry pose.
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
