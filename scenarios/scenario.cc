#include "scenarios/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/files.h"
#include "worlds/expression.h"
#include "worlds/footprints.h"
#include "worlds/world_loader.h"
#include "worlds/yaml_fields.h"

namespace monofrontier::scenarios {
namespace {

namespace fs = std::filesystem;
using worlds::yaml_fields::Bound;
using worlds::yaml_fields::FormatNumber;
using worlds::yaml_fields::MakeError;
using worlds::yaml_fields::MapFields;
using worlds::yaml_fields::Position;
using worlds::yaml_fields::QuoteText;
using worlds::yaml_fields::Source;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr size_t kMaxFileBytes = 1u << 20;  // 1 MiB of scenario YAML
constexpr size_t kMaxSegments = 10000;
constexpr size_t kMaxNamed = 1000;  // set / jitter entries
// The approach stops this much short of an obstacle (clearance margin over
// the robot radius, metres), checked every kFreeStep metres.
constexpr double kObstacleMargin = 0.02;
constexpr double kFreeStep = 0.005;
// An approach shortened by an obstacle must still drive this far (metres).
constexpr double kMinApproachTravel = 0.1;
// Line-of-sight test stops this short of the target's base (the oracle's
// kEdgeOcclusionSlack).
constexpr double kSightSlack = 0.01;
constexpr double kMaxAngleDeg = 80.0;

const std::vector<std::string> kRootKeys = {
    "name", "world",  "set",    "jitter",   "frontier_type", "seed",      "fps",
    "camera", "mount", "sensor", "odometry", "trajectory",    "resolved"};

std::string Deg(double radians) { return FormatNumber(radians / kDeg); }

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string text = buffer;
  if (text.find_first_not_of("-0.") == std::string::npos && text[0] == '-') text = text.substr(1);
  return text;
}

std::string Point(const Eigen::Vector2d& p) {
  return "(" + Fixed(p.x(), 2) + ", " + Fixed(p.y(), 2) + ")";
}

std::string Indexed(const std::string& list, size_t i) {
  return list + "[" + std::to_string(i) + "]";
}

// ---------------------------------------------------------------------------
// Parsing

class Parser {
 public:
  explicit Parser(const std::string& path) {
    source_.path = path;
    scenario_.source_path = path;
  }

  Result<Scenario> Parse(const YAML::Node& root) {
    if (!root.IsMap()) {
      return MakeError(source_, root.Mark(), "",
                       "the document must be a map of scenario keys, got " +
                           worlds::yaml_fields::Describe(root));
    }
    MF_RETURN_IF_ERROR(MapFields::Open(source_, root, "", kRootKeys, &root_));
    Record(root_);
    MF_RETURN_IF_ERROR(root_.String("name", &scenario_.name, /*required=*/true));
    MF_RETURN_IF_ERROR(ReadWorld());
    MF_RETURN_IF_ERROR(ReadSet());
    MF_RETURN_IF_ERROR(ReadJitter());
    int type = static_cast<int>(scenario_.frontier_type);
    MF_RETURN_IF_ERROR(root_.Enum("frontier_type", FrontierTypeNames(), &type));
    scenario_.frontier_type = static_cast<FrontierType>(type);
    if (root_.Has("seed")) {
      int seed = 0;
      MF_RETURN_IF_ERROR(root_.Integer("seed", &seed));
      if (seed < 0) {
        return MakeError(source_, root_.MarkOf("seed"), "seed",
                         "must be >= 0, got " + std::to_string(seed));
      }
      scenario_.seed = static_cast<uint64_t>(seed);
    }
    MF_RETURN_IF_ERROR(root_.Number("fps", &scenario_.fps));
    MF_RETURN_IF_ERROR(ReadCamera());
    MF_RETURN_IF_ERROR(ReadMount());
    MF_RETURN_IF_ERROR(root_.String("sensor", &scenario_.sensor));
    MF_RETURN_IF_ERROR(ReadOdometry());
    MF_RETURN_IF_ERROR(ReadTrajectory());
    // `resolved` is a record written by ResolvedScenarioYaml; not read.
    return std::move(scenario_);
  }

 private:
  // Remembers where each key of `fields` was given.
  void Record(const MapFields& fields) {
    for (const MapFields::Entry& entry : fields.entries()) {
      scenario_.positions[fields.Path(entry.key)] = Position(source_, fields.MarkOf(entry.key));
    }
  }

  Status Open(const MapFields& parent, const std::string& key,
              const std::vector<std::string>& allowed, MapFields* out) {
    MF_RETURN_IF_ERROR(MapFields::Open(source_, parent.Value(key), parent.Path(key), allowed, out,
                                       parent.MarkOf(key)));
    Record(*out);
    return Status::Ok();
  }

  Status ReadWorld() {
    MF_RETURN_IF_ERROR(root_.String("world", &scenario_.world, /*required=*/true));
    if (scenario_.world.empty()) {
      return MakeError(source_, root_.MarkOf("world"), "world", "must not be empty");
    }
    const fs::path world(scenario_.world);
    if (world.is_relative()) {
      const fs::path dir = fs::path(source_.path).parent_path();
      scenario_.world = (dir / world).lexically_normal().string();
    }
    return Status::Ok();
  }

