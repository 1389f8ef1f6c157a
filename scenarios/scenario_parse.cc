#include "scenarios/scenario_internal.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "worlds/expression.h"
#include "worlds/world_loader.h"

namespace monofrontier::scenarios {
namespace {

namespace fs = std::filesystem;
using namespace internal;  // NOLINT: the shared helpers of scenario_internal.h

constexpr size_t kMaxSegments = 10000;
constexpr size_t kMaxNamed = 1000;  // set / jitter entries

const std::vector<std::string> kRootKeys = {
    "name", "world",  "set",    "jitter",   "frontier_type", "seed",      "fps",
    "camera", "mount", "sensor", "odometry", "trajectory",    "resolved"};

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
      MF_RETURN_IF_ERROR(root_.Integer("seed", &seed, /*required=*/false, 0,
                                       worlds::yaml_fields::kMaxIntegerMagnitude));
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

}  // namespace

Result<Scenario> internal::ParseScenario(const YAML::Node& root, const std::string& path) {
  return Parser(path).Parse(root);
}

}  // namespace monofrontier::scenarios
