#include "scenarios/scenario_internal.h"

#include <cmath>
#include <string>

#include "core/files.h"
#include "worlds/expression.h"

namespace monofrontier::scenarios {
namespace {

using namespace internal;  // NOLINT: the shared helpers of scenario_internal.h

constexpr double kMaxAngleDeg = 80.0;

// ---------------------------------------------------------------------------
// Checking

class Checker {
 public:
  explicit Checker(const Scenario& s) : s_(s) {}

  Status Bad(const std::string& field, const std::string& message) const {
    return Error{s_.Where(field) + field + ": " + message};
  }
  Status Bounded(const std::string& field, double value, const Bound& bound) const {
    if (!std::isfinite(value)) return Bad(field, "must be a finite number, got " + FormatNumber(value));
    const std::string violation = worlds::yaml_fields::BoundViolation(value, bound);
    if (!violation.empty()) return Bad(field, violation);
    return Status::Ok();
  }

  Status Run() const {
    if (s_.name.empty()) return Bad("name", "must not be empty");
    if (!IsSafeRelativeName(s_.name)) {
      return Bad("name", std::string(kFileNameRule) + ", got " +
                             worlds::yaml_fields::QuoteText(s_.name));
    }
    if (s_.world.empty()) return Bad("world", "must not be empty");
    for (const auto& [name, value] : s_.set) {
      MF_RETURN_IF_ERROR(Bounded("set." + name, value, Bound::Any()));
    }
    for (const auto& [name, range] : s_.jitter) {
      if (range.declared) continue;
      MF_RETURN_IF_ERROR(Bounded("jitter." + name + "[0]", range.lo, Bound::Any()));
      MF_RETURN_IF_ERROR(Bounded("jitter." + name + "[1]", range.hi, Bound::Any()));
      if (range.hi < range.lo) {
        return Bad("jitter." + name, "max must be >= min, got [" + FormatNumber(range.lo) +
                                         ", " + FormatNumber(range.hi) + "]");
      }
    }
    MF_RETURN_IF_ERROR(Bounded("fps", s_.fps, Bound::Positive()));
    if (s_.fps > 1000.0) return Bad("fps", "must be <= 1000, got " + FormatNumber(s_.fps));
    if (s_.seed > 1000000000ull) {
      return Bad("seed", "must be in [0, 1e9], got " + std::to_string(s_.seed));
    }
    // Camera and mount: their own Check()s, positioned at the section.
    const Status camera = s_.camera.Check();
    if (!camera.ok()) return Error{s_.Where("camera") + camera.error().message};
    const Distortion& d = s_.camera.distortion;
    for (double k : {d.k1, d.k2, d.p1, d.p2, d.k3}) {
      if (!std::isfinite(k)) return Bad("camera.distortion", "must be finite numbers");
    }
    MF_RETURN_IF_ERROR(Bounded("mount.forward", s_.mount.forward, Bound::Closed(-1.0, 1.0)));
    // A camera on a ground robot, below any indoor ceiling (DESIGN §8.3).
    MF_RETURN_IF_ERROR(Bounded("mount.height", s_.mount.height, Bound::PositiveAtMost(5.0)));
    const Status mount = s_.mount.Check();
    if (!mount.ok()) return Error{s_.Where("mount") + mount.error().message};
    MF_RETURN_IF_ERROR(Bounded("mount.robot_height", s_.robot_height, Bound::Positive()));
    const auto& profiles = KnownSensorProfiles();
    if (std::find(profiles.begin(), profiles.end(), s_.sensor) == profiles.end()) {
      const std::string suggestion = worlds::DidYouMean(s_.sensor, profiles);
      std::string list;
      for (size_t i = 0; i < profiles.size(); ++i) list += (i ? ", " : "") + profiles[i];
      return Bad("sensor", "unknown sensor profile " + QuoteText(s_.sensor) +
                               (suggestion.empty() ? " (known: " + list + ")"
                                                   : " (did you mean '" + suggestion + "'?)"));
    }
    const OdometryNoise& o = s_.odometry;
    const std::pair<const char*, double> odometry[] = {
        {"distance_sigma_per_m", o.distance_sigma_per_m},
        {"rotation_sigma_per_rad", o.rotation_sigma_per_rad},
        {"rotation_sigma_per_m", o.rotation_sigma_per_m},
        {"scale_bias_walk", o.scale_bias_walk},
        {"yaw_bias_walk", o.yaw_bias_walk}};
    for (const auto& [key, value] : odometry) {
      MF_RETURN_IF_ERROR(Bounded(std::string("odometry.") + key, value, Bound::NonNegative()));
    }
    if (s_.trajectory.kind == TrajectorySpec::Kind::kApproach) return CheckApproach();
    return CheckWaypoints();
  }