  Status ReadSet() {
    if (!root_.Has("set")) return Status::Ok();
    MapFields set;
    MF_RETURN_IF_ERROR(MapFields::OpenNamed(source_, root_.Value("set"), "set", kMaxNamed, &set));
    Record(set);
    for (const MapFields::Entry& entry : set.entries()) {
      double value = 0.0;
      MF_RETURN_IF_ERROR(set.Number(entry.key, &value));
      scenario_.set[entry.key] = value;
    }
    return Status::Ok();
  }

  Status ReadJitter() {
    if (!root_.Has("jitter")) return Status::Ok();
    const YAML::Node& node = root_.Value("jitter");
    if (node.IsScalar()) {
      return root_.Bool("jitter", &scenario_.jitter_all);
    }
    if (!node.IsMap() && !node.IsNull()) {
      return MakeError(source_, root_.MarkOf("jitter"), "jitter",
                       "must be true, false or a map of parameter: [min, max], got " +
                           worlds::yaml_fields::Describe(node));
    }
    MapFields jitter;
    MF_RETURN_IF_ERROR(MapFields::OpenNamed(source_, node, "jitter", kMaxNamed, &jitter));
    Record(jitter);
    for (const MapFields::Entry& entry : jitter.entries()) {
      JitterRange range;
      if (entry.value.IsScalar()) {
        bool on = false;
        MF_RETURN_IF_ERROR(jitter.Bool(entry.key, &on));
        if (!on) continue;
        range.declared = true;
      } else if (entry.value.IsSequence() && entry.value.size() == 2) {
        Eigen::Vector2d lo_hi;
        MF_RETURN_IF_ERROR(jitter.Vec2(entry.key, &lo_hi));
        range.lo = lo_hi.x();
        range.hi = lo_hi.y();
      } else {
        return MakeError(source_, jitter.MarkOf(entry.key), jitter.Path(entry.key),
                         "must be [min, max] or true (the declared range), got " +
                             worlds::yaml_fields::Describe(entry.value));
      }
      scenario_.jitter[entry.key] = range;
    }
    return Status::Ok();
  }

  Status ReadCamera() {
    if (!root_.Has("camera")) return Status::Ok();
    MapFields camera;
    MF_RETURN_IF_ERROR(
        Open(root_, "camera", {"width", "height", "fx", "fy", "cx", "cy", "distortion"}, &camera));
    CameraIntrinsics& c = scenario_.camera;
    MF_RETURN_IF_ERROR(camera.Integer("width", &c.width));
    MF_RETURN_IF_ERROR(camera.Integer("height", &c.height));
    MF_RETURN_IF_ERROR(camera.Number("fx", &c.fx));
    MF_RETURN_IF_ERROR(camera.Number("fy", &c.fy));
    MF_RETURN_IF_ERROR(camera.Number("cx", &c.cx));
    MF_RETURN_IF_ERROR(camera.Number("cy", &c.cy));
    if (camera.Has("distortion")) {
      const YAML::Node& list = camera.Value("distortion");
      if (!list.IsSequence() || list.size() != 5) {
        return MakeError(source_, camera.MarkOf("distortion"), camera.Path("distortion"),
                         "must be a list of 5 numbers [k1, k2, p1, p2, k3]");
      }
      double* fields[5] = {&c.distortion.k1, &c.distortion.k2, &c.distortion.p1,
                           &c.distortion.p2, &c.distortion.k3};
      for (size_t i = 0; i < 5; ++i) {
        MF_RETURN_IF_ERROR(worlds::yaml_fields::ReadNumber(
            source_, list[i], Indexed(camera.Path("distortion"), i), fields[i]));
      }
    }
    return Status::Ok();
  }

  Status ReadMount() {
    if (!root_.Has("mount")) return Status::Ok();
    MapFields mount;
    MF_RETURN_IF_ERROR(Open(root_, "mount",
                            {"height", "forward", "pitch_deg", "robot_radius", "robot_height"},
                            &mount));
    MF_RETURN_IF_ERROR(mount.Number("height", &scenario_.mount.height));
    MF_RETURN_IF_ERROR(mount.Number("forward", &scenario_.mount.forward));
    MF_RETURN_IF_ERROR(mount.Degrees("pitch_deg", &scenario_.mount.pitch));
    MF_RETURN_IF_ERROR(mount.Number("robot_radius", &scenario_.mount.robot_radius));
    MF_RETURN_IF_ERROR(mount.Number("robot_height", &scenario_.robot_height));
    return Status::Ok();
  }

  Status ReadOdometry() {
    if (!root_.Has("odometry")) return Status::Ok();
    const YAML::Node& node = root_.Value("odometry");
    OdometryNoise& o = scenario_.odometry;
    if (node.IsScalar()) {
      int which = 0;
      MF_RETURN_IF_ERROR(root_.Enum("odometry", {"perfect"}, &which));
      o.distance_sigma_per_m = o.rotation_sigma_per_rad = o.rotation_sigma_per_m = 0.0;
      o.scale_bias_walk = o.yaw_bias_walk = 0.0;
      return Status::Ok();
    }
    MapFields odometry;
    MF_RETURN_IF_ERROR(Open(root_, "odometry",
                            {"distance_sigma_per_m", "rotation_sigma_per_rad",
                             "rotation_sigma_per_m", "scale_bias_walk", "yaw_bias_walk"},
                            &odometry));
    MF_RETURN_IF_ERROR(odometry.Number("distance_sigma_per_m", &o.distance_sigma_per_m));
    MF_RETURN_IF_ERROR(odometry.Number("rotation_sigma_per_rad", &o.rotation_sigma_per_rad));
    MF_RETURN_IF_ERROR(odometry.Number("rotation_sigma_per_m", &o.rotation_sigma_per_m));
    MF_RETURN_IF_ERROR(odometry.Number("scale_bias_walk", &o.scale_bias_walk));
    MF_RETURN_IF_ERROR(odometry.Number("yaw_bias_walk", &o.yaw_bias_walk));
    return Status::Ok();
  }

  Status ReadTrajectory() {
    if (!root_.Has("trajectory")) return root_.Missing("trajectory");
    // Collision messages point at the `trajectory:` key itself.
    for (const MapFields::Entry& entry : root_.entries()) {
      if (entry.key == "trajectory") {
        scenario_.positions["trajectory"] = Position(source_, entry.key_node.Mark());
      }
    }
    MapFields trajectory;
    MF_RETURN_IF_ERROR(Open(root_, "trajectory", {"approach", "waypoints"}, &trajectory));
    const bool approach = trajectory.Has("approach");
    const bool waypoints = trajectory.Has("waypoints");
    if (approach == waypoints) {
      return MakeError(source_, root_.MarkOf("trajectory"), "trajectory",
                       approach ? "give either approach or waypoints, not both"
                                : "must have approach or waypoints");
    }
    if (approach) {
      scenario_.trajectory.kind = TrajectorySpec::Kind::kApproach;
      return ReadApproach(trajectory);
    }
    scenario_.trajectory.kind = TrajectorySpec::Kind::kWaypoints;
    return ReadWaypoints(trajectory);
  }

  Status ReadApproach(const MapFields& trajectory) {
    MapFields approach;
    MF_RETURN_IF_ERROR(Open(trajectory, "approach",
                            {"target", "angle_deg", "distance", "speed", "accel",
                             "stop_distance", "lateral_offset", "along_deg"},
                            &approach));
    ApproachSpec& a = scenario_.trajectory.approach;
    if (!approach.Has("target")) return approach.Missing("target");
    MapFields target;
    MF_RETURN_IF_ERROR(Open(approach, "target", {"edge", "kind", "owner", "near"}, &target));
    if (target.Has("edge")) {
      for (const char* other : {"kind", "owner", "near"}) {
        if (target.Has(other)) {
          return MakeError(source_, target.MarkOf(other), target.Path(other),
                           "not allowed with edge (an id selects the edge by itself)");
        }
      }
      MF_RETURN_IF_ERROR(target.Integer("edge", &a.target.edge));
      if (a.target.edge < 0) {
        return MakeError(source_, target.MarkOf("edge"), target.Path("edge"),
                         "must be >= 0, got " + std::to_string(a.target.edge));
      }
    } else {
      if (!target.Has("kind") && !target.Has("owner") && !target.Has("near")) {
        return MakeError(source_, approach.MarkOf("target"), approach.Path("target"),
                         "must give edge: <id>, or kind, owner and/or near: [x, y]");
      }
      MF_RETURN_IF_ERROR(target.String("kind", &a.target.kind));
      MF_RETURN_IF_ERROR(target.String("owner", &a.target.owner));
      if (target.Has("near")) {
        Eigen::Vector2d near;
        MF_RETURN_IF_ERROR(target.Vec2("near", &near));
        a.target.near = near;
      }
    }
    MF_RETURN_IF_ERROR(approach.Degrees("angle_deg", &a.angle));
    MF_RETURN_IF_ERROR(approach.Number("distance", &a.distance));
    MF_RETURN_IF_ERROR(approach.Number("speed", &a.speed));
    MF_RETURN_IF_ERROR(approach.Number("accel", &a.accel));
    MF_RETURN_IF_ERROR(approach.Number("stop_distance", &a.stop_distance));
    MF_RETURN_IF_ERROR(approach.Number("lateral_offset", &a.lateral_offset));
    if (approach.Has("along_deg")) {
      double along = 0.0;
      MF_RETURN_IF_ERROR(approach.Degrees("along_deg", &along));
      a.along = along;
    }
    return Status::Ok();
  }

  Status ReadWaypoints(const MapFields& trajectory) {
    MapFields waypoints;
    MF_RETURN_IF_ERROR(Open(trajectory, "waypoints", {"start", "segments"}, &waypoints));
    WaypointSpec& w = scenario_.trajectory.waypoints;
    if (waypoints.Has("start")) {
      const YAML::Node& start = waypoints.Value("start");
      if (start.IsScalar()) {
        MF_RETURN_IF_ERROR(waypoints.String("start", &w.start_pose));
      } else {
        MapFields pose;
        MF_RETURN_IF_ERROR(Open(waypoints, "start", {"x", "y", "yaw_deg"}, &pose));
        w.start_pose.clear();
        MF_RETURN_IF_ERROR(pose.Number("x", &w.start.x, Bound::Any(), /*required=*/true));
        MF_RETURN_IF_ERROR(pose.Number("y", &w.start.y, Bound::Any(), /*required=*/true));
        MF_RETURN_IF_ERROR(pose.Degrees("yaw_deg", &w.start.yaw));
      }
    }
    if (!waypoints.Has("segments")) return waypoints.Missing("segments");
    const YAML::Node& list = waypoints.Value("segments");
    const std::string list_path = waypoints.Path("segments");
    MF_RETURN_IF_ERROR(
        worlds::yaml_fields::CheckList(source_, list, list_path, kMaxSegments));
    if (list.size() == 0) {
      return MakeError(source_, waypoints.MarkOf("segments"), list_path,
                       "must have at least one segment");
    }
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Indexed(list_path, i);
      const YAML::Node& item = list[i];
      scenario_.positions[path] = Position(source_, item.Mark());
      static const std::vector<std::string> kKinds = {"straight", "arc", "turn", "wait"};
      std::vector<std::string> present;
      if (item.IsMap()) {
        for (auto it = item.begin(); it != item.end(); ++it) {
          if (!it->first.IsScalar()) continue;
          for (const std::string& kind : kKinds) {
            if (it->first.Scalar() == kind) present.push_back(kind);
          }
        }
      }
      if (present.size() != 1) {
        return MakeError(source_, item.Mark(), path,
                         present.empty()
                             ? "must be a map with one of: straight, arc, turn, wait"
                             : "must have exactly one of straight, arc, turn, wait, got " +
                                   present[0] + " and " + present[1]);
      }
      WaypointSegment segment;
      MapFields fields;
      if (present[0] == "straight") {
        segment.kind = WaypointSegment::Kind::kStraight;
        MF_RETURN_IF_ERROR(
            MapFields::Open(source_, item, path, {"straight", "speed", "accel"}, &fields));
        Record(fields);
        MF_RETURN_IF_ERROR(fields.Number("straight", &segment.distance));
        MF_RETURN_IF_ERROR(fields.Number("speed", &segment.speed));
        MF_RETURN_IF_ERROR(fields.Number("accel", &segment.accel));
      } else if (present[0] == "arc") {
        segment.kind = WaypointSegment::Kind::kArc;
        MF_RETURN_IF_ERROR(
            MapFields::Open(source_, item, path, {"arc", "speed", "accel"}, &fields));
        Record(fields);
        MapFields arc;
        MF_RETURN_IF_ERROR(Open(fields, "arc", {"radius", "angle_deg"}, &arc));
        MF_RETURN_IF_ERROR(arc.Number("radius", &segment.radius, Bound::Any(), true));
        if (!arc.Has("angle_deg")) return arc.Missing("angle_deg");
        MF_RETURN_IF_ERROR(arc.Degrees("angle_deg", &segment.angle));
        MF_RETURN_IF_ERROR(fields.Number("speed", &segment.speed));
        MF_RETURN_IF_ERROR(fields.Number("accel", &segment.accel));
      } else if (present[0] == "turn") {
        segment.kind = WaypointSegment::Kind::kTurn;
        MF_RETURN_IF_ERROR(
            MapFields::Open(source_, item, path, {"turn", "rate_deg", "accel_deg"}, &fields));
        Record(fields);
        MF_RETURN_IF_ERROR(fields.Degrees("turn", &segment.angle));
        MF_RETURN_IF_ERROR(fields.Degrees("rate_deg", &segment.rate));
        MF_RETURN_IF_ERROR(fields.Degrees("accel_deg", &segment.angular_accel));
      } else {
        segment.kind = WaypointSegment::Kind::kWait;
        MF_RETURN_IF_ERROR(MapFields::Open(source_, item, path, {"wait"}, &fields));
        Record(fields);
        MF_RETURN_IF_ERROR(fields.Number("wait", &segment.duration));
      }
      w.segments.push_back(segment);
    }
    return Status::Ok();
  }

  Source source_;
  MapFields root_;
  Scenario scenario_;
};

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

// ---------------------------------------------------------------------------
// Resolution

std::string EdgeLabel(const worlds::VerticalEdge& edge) {
  return "edges[" + std::to_string(edge.id) + "] (" + edge.kind + " of " + edge.owner + " at " +
         Point(edge.base) + ")";
}

// The owner names a selector may use: "walls[2]" and the element's name.
std::map<std::string, std::string> OwnerNames(const worlds::World& world) {
  std::map<std::string, std::string> names;
  auto add = [&](const std::string& list, size_t i, const std::string& name) {
    names[Indexed(list, i)] = Indexed(list, i);
    if (!name.empty() && !names.count(name)) names[name] = Indexed(list, i);
  };
  for (size_t i = 0; i < world.walls.size(); ++i) add("walls", i, world.walls[i].name);
  for (size_t i = 0; i < world.doors.size(); ++i) add("doors", i, world.doors[i].name);
  for (size_t i = 0; i < world.windows.size(); ++i) add("windows", i, world.windows[i].name);
  for (size_t i = 0; i < world.desks.size(); ++i) add("desks", i, world.desks[i].name);
  for (size_t i = 0; i < world.props.size(); ++i) add("props", i, world.props[i].name);
  return names;
}

Result<worlds::VerticalEdge> SelectTarget(const Scenario& s, const worlds::World& world,
                                          const std::vector<worlds::VerticalEdge>& edges) {
  const EdgeSelector& sel = s.trajectory.approach.target;
  const std::string field = "trajectory.approach.target";
  auto bad = [&](const std::string& sub, const std::string& message) {
    const std::string f = sub.empty() ? field : field + "." + sub;
    return Error{s.Where(f) + f + ": " + message};
  };
  const std::string world_label = "world '" + world.name + "'";
  if (sel.edge >= 0) {
    if (sel.edge >= static_cast<int>(edges.size())) {
      return bad("edge", "no candidate edge " + std::to_string(sel.edge) + " in " + world_label +
                             " (it has " + std::to_string(edges.size()) + ", ids 0.." +
                             std::to_string(static_cast<int>(edges.size()) - 1) + ")");
    }
    return edges[sel.edge];
  }
  std::string owner;
  if (!sel.owner.empty()) {
    const auto names = OwnerNames(world);
    const auto it = names.find(sel.owner);
    if (it == names.end()) {
      std::vector<std::string> candidates;
      for (const auto& [name, canonical] : names) candidates.push_back(name);
      const std::string suggestion = worlds::DidYouMean(sel.owner, candidates);
      return bad("owner", "no element " + QuoteText(sel.owner) + " in " + world_label +
                              (suggestion.empty() ? " (use e.g. walls[0] or an element's name)"
                                                  : " (did you mean '" + suggestion + "'?)"));
    }
    owner = it->second;
  }
  std::vector<const worlds::VerticalEdge*> matches;
  std::set<std::string> kinds_present;
  for (const worlds::VerticalEdge& edge : edges) {
    if (!owner.empty() && edge.owner != owner) continue;
    kinds_present.insert(edge.kind);
    if (!sel.kind.empty() && edge.kind != sel.kind) continue;
    matches.push_back(&edge);
  }
  if (matches.empty()) {
    std::string kinds;
    for (const std::string& k : kinds_present) kinds += (kinds.empty() ? "" : ", ") + k;
    const std::string scope = owner.empty() ? world_label : owner + " of " + world_label;
    if (kinds.empty()) return bad("", "no candidate edges on " + scope);
    const std::vector<std::string> list(kinds_present.begin(), kinds_present.end());
    const std::string suggestion = worlds::DidYouMean(sel.kind, list);
    return bad("kind", "no candidate edge of kind " + QuoteText(sel.kind) + " on " + scope +
                           (suggestion.empty() ? "" : " (did you mean '" + suggestion + "'?)") +
                           "; kinds present: " + kinds);
  }
  if (sel.near.has_value()) {
    const worlds::VerticalEdge* best = matches[0];
    for (const worlds::VerticalEdge* edge : matches) {
      if ((edge->base - *sel.near).norm() < (best->base - *sel.near).norm()) best = edge;
    }
    return *best;
  }
  if (matches.size() > 1) {
    std::string list;
    for (size_t i = 0; i < matches.size() && i < 6; ++i) {
      list += (i ? ", " : "") + EdgeLabel(*matches[i]);
    }
    if (matches.size() > 6) list += ", ...";
    return bad("", std::to_string(matches.size()) +
                       " candidate edges match; add near: [x, y] or use edge: <id> (" + list + ")");
  }
  return *matches[0];
}

// Why the approach along `face` cannot start, or "" when it can.
std::string ApproachProblem(const Scenario& s, const worlds::World& world,
                            const std::vector<worlds::Footprint>& footprints,
                            const worlds::VerticalEdge& edge, const ApproachGeometry& g) {
  const double radius = s.mount.robot_radius;
  const std::optional<Collision> collision =
      FirstCollision({TimedPose{0.0, g.start}}, footprints, world.floor.polygon, radius);
  if (collision.has_value()) return collision->Describe(radius);
  // Field of view: some part of the edge's vertical extent projects into
  // the image.
  const Eigen::Isometry3d cam_from_world = WorldFromCamera(g.start, s.mount).inverse();
  const CameraIntrinsics& camera = s.camera;
  bool in_view = false;
  constexpr int kSamples = 16;
  for (int i = 0; i <= kSamples && !in_view; ++i) {
    const double z = edge.z_bottom + (edge.height - edge.z_bottom) * i / kSamples;
    const Eigen::Vector3d p = cam_from_world * Eigen::Vector3d(edge.base.x(), edge.base.y(), z);
    if (p.z() <= 1e-3) continue;
    const Eigen::Vector2d uv = camera.Project(p);
    in_view = uv.x() >= -0.5 && uv.x() <= camera.width - 0.5 && uv.y() >= -0.5 &&
              uv.y() <= camera.height - 0.5;
  }
  if (!in_view) {
    const Eigen::Vector3d p =
        cam_from_world * Eigen::Vector3d(edge.base.x(), edge.base.y(), s.mount.height);
    const double bearing = std::atan2(std::abs(p.x()), p.z()) / kDeg;
    const double half_fov = std::atan(0.5 * camera.width / camera.fx) / kDeg;
    return "the target is not in the camera's field of view at the start: it is " +
           Fixed(bearing, 1) + " deg off the optical axis, the horizontal half field of view is " +
           Fixed(half_fov, 1) + " deg (reduce lateral_offset or the angle, or increase distance)";
  }
  std::string blocker;
  if (SegmentBlocked(g.camera_start, edge.base, kSightSlack, footprints, &blocker)) {
    return "the target is hidden behind " + blocker + " at the start (line of sight from " +
           Point(g.camera_start) + ")";
  }
  return "";
}

double AngleBetween(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)));
}

Status BuildApproach(const Scenario& s, const worlds::World& world,
                     const std::vector<worlds::Footprint>& footprints, ResolvedScenario* out) {
  const ApproachSpec& a = s.trajectory.approach;
  const std::vector<worlds::VerticalEdge> edges =
      worlds::CandidateVerticalEdges(world, s.mount.height);
  Result<worlds::VerticalEdge> target = SelectTarget(s, world, edges);
  if (!target.ok()) return target.error();
  const worlds::VerticalEdge& edge = *target;
  std::vector<ApproachFace> faces = ApproachFaces(world, edge);
  if (faces.empty()) {
    return Error{s.Where("trajectory.approach.target") + "trajectory.approach.target: " +
                 EdgeLabel(edge) + " lies on no wall, door, desk or prop face to drive along"};
  }
  auto face_deg = [](const ApproachFace& f) {
    return Fixed(std::atan2(f.along.y(), f.along.x()) / kDeg, 1);
  };
  if (a.along.has_value()) {
    const Eigen::Vector2d want(std::cos(*a.along), std::sin(*a.along));
    const ApproachFace* best = nullptr;
    for (const ApproachFace& f : faces) {
      if (best == nullptr || AngleBetween(f.along, want) < AngleBetween(best->along, want)) best = &f;
    }
    if (AngleBetween(best->along, want) > 45.0 * kDeg + 1e-9) {
      std::string list;
      for (const ApproachFace& f : faces) list += (list.empty() ? "" : ", ") + face_deg(f);
      return Error{s.Where("trajectory.approach.along_deg") +
                   "trajectory.approach.along_deg: no face of " + EdgeLabel(edge) +
                   " runs within 45 deg of " + Deg(*a.along) + " deg; its faces run along " + list +
                   " deg"};
    }
    faces = {*best};
  }
  std::vector<std::string> problems;
  std::optional<ApproachGeometry> chosen;
  std::optional<ApproachFace> chosen_face;
  for (const ApproachFace& face : faces) {
    Result<ApproachGeometry> g = ComputeApproach(edge.base, face, a.angle, a.distance,
                                                 a.lateral_offset, a.stop_distance,
                                                 s.mount.forward);
    std::string problem = g.ok() ? ApproachProblem(s, world, footprints, edge, *g)
                                 : g.error().message;
    if (problem.empty()) {
      chosen = *g;
      chosen_face = face;
      break;
    }
    problems.push_back(problem);
  }
  const std::string where = s.Where("trajectory") + "trajectory: ";
  if (!chosen.has_value()) {
    if (faces.size() == 1) {
      return Error{where + problems[0] + " (approaching " + EdgeLabel(edge) + " along " +
                   face_deg(faces[0]) + " deg)"};
    }
    std::string list;
    for (size_t i = 0; i < faces.size(); ++i) {
      list += (i ? "; " : "") + std::string("along ") + face_deg(faces[i]) + " deg (" +
              faces[i].label + "): " + problems[i];
    }
    return Error{where + "no face of " + EdgeLabel(edge) + " gives a feasible approach: " + list};
  }
  ApproachGeometry g = *chosen;
  const Eigen::Vector2d base_start(g.start.x, g.start.y);
  const double free = FreeLength(base_start, g.heading, g.travel, footprints,
                                 world.floor.polygon, s.mount.robot_radius, kObstacleMargin,
                                 kFreeStep);
  out->stop_reason = g.stop_reason;
  if (free < g.travel) {
    if (free < kMinApproachTravel) {
      const Eigen::Vector2d blocked = base_start + (free + kFreeStep) * g.heading;
      std::string owner;
      ObstacleClearance(footprints, blocked, &owner);
      return Error{where + "the approach to " + EdgeLabel(edge) + " is blocked after " +
                   Fixed(free, 2) + " m at " + Point(blocked) + " m" +
                   (owner.empty() ? "" : " by " + owner) +
                   " (reduce the angle or increase lateral_offset)"};
    }
    g.travel = free;
    out->stop_reason = "obstacle";
  }
  out->trajectory = Trajectory(g.start);
  out->trajectory.AddStraight(g.travel, a.speed, a.accel);
  out->target = edge;
  out->approach_face = *chosen_face;
  out->approach_angle_rad =
      std::atan2(-g.heading.dot(chosen_face->free_normal), g.heading.dot(chosen_face->along));
  out->initial_distance_m = (g.camera_start - edge.base).norm();
  return Status::Ok();
}

