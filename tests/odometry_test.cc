// Odometry model: drift statistics over many seeds against the analytic
// predictions of the formulation in scenarios/odometry.h, determinism, exact
// zero-noise integration and the Check() messages.

#include "scenarios/odometry.h"

#include <cmath>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

namespace monofrontier::scenarios {
namespace {

struct Stats {
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation (n - 1)
};

Stats ComputeStats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(s.std / static_cast<double>(v.size() - 1));
  return s;
}

// The true pose at time t of a trajectory.
using Trajectory = std::function<Pose2(double)>;

// Runs the odometry along `truth` from t = 0 to `duration` at `rate_hz` and
// returns the last odometry pose.
Pose2 RunOdometry(const OdometryNoise& noise, uint64_t seed, const Trajectory& truth,
                  double duration, double rate_hz) {
  OdometryModel model(noise, seed);
  const int steps = static_cast<int>(std::lround(duration * rate_hz));
  const double dt = 1.0 / rate_hz;
  Pose2 odom = model.Step(truth(0.0), 0.0);
  for (int i = 1; i <= steps; ++i) odom = model.Step(truth(i * dt), dt);
  return odom;
}

OdometryNoise NoBias() {
  OdometryNoise n;
  n.scale_bias_walk = 0.0;
  n.yaw_bias_walk = 0.0;
  return n;
}

// 10 m straight along world x at 0.5 m/s (20 s).
Pose2 StraightLine(double t) { return Pose2{0.5 * t, 0.0, 0.0}; }
constexpr double kLineLength = 10.0;
constexpr double kLineDuration = 20.0;

// 90 degrees in place over 3 s.
Pose2 TurnInPlace(double t) { return Pose2{1.0, 2.0, (M_PI / 2) * t / 3.0}; }

constexpr int kRuns = 400;
// With n = 400 Gaussian samples the sample std has a relative standard error
// of 1/sqrt(2(n-1)) = 3.5 %, so 15 % is more than 4 standard errors; the
// mean's standard error is std/20, and 0.2 std is 4 of them.
constexpr double kStdTolerance = 0.15;
constexpr double kMeanTolerance = 0.2;

std::vector<double> AlongTrackErrors(const OdometryNoise& noise, double rate_hz) {
  std::vector<double> errors;
  for (int seed = 1; seed <= kRuns; ++seed) {
    const Pose2 odom = RunOdometry(noise, seed, StraightLine, kLineDuration, rate_hz);
    errors.push_back(odom.x - kLineLength);
  }
  return errors;
}

TEST(OdometryModel, AlongTrackErrorOfStraightLineMatchesDistanceSigma) {
  const OdometryNoise noise = NoBias();
  // Variance linear in distance: std = s_d * sqrt(10 m / 1 m). (The heading
  // noise shortens the track only to second order, ~1e-4 m here.)
  const double expected = noise.distance_sigma_per_m * std::sqrt(kLineLength);
  const Stats s = ComputeStats(AlongTrackErrors(noise, 30.0));
  EXPECT_NEAR(s.std, expected, kStdTolerance * expected);
  EXPECT_NEAR(s.mean, 0.0, kMeanTolerance * expected);
}

TEST(OdometryModel, HeadingErrorOfStraightLineMatchesRotationSigmaPerMetre) {
  const OdometryNoise noise = NoBias();
  const double expected = noise.rotation_sigma_per_m * std::sqrt(kLineLength);
  std::vector<double> errors;
  for (int seed = 1; seed <= kRuns; ++seed) {
    errors.push_back(RunOdometry(noise, seed, StraightLine, kLineDuration, 30.0).yaw);
  }
  const Stats s = ComputeStats(errors);
  EXPECT_NEAR(s.std, expected, kStdTolerance * expected);
  EXPECT_NEAR(s.mean, 0.0, kMeanTolerance * expected);
}

TEST(OdometryModel, HeadingErrorOfTurnInPlaceMatchesRotationSigmaPerRad) {
  const OdometryNoise noise = NoBias();
  const double expected = noise.rotation_sigma_per_rad * std::sqrt(M_PI / 2);
  std::vector<double> errors, position_errors;
  for (int seed = 1; seed <= kRuns; ++seed) {
    const Pose2 odom = RunOdometry(noise, seed, TurnInPlace, 3.0, 30.0);
    errors.push_back(odom.yaw - M_PI / 2);
    position_errors.push_back(std::hypot(odom.x - 1.0, odom.y - 2.0));
  }
  const Stats s = ComputeStats(errors);
  EXPECT_NEAR(s.std, expected, kStdTolerance * expected);
  EXPECT_NEAR(s.mean, 0.0, kMeanTolerance * expected);
  // Degenerate translation: turning in place never moves the odometry.
  for (double e : position_errors) EXPECT_EQ(e, 0.0);
}

TEST(OdometryModel, ErrorStatisticsAreFrameRateIndependent) {
  const OdometryNoise noise = NoBias();
  const double expected = noise.distance_sigma_per_m * std::sqrt(kLineLength);
  const Stats at30 = ComputeStats(AlongTrackErrors(noise, 30.0));
  const Stats at10 = ComputeStats(AlongTrackErrors(noise, 10.0));
  const Stats at2 = ComputeStats(AlongTrackErrors(noise, 2.0));
  EXPECT_NEAR(at10.std, expected, kStdTolerance * expected);
  EXPECT_NEAR(at2.std, expected, kStdTolerance * expected);
  // Two independent sample stds: their ratio has a relative standard error
  // of about 5 %; 15 % is three of them.
  EXPECT_NEAR(at10.std / at30.std, 1.0, 0.15);
  EXPECT_NEAR(at2.std / at30.std, 1.0, 0.15);
}

TEST(OdometryModel, BackwardsDrivingHasTheSameDistanceStatistics) {
  const OdometryNoise noise = NoBias();
  const double expected = noise.distance_sigma_per_m * std::sqrt(kLineLength);
  std::vector<double> errors;
  for (int seed = 1; seed <= kRuns; ++seed) {
    const Pose2 odom = RunOdometry(
        noise, seed, [](double t) { return Pose2{-0.5 * t, 0.0, 0.0}; }, kLineDuration, 30.0);
    errors.push_back(odom.x + kLineLength);
  }
  const Stats s = ComputeStats(errors);
  EXPECT_NEAR(s.std, expected, kStdTolerance * expected);
  EXPECT_NEAR(s.mean, 0.0, kMeanTolerance * expected);
}

TEST(OdometryModel, BiasRandomWalkVarianceGrowsLinearlyInTime) {
  OdometryNoise noise = OdometryNoise::Zero();
  noise.scale_bias_walk = 0.0005;
  noise.yaw_bias_walk = 0.0002;
  const double duration = 60.0;
  std::vector<double> scale, yaw_rate;
  for (int seed = 1; seed <= kRuns; ++seed) {
    OdometryModel model(noise, seed);
    model.Step(Pose2{}, 0.0);
    for (int i = 1; i <= 1800; ++i) model.Step(StraightLine(i / 30.0), 1.0 / 30.0);
    scale.push_back(model.scale_bias());
    yaw_rate.push_back(model.yaw_rate_bias());
  }
  const double expected_scale = noise.scale_bias_walk * std::sqrt(duration);
  const double expected_yaw = noise.yaw_bias_walk * std::sqrt(duration);
  const Stats s = ComputeStats(scale);
  const Stats y = ComputeStats(yaw_rate);
  EXPECT_NEAR(s.std, expected_scale, kStdTolerance * expected_scale);
  EXPECT_NEAR(s.mean, 0.0, kMeanTolerance * expected_scale);
  EXPECT_NEAR(y.std, expected_yaw, kStdTolerance * expected_yaw);
  EXPECT_NEAR(y.mean, 0.0, kMeanTolerance * expected_yaw);
}

TEST(OdometryModel, ScaleBiasStretchesTheDistance) {
  // Only the scale bias on: the odometry's travelled distance over a short
  // step is truth * (1 + bias) exactly.
  OdometryNoise noise = OdometryNoise::Zero();
  noise.scale_bias_walk = 0.01;
  OdometryModel model(noise, 7);
  model.Step(Pose2{}, 0.0);
  const Pose2 odom = model.Step(Pose2{0.2, 0.0, 0.0}, 1.0);
  EXPECT_NE(model.scale_bias(), 0.0);
  EXPECT_NEAR(odom.x, 0.2 * (1.0 + model.scale_bias()), 1e-15);
  EXPECT_EQ(odom.y, 0.0);
  EXPECT_EQ(odom.yaw, 0.0);
}

TEST(OdometryModel, YawRateBiasDriftsWhileStandingStill) {
  OdometryNoise noise = OdometryNoise::Zero();
  noise.yaw_bias_walk = 0.01;
  OdometryModel model(noise, 3);
  const Pose2 still{1.0, -1.0, 0.5};
  model.Step(still, 0.0);
  double integrated = 0.0;
  Pose2 odom;
  for (int i = 0; i < 100; ++i) {
    odom = model.Step(still, 0.1);
    integrated += model.yaw_rate_bias() * 0.1;
  }
  EXPECT_NEAR(odom.yaw - still.yaw, integrated, 1e-12);
  EXPECT_NE(odom.yaw, still.yaw);
  EXPECT_EQ(odom.x, still.x);
  EXPECT_EQ(odom.y, still.y);
}

// Arcs, a reversal and turns in place; the yaw wraps past pi.
Pose2 MixedPath(double t) {
  if (t < 10.0) {  // arc of radius 2 m at 0.4 rad/s
    const double a = 0.4 * t;
    return Pose2{2.0 * std::sin(a), 2.0 * (1.0 - std::cos(a)), std::remainder(a, 2 * M_PI)};
  }
  const Pose2 end = MixedPath(10.0 - 1e-12);
  if (t < 15.0) {  // backwards along the final heading
    const double s = -0.3 * (t - 10.0);
    return Pose2{end.x + s * std::cos(end.yaw), end.y + s * std::sin(end.yaw), end.yaw};
  }
  const Pose2 back = MixedPath(15.0 - 1e-12);
  return Pose2{back.x, back.y, std::remainder(back.yaw - 0.7 * (t - 15.0), 2 * M_PI)};
}

TEST(OdometryModel, ZeroNoiseReproducesTheTruth) {
  OdometryModel model(OdometryNoise::Zero(), 42);
  for (int i = 0; i <= 30 * 25; ++i) {
    const double t = i / 30.0;
    const Pose2 truth = MixedPath(t);
    const Pose2 odom = model.Step(truth, i == 0 ? 0.0 : 1.0 / 30.0);
    ASSERT_NEAR(odom.x, truth.x, 1e-12) << "t = " << t;
    ASSERT_NEAR(odom.y, truth.y, 1e-12) << "t = " << t;
    // The odometry's yaw does not wrap; compare modulo 2 pi.
    ASSERT_NEAR(std::remainder(odom.yaw - truth.yaw, 2 * M_PI), 0.0, 1e-12) << "t = " << t;
  }
}

TEST(OdometryModel, FirstStepReturnsTheTruth) {
  OdometryModel model(OdometryNoise{}, 1);
  const Pose2 start{3.0, -2.0, 1.0};
  const Pose2 odom = model.Step(start, 0.5);
  EXPECT_EQ(odom.x, start.x);
  EXPECT_EQ(odom.y, start.y);
  EXPECT_EQ(odom.yaw, start.yaw);
  EXPECT_EQ(model.scale_bias(), 0.0);
}

TEST(OdometryModel, SameSeedSamePosesOtherSeedOtherPoses) {
  auto run = [](uint64_t seed) {
    OdometryModel model(OdometryNoise{}, seed);
    std::vector<double> out;
    for (int i = 0; i <= 300; ++i) {
      const Pose2 p = model.Step(MixedPath(i / 30.0), i == 0 ? 0.0 : 1.0 / 30.0);
      out.insert(out.end(), {p.x, p.y, p.yaw});
    }
    return out;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(OdometryNoise, DefaultsAndZeroPassCheck) {
  EXPECT_TRUE(OdometryNoise{}.Check().ok());
  EXPECT_TRUE(OdometryNoise::Zero().Check().ok());
}

TEST(OdometryNoise, CheckNamesTheField) {
  OdometryNoise n;
  n.distance_sigma_per_m = -1.0;
  ASSERT_FALSE(n.Check().ok());
  EXPECT_EQ(n.Check().error().message, "odometry.distance_sigma_per_m: must be >= 0, got -1");
  n = OdometryNoise{};
  n.rotation_sigma_per_rad = -0.5;
  EXPECT_EQ(n.Check().error().message, "odometry.rotation_sigma_per_rad: must be >= 0, got -0.5");
  n = OdometryNoise{};
  n.rotation_sigma_per_m = std::nan("");
  EXPECT_EQ(n.Check().error().message, "odometry.rotation_sigma_per_m: must be >= 0, got nan");
  n = OdometryNoise{};
  n.scale_bias_walk = -0.001;
  EXPECT_EQ(n.Check().error().message, "odometry.scale_bias_walk: must be >= 0, got -0.001");
  n = OdometryNoise{};
  n.yaw_bias_walk = INFINITY;
  EXPECT_EQ(n.Check().error().message,
            "odometry.yaw_bias_walk: must be >= 0 and finite, got inf");
}

}  // namespace
}  // namespace monofrontier::scenarios