 private:
  Status CheckApproach() const {
    const ApproachSpec& a = s_.trajectory.approach;
    const std::string p = "trajectory.approach.";
    if (a.target.edge < 0 && a.target.kind.empty() && a.target.owner.empty() &&
        !a.target.near.has_value()) {
      return Bad(p + "target", "must give edge: <id>, or kind, owner and/or near: [x, y]");
    }
    if (a.target.near.has_value() && !a.target.near->allFinite()) {
      return Bad(p + "target.near", "must be finite");
    }
    if (!std::isfinite(a.angle) || std::abs(a.angle) > kMaxAngleDeg * kDeg + 1e-12) {
      return Bad(p + "angle_deg", "must be in [-80, 80], got " + Deg(a.angle));
    }
    MF_RETURN_IF_ERROR(Bounded(p + "distance", a.distance, Bound::Positive()));
    MF_RETURN_IF_ERROR(Bounded(p + "speed", a.speed, Bound::Positive()));
    MF_RETURN_IF_ERROR(Bounded(p + "accel", a.accel, Bound::Positive()));
    MF_RETURN_IF_ERROR(Bounded(p + "stop_distance", a.stop_distance, Bound::NonNegative()));
    if (!(a.stop_distance < a.distance)) {
      return Bad(p + "stop_distance", "must be < distance (" + FormatNumber(a.distance) +
                                          "), got " + FormatNumber(a.stop_distance));
    }
    MF_RETURN_IF_ERROR(Bounded(p + "lateral_offset", a.lateral_offset, Bound::NonNegative()));
    if (!(a.lateral_offset < a.distance)) {
      return Bad(p + "lateral_offset", "must be < distance (" + FormatNumber(a.distance) +
                                           "), got " + FormatNumber(a.lateral_offset));
    }
    if (a.along.has_value() && !std::isfinite(*a.along)) {
      return Bad(p + "along_deg", "must be finite");
    }
    return Status::Ok();
  }

  Status CheckWaypoints() const {
    const WaypointSpec& w = s_.trajectory.waypoints;
    const std::string p = "trajectory.waypoints.";
    if (w.start_pose.empty()) {
      MF_RETURN_IF_ERROR(Bounded(p + "start.x", w.start.x, Bound::Closed(-1e5, 1e5)));
      MF_RETURN_IF_ERROR(Bounded(p + "start.y", w.start.y, Bound::Closed(-1e5, 1e5)));
      MF_RETURN_IF_ERROR(Bounded(p + "start.yaw_deg", w.start.yaw, Bound::Any()));
    }
    if (w.segments.empty()) return Bad(p + "segments", "must have at least one segment");
    for (size_t i = 0; i < w.segments.size(); ++i) {
      const WaypointSegment& g = w.segments[i];
      const std::string q = Indexed(p + "segments", i) + ".";
      switch (g.kind) {
        case WaypointSegment::Kind::kStraight:
          MF_RETURN_IF_ERROR(Bounded(q + "straight", g.distance, Bound::Closed(-1e4, 1e4)));
          MF_RETURN_IF_ERROR(Bounded(q + "speed", g.speed, Bound::Positive()));
          MF_RETURN_IF_ERROR(Bounded(q + "accel", g.accel, Bound::Positive()));
          break;
        case WaypointSegment::Kind::kArc:
          MF_RETURN_IF_ERROR(Bounded(q + "arc.radius", g.radius, Bound::Positive()));
          if (!std::isfinite(g.angle) || std::abs(g.angle) > 3600.0 * kDeg) {
            return Bad(q + "arc.angle_deg", "must be in [-3600, 3600], got " + Deg(g.angle));
          }
          MF_RETURN_IF_ERROR(Bounded(q + "speed", g.speed, Bound::Positive()));
          MF_RETURN_IF_ERROR(Bounded(q + "accel", g.accel, Bound::Positive()));
          break;
        case WaypointSegment::Kind::kTurn:
          if (!std::isfinite(g.angle) || std::abs(g.angle) > 3600.0 * kDeg) {
            return Bad(q + "turn", "must be in [-3600, 3600] degrees, got " + Deg(g.angle));
          }
          if (!(g.rate > 0.0) || !std::isfinite(g.rate)) {
            return Bad(q + "rate_deg", "must be > 0, got " + Deg(g.rate));
          }
          if (!(g.angular_accel > 0.0) || !std::isfinite(g.angular_accel)) {
            return Bad(q + "accel_deg", "must be > 0, got " + Deg(g.angular_accel));
          }
          break;
        case WaypointSegment::Kind::kWait:
          MF_RETURN_IF_ERROR(Bounded(q + "wait", g.duration, Bound::Closed(0.0, 3600.0)));
          break;
      }
    }
    return Status::Ok();
  }

  const Scenario& s_;
};

}  // namespace

Status Scenario::Check() const { return Checker(*this).Run(); }

}  // namespace monofrontier::scenarios
