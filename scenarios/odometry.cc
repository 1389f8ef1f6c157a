#include "scenarios/odometry.h"

#include <cmath>
#include <sstream>

namespace monofrontier::scenarios {
namespace {

double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

// Below this the motion counts as a turn in place for the noise weights.
constexpr double kMinTranslation = 1e-6;  // metres

// Box–Muller on our own uniform draws rather than std::normal_distribution,
// whose algorithm differs between standard libraries: odometry files stay
// byte-identical across platforms for a seed.
class NormalSampler {
 public:
  explicit NormalSampler(std::mt19937_64* rng) : rng_(rng) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1], u2 in [0, 1).
    const double u1 = (static_cast<double>((*rng_)() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>((*rng_)() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64* rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace

Status OdometryNoise::Check() const {
  OptionCheck check("odometry");
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"distance_sigma_per_m", distance_sigma_per_m},
        {"rotation_sigma_per_rad", rotation_sigma_per_rad},
        {"rotation_sigma_per_m", rotation_sigma_per_m},
        {"scale_bias_walk", scale_bias_walk},
        {"yaw_bias_walk", yaw_bias_walk}}) {
    check.That(value >= 0.0 && std::isfinite(value), name,
               std::isinf(value) ? ">= 0 and finite" : ">= 0", value);
  }
  return check;
}

OdometryNoise OdometryNoise::Zero() {
  OdometryNoise n;
  n.distance_sigma_per_m = 0.0;
  n.rotation_sigma_per_rad = 0.0;
  n.rotation_sigma_per_m = 0.0;
  n.scale_bias_walk = 0.0;
  n.yaw_bias_walk = 0.0;
  return n;
}

OdometryModel::OdometryModel(const OdometryNoise& noise, uint64_t seed)
    : noise_(noise), rng_(seed) {
  MF_CHECK(noise_.Check().ok());
}

Pose2 OdometryModel::Step(const Pose2& truth, double dt) {
  MF_CHECK(dt >= 0.0 && std::isfinite(dt));
  if (!started_) {
    started_ = true;
    last_truth_ = truth;
    odom_ = truth;
    return odom_;
  }
  // True increment, decomposed in the previous true pose's frame.
  const double dx = truth.x - last_truth_.x;
  const double dy = truth.y - last_truth_.y;
  double trans = std::hypot(dx, dy);
  double rot1 = 0.0;
  if (trans > 0.0) {
    rot1 = WrapAngle(std::atan2(dy, dx) - last_truth_.yaw);
    if (std::abs(rot1) > M_PI / 2) {  // driving backwards
      rot1 = WrapAngle(rot1 - M_PI);
      trans = -trans;
    }
  }
  const double dyaw = WrapAngle(truth.yaw - last_truth_.yaw);
  const double rot2 = dyaw - rot1;
  last_truth_ = truth;

  // Always the same number of draws per step, whatever is zero, so that a
  // seed gives the same noise sequence under any parameters.
  NormalSampler normal(&rng_);
  const double n_trans = normal(), n_rot1 = normal(), n_rot2 = normal();
  const double n_scale = normal(), n_yaw = normal();

  const double sqrt_dt = std::sqrt(dt);
  scale_bias_ += noise_.scale_bias_walk * sqrt_dt * n_scale;
  yaw_rate_bias_ += noise_.yaw_bias_walk * sqrt_dt * n_yaw;

  const double abs_trans = std::abs(trans);
  // A turn in place (or nearly) puts all of the turn's noise on rot2; the
  // geometry above stays exact either way.
  const bool in_place = abs_trans < kMinTranslation;
  const double turn1 = in_place ? 0.0 : std::abs(rot1);
  const double turn2 = in_place ? std::abs(dyaw) : std::abs(rot2);
  const double s_d = noise_.distance_sigma_per_m;
  const double s_r = noise_.rotation_sigma_per_rad;
  const double s_m = noise_.rotation_sigma_per_m;
  const double slip_var = 0.5 * s_m * s_m * abs_trans;

  const double trans_odo = trans * (1.0 + scale_bias_) + s_d * std::sqrt(abs_trans) * n_trans;
  const double rot1_odo = rot1 + std::sqrt(s_r * s_r * turn1 + slip_var) * n_rot1;
  const double rot2_odo =
      rot2 + std::sqrt(s_r * s_r * turn2 + slip_var) * n_rot2 + yaw_rate_bias_ * dt;

  const double heading = odom_.yaw + rot1_odo;
  odom_.x += trans_odo * std::cos(heading);
  odom_.y += trans_odo * std::sin(heading);
  odom_.yaw = heading + rot2_odo;
  return odom_;
}

}  // namespace monofrontier::scenarios