Status BuildWaypoints(const Scenario& s, const worlds::World& world, ResolvedScenario* out) {
  const WaypointSpec& w = s.trajectory.waypoints;
  Pose2 start = w.start;
  if (!w.start_pose.empty()) {
    if (w.start_pose == "start") {
      start = world.start;
    } else if (world.poses.count(w.start_pose)) {
      start = world.poses.at(w.start_pose);
    } else {
      std::vector<std::string> names = {"start"};
      for (const auto& [name, pose] : world.poses) names.push_back(name);
      const std::string suggestion = worlds::DidYouMean(w.start_pose, names);
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      const std::string f = "trajectory.waypoints.start";
      return Error{s.Where(f) + f + ": no pose " + QuoteText(w.start_pose) + " in world '" +
                   world.name + "'" +
                   (suggestion.empty() ? " (poses: " + list + ")"
                                       : " (did you mean '" + suggestion + "'?)")};
    }
  }
  Trajectory trajectory(start);
  for (const WaypointSegment& g : w.segments) {
    switch (g.kind) {
      case WaypointSegment::Kind::kStraight:
        trajectory.AddStraight(g.distance, g.speed, g.accel);
        break;
      case WaypointSegment::Kind::kArc:
        trajectory.AddArc(g.radius, g.angle, g.speed, g.accel);
        break;
      case WaypointSegment::Kind::kTurn:
        trajectory.AddTurn(g.angle, g.rate, g.angular_accel);
        break;
      case WaypointSegment::Kind::kWait:
        trajectory.AddWait(g.duration);
        break;
    }
  }
  out->trajectory = trajectory;
  out->approach_angle_rad = std::numeric_limits<double>::quiet_NaN();
  out->initial_distance_m = std::numeric_limits<double>::quiet_NaN();
  return Status::Ok();
}

// Uniform in [lo, hi] from 53 random bits; independent of the standard
// library's distribution implementation, so datasets agree across builds.
double DrawUniform(uint64_t seed, double lo, double hi) {
  std::mt19937_64 rng(seed);
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::clamp(lo + u * (hi - lo), lo, hi);
}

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

// ---------------------------------------------------------------------------
// Public API

const char* FrontierTypeName(FrontierType type) {
  switch (type) {
    case FrontierType::kCorridor: return "corridor";
    case FrontierType::kDoor: return "door";
    case FrontierType::kDesk: return "desk";
    case FrontierType::kNone: return "none";
  }
  return "none";
}

const std::vector<std::string>& FrontierTypeNames() {
  static const std::vector<std::string> kNames = {"corridor", "door", "desk", "none"};
  return kNames;
}

const std::vector<std::string>& KnownSensorProfiles() {
  // Kept equal to renderer::SensorProfileNames() (tested in sensor_profiles_test.cc;
  // this library does not link the renderer).
  static const std::vector<std::string> kNames = {"ideal", "kinect_v1", "kinect_v1_motion_blur",
                                                  "low_light"};
  return kNames;
}

std::string Scenario::Where(const std::string& field) const {
  std::string f = field;
  while (!f.empty()) {
    const auto it = positions.find(f);
    if (it != positions.end()) return it->second + ": ";
    const size_t cut = f.find_last_of(".[");
    if (cut == std::string::npos) break;
    f = f.substr(0, cut);
  }
  return source_path.empty() ? "" : source_path + ": ";
}

Status Scenario::Check() const { return Checker(*this).Run(); }

Result<Scenario> LoadScenarioFromNode(const YAML::Node& root, const std::string& path) {
  try {
    Result<Scenario> scenario = Parser(path).Parse(root);
    if (!scenario.ok()) return scenario;
    MF_RETURN_IF_ERROR(scenario->Check());
    return scenario;
  } catch (const std::exception& e) {
    // The readers never convert through throwing yaml-cpp calls; a last
    // line of defence so a malformed file can never crash the caller.
    return Error{path + ": cannot read the scenario: " + e.what()};
  }
}

Result<Scenario> LoadScenarioFromString(const std::string& yaml, const std::string& path) {
  Result<YAML::Node> root = worlds::yaml_fields::ParseSingleDocument(
      yaml, path, kMaxFileBytes,
      "empty document (expected a map with at least 'name', 'world' and 'trajectory')",
      "more than one YAML document (a scenario file holds exactly one)");
  if (!root.ok()) return root.error();
  return LoadScenarioFromNode(*root, path);
}

Result<Scenario> LoadScenario(const std::string& path) {
  Result<std::string> text = ReadFile(path);
  if (!text.ok()) return text.error();
  return LoadScenarioFromString(*text, path);
}

uint64_t DeriveSeed(uint64_t seed, const std::string& stream) {
  uint64_t hash = 1469598103934665603ull;  // FNV-1a
  for (const char c : stream) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  uint64_t z = (seed ^ hash) + 0x9e3779b97f4a7c15ull;  // splitmix64
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

Result<ResolvedScenario> ResolveScenario(const Scenario& s) {
  MF_RETURN_IF_ERROR(s.Check());
  ResolvedScenario out;
  out.scenario = s;

  // The declared parameters, to check `set` and `jitter` against.
  Result<worlds::World> declared = worlds::LoadWorld(s.world);
  if (!declared.ok()) return Error{s.Where("world") + "world: " + declared.error().message};
  std::map<std::string, worlds::Parameter> params;
  std::vector<std::string> names;
  for (const worlds::Parameter& p : declared->parameters) {
    params[p.name] = p;
    names.push_back(p.name);
  }
  const std::string world_label = "world '" + declared->name + "'";
  auto unknown = [&](const std::string& field, const std::string& name) {
    const std::string suggestion = worlds::DidYouMean(name, names);
    std::string hint;
    if (!suggestion.empty()) {
      hint = " (did you mean '" + suggestion + "'?)";
    } else if (names.empty()) {
      hint = " (it has no parameters)";
    } else {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      hint = " (its parameters: " + list + ")";
    }
    return Error{s.Where(field) + field + ": unknown parameter of " + world_label + hint};
  };
  auto range_text = [](double lo, double hi) {
    return "[" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
  };
  worlds::WorldLoadOptions options;
  for (const auto& [name, value] : s.set) {
    const std::string field = "set." + name;
    if (!params.count(name)) return unknown(field, name);
    const worlds::Parameter& p = params.at(name);
    if (value < p.min || value > p.max) {
      return Error{s.Where(field) + field + ": must be in the declared range " +
                   range_text(p.min, p.max) + " of " + world_label + ", got " +
                   FormatNumber(value)};
    }
    options.parameter_overrides[name] = value;
  }
  std::map<std::string, std::pair<double, double>> ranges;
  if (s.jitter_all) {
    for (const worlds::Parameter& p : declared->parameters) {
      if (!s.set.count(p.name)) ranges[p.name] = {p.min, p.max};
    }
  }
  for (const auto& [name, range] : s.jitter) {
    const std::string field = "jitter." + name;
    if (!params.count(name)) return unknown(field, name);
    if (s.set.count(name)) {
      return Error{s.Where(field) + field + ": also fixed by set." + name + "; give one of them"};
    }
    const worlds::Parameter& p = params.at(name);
    if (range.declared) {
      ranges[name] = {p.min, p.max};
      continue;
    }
    if (range.lo < p.min || range.hi > p.max) {
      return Error{s.Where(field) + field + ": " + range_text(range.lo, range.hi) +
                   " must lie within the declared range " + range_text(p.min, p.max) +
                   " of parameter '" + name + "' in " + world_label};
    }
    ranges[name] = {range.lo, range.hi};
  }
  for (const auto& [name, range] : ranges) {
    options.parameter_overrides[name] =
        DrawUniform(DeriveSeed(s.seed, "jitter/" + name), range.first, range.second);
  }
  out.jitter_ranges = ranges;

  Result<worlds::World> world = worlds::LoadWorld(s.world, options);
  if (!world.ok()) return Error{s.Where("world") + "world: " + world.error().message};
  out.world = std::move(world).value();
  for (const worlds::Parameter& p : out.world.parameters) out.parameters_used[p.name] = p.value;

  const std::vector<worlds::Footprint> footprints =
      worlds::ObstacleFootprints(out.world, s.robot_height);
  if (s.trajectory.kind == TrajectorySpec::Kind::kApproach) {
    MF_RETURN_IF_ERROR(BuildApproach(s, out.world, footprints, &out));
  } else {
    MF_RETURN_IF_ERROR(BuildWaypoints(s, out.world, &out));
  }
  out.poses = out.trajectory.Sample(s.fps);
  const std::optional<Collision> collision =
      FirstCollision(out.poses, footprints, out.world.floor.polygon, s.mount.robot_radius);
  if (collision.has_value()) {
    return Error{s.Where("trajectory") + "trajectory: " +
                 collision->Describe(s.mount.robot_radius)};
  }
  return out;
}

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
    y << "  target: {id: " << e.id << ", kind: " << Quoted(e.kind) << ", owner: "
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
