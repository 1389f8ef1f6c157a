#include "scenarios/scenario_internal.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "worlds/expression.h"
#include "worlds/footprints.h"
#include "worlds/world_loader.h"

namespace monofrontier::scenarios {
namespace {

using namespace internal;  // NOLINT: the shared helpers of scenario_internal.h

// The approach stops this much short of an obstacle (clearance margin over
// the robot radius, metres), checked every kFreeStep metres.
constexpr double kObstacleMargin = 0.02;
constexpr double kFreeStep = 0.005;
// An approach shortened by an obstacle must still drive this far (metres).
constexpr double kMinApproachTravel = 0.1;
// Line-of-sight test stops this short of the target's base (the oracle's
// kEdgeOcclusionSlack).
constexpr double kSightSlack = 0.01;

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

// ---------------------------------------------------------------------------
// Resolution

std::string EdgeLabel(const worlds::VerticalEdge& edge) {
  return "edges[" + std::to_string(edge.id) + "] (" + EdgeKindName(edge.kind) + " of " +
         edge.owner + " at " + Point(edge.base) + ")";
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
  // The selector's kind is the file's text: a name that is no EdgeKind
  // matches nothing and is reported below with the kinds present.
  const std::optional<EdgeKind> kind = ParseEdgeKind(sel.kind);
  std::vector<const worlds::VerticalEdge*> matches;
  std::set<std::string> kinds_present;
  for (const worlds::VerticalEdge& edge : edges) {
    if (!owner.empty() && edge.owner != owner) continue;
    kinds_present.insert(EdgeKindName(edge.kind));
    if (!sel.kind.empty() && edge.kind != kind) continue;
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
  MF_ASSIGN_OR_RETURN(auto target, SelectTarget(s, world, edges));
  const worlds::VerticalEdge& edge = target;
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

}  // namespace

Result<ResolvedScenario> ResolveScenario(const Scenario& s, long long max_frames) {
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
  const double frames = std::floor(out.trajectory.duration() * s.fps + 1e-9) + 1.0;
  if (!(frames <= static_cast<double>(max_frames))) {
    return Error{s.Where("trajectory") + "trajectory: takes " +
                 FormatNumber(out.trajectory.duration()) + " s, " + FormatNumber(frames) +
                 " frames at " + FormatNumber(s.fps) + " fps, more than the limit of " +
                 std::to_string(max_frames) +
                 " frames per run (raise the speeds and accelerations, or shorten the path)"};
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

}  // namespace monofrontier::scenarios
