#include "scenarios/scenario_internal.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "worlds/expression.h"

namespace monofrontier::scenarios {
namespace {

namespace fs = std::filesystem;
using namespace internal;  // NOLINT: the shared helpers of scenario_internal.h

// ---------------------------------------------------------------------------
// YAML writing

// Shortest "%.*g" text that reads back to exactly `value`.
std::string Exact(double value) {
  if (value == 0.0) return "0";
  char buffer[64];
  for (int precision = 12; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char buffer[8];
      std::snprintf(buffer, sizeof(buffer), "\\x%02X", c);
      out += buffer;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string Key(const std::string& key) {
  // Parameter names are identifiers; quote anything else.
  return worlds::IsIdentifier(key) ? key : Quoted(key);
}

// Degrees that the loader (degrees * pi / 180) turns back into exactly
// `radians`, as short as possible: 30 rather than 29.999999999999996.
std::string ExactDeg(double radians) {
  if (radians == 0.0) return "0";
  const double degrees = radians / kDeg;
  // No exponent for angles: start with all integer digits.
  const int digits =
      std::abs(degrees) >= 1.0 ? static_cast<int>(std::log10(std::abs(degrees))) + 1 : 1;
  char buffer[64];
  for (int precision = std::min(digits, 17); precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, degrees);
    if (std::strtod(buffer, nullptr) * kPi / 180.0 == radians) return buffer;
  }
  return Exact(degrees);
}

}  // namespace

std::string ResolvedScenarioYaml(const ResolvedScenario& r, const std::string& program_version) {
  const Scenario& s = r.scenario;
  std::ostringstream y;
  y << "# Fully resolved scenario (monofrontier " << program_version
    << "). LoadScenario reads it\n"
       "# back; `set` holds every world parameter (jitter already drawn) and the\n"
       "# `resolved` section is a record that the loader ignores.\n";
  y << "name: " << Quoted(s.name) << "\n";
  y << "world: " << Quoted(fs::absolute(s.world).lexically_normal().string()) << "\n";
  y << "set: {";
  bool first = true;
  for (const auto& [name, value] : r.parameters_used) {
    y << (first ? "" : ", ") << Key(name) << ": " << Exact(value);
    first = false;
  }
  y << "}\n";
  y << "frontier_type: " << FrontierTypeName(s.frontier_type) << "\n";
  y << "seed: " << s.seed << "\n";
  y << "fps: " << Exact(s.fps) << "\n";
  const CameraIntrinsics& c = s.camera;
  y << "camera: {width: " << c.width << ", height: " << c.height << ", fx: " << Exact(c.fx)
    << ", fy: " << Exact(c.fy) << ", cx: " << Exact(c.cx) << ", cy: " << Exact(c.cy)
    << ", distortion: [" << Exact(c.distortion.k1) << ", " << Exact(c.distortion.k2) << ", "
    << Exact(c.distortion.p1) << ", " << Exact(c.distortion.p2) << ", "
    << Exact(c.distortion.k3) << "]}\n";
  y << "mount: {height: " << Exact(s.mount.height) << ", forward: " << Exact(s.mount.forward)
    << ", pitch_deg: " << ExactDeg(s.mount.pitch) << ", robot_radius: "
    << Exact(s.mount.robot_radius) << ", robot_height: " << Exact(s.robot_height) << "}\n";
  y << "sensor: " << Quoted(s.sensor) << "\n";
  const OdometryNoise& o = s.odometry;
  if (o.distance_sigma_per_m == 0 && o.rotation_sigma_per_rad == 0 &&
      o.rotation_sigma_per_m == 0 && o.scale_bias_walk == 0 && o.yaw_bias_walk == 0) {
    y << "odometry: perfect\n";
  } else {
    y << "odometry: {distance_sigma_per_m: " << Exact(o.distance_sigma_per_m)
      << ", rotation_sigma_per_rad: " << Exact(o.rotation_sigma_per_rad)
      << ", rotation_sigma_per_m: " << Exact(o.rotation_sigma_per_m)
      << ", scale_bias_walk: " << Exact(o.scale_bias_walk)
      << ", yaw_bias_walk: " << Exact(o.yaw_bias_walk) << "}\n";
  }
  y << "trajectory:\n";
  if (s.trajectory.kind == TrajectorySpec::Kind::kApproach) {
    const ApproachSpec& a = s.trajectory.approach;
    y << "  approach:\n";
    if (r.target.has_value()) {
      y << "    target: {edge: " << r.target->id << "}\n";
    } else if (a.target.edge >= 0) {
      y << "    target: {edge: " << a.target.edge << "}\n";
    }
    if (r.approach_face.has_value()) {
      y << "    along_deg: "
        << ExactDeg(std::atan2(r.approach_face->along.y(), r.approach_face->along.x())) << "\n";
    } else if (a.along.has_value()) {
      y << "    along_deg: " << ExactDeg(*a.along) << "\n";
    }
    y << "    angle_deg: " << ExactDeg(a.angle) << "\n";
    y << "    distance: " << Exact(a.distance) << "\n";
    y << "    speed: " << Exact(a.speed) << "\n";
    y << "    accel: " << Exact(a.accel) << "\n";
    y << "    stop_distance: " << Exact(a.stop_distance) << "\n";
    y << "    lateral_offset: " << Exact(a.lateral_offset) << "\n";
  } else {
    const WaypointSpec& w = s.trajectory.waypoints;
    const Pose2& start = r.trajectory.start();
    y << "  waypoints:\n";
    y << "    start: {x: " << Exact(start.x) << ", y: " << Exact(start.y)
      << ", yaw_deg: " << ExactDeg(start.yaw) << "}\n";
    y << "    segments:\n";
    for (const WaypointSegment& g : w.segments) {
      switch (g.kind) {
        case WaypointSegment::Kind::kStraight:
          y << "      - {straight: " << Exact(g.distance) << ", speed: " << Exact(g.speed)
            << ", accel: " << Exact(g.accel) << "}\n";
          break;
        case WaypointSegment::Kind::kArc:
          y << "      - {arc: {radius: " << Exact(g.radius) << ", angle_deg: "
            << ExactDeg(g.angle) << "}, speed: " << Exact(g.speed)
            << ", accel: " << Exact(g.accel) << "}\n";
          break;
        case WaypointSegment::Kind::kTurn:
          y << "      - {turn: " << ExactDeg(g.angle) << ", rate_deg: " << ExactDeg(g.rate)
            << ", accel_deg: " << ExactDeg(g.angular_accel) << "}\n";
          break;
        case WaypointSegment::Kind::kWait:
          y << "      - {wait: " << Exact(g.duration) << "}\n";
          break;
      }
    }
  }
  y << "resolved:\n";
  y << "  program_version: " << Quoted(program_version) << "\n";
  y << "  source: " << Quoted(s.source_path) << "\n";
  y << "  world_name: " << Quoted(r.world.name) << "\n";
  y << "  jitter: {";
  first = true;
  for (const auto& [name, range] : r.jitter_ranges) {
    y << (first ? "" : ", ") << Key(name) << ": [" << Exact(range.first) << ", "
      << Exact(range.second) << "]";
    first = false;
  }
  y << "}\n";
  if (r.target.has_value()) {
    const worlds::VerticalEdge& e = *r.target;
    y << "  target: {id: " << e.id << ", kind: " << Quoted(EdgeKindName(e.kind)) << ", owner: "
      << Quoted(e.owner) << ", base: [" << Exact(e.base.x()) << ", " << Exact(e.base.y())
      << "], z_bottom: " << Exact(e.z_bottom) << ", height: " << Exact(e.height) << "}\n";
    const EdgeSelector& sel = s.trajectory.approach.target;
    y << "  target_selector: {";
    if (sel.edge >= 0) {
      y << "edge: " << sel.edge;
    } else {
      std::vector<std::string> parts;
      if (!sel.kind.empty()) parts.push_back("kind: " + Quoted(sel.kind));
      if (!sel.owner.empty()) parts.push_back("owner: " + Quoted(sel.owner));
      if (sel.near.has_value()) {
        parts.push_back("near: [" + Exact(sel.near->x()) + ", " + Exact(sel.near->y()) + "]");
      }
      for (size_t i = 0; i < parts.size(); ++i) y << (i ? ", " : "") << parts[i];
    }
    y << "}\n";
    y << "  approach_angle_deg: " << ExactDeg(r.approach_angle_rad) << "\n";
    y << "  initial_distance: " << Exact(r.initial_distance_m) << "\n";
  }
  const Pose2& start = r.trajectory.start();
  y << "  start: {x: " << Exact(start.x) << ", y: " << Exact(start.y)
    << ", yaw_deg: " << ExactDeg(start.yaw) << "}\n";
  if (!r.stop_reason.empty()) y << "  stop_reason: " << r.stop_reason << "\n";
  y << "  frames: " << r.poses.size() << "\n";
  y << "  duration: " << Exact(r.trajectory.duration()) << "\n";
  return y.str();
}

}  // namespace monofrontier::scenarios