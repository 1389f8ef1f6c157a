#include "scenarios/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "worlds/plan_geometry.h"
#include "worlds/polygon.h"
#include "worlds/props.h"

namespace monofrontier::scenarios {
namespace {

using worlds::Cross;

Eigen::Vector2d Direction(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }

// "%.<decimals>f" without a negative zero.
std::string FixedN(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string text = buffer;
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text = text.substr(1);
  return text;
}
std::string Fixed2(double value) { return FixedN(value, 2); }

// The index in "walls[12]" when `owner` is "<list>[<index>]".
bool ParseOwner(const std::string& owner, const std::string& list, size_t* index) {
  const std::string prefix = list + "[";
  if (owner.size() <= prefix.size() + 1 || owner.compare(0, prefix.size(), prefix) != 0 ||
      owner.back() != ']') {
    return false;
  }
  const std::string digits = owner.substr(prefix.size(), owner.size() - prefix.size() - 1);
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos) {
    return false;
  }
  *index = static_cast<size_t>(std::stoul(digits));
  return true;
}

// Faces of a box corner: the box is centred at `center` with unit axes
// x_axis and its +90 degree rotation.
void BoxCornerFaces(const Eigen::Vector2d& center, const Eigen::Vector2d& x_axis,
                    const Eigen::Vector2d& corner, const std::string& owner,
                    std::vector<ApproachFace>* faces) {
  const Eigen::Vector2d y_axis(-x_axis.y(), x_axis.x());
  const double sx = (corner - center).dot(x_axis) >= 0.0 ? 1.0 : -1.0;
  const double sy = (corner - center).dot(y_axis) >= 0.0 ? 1.0 : -1.0;
  faces->push_back({sx * x_axis, sy * y_axis, owner + " width side"});
  faces->push_back({sy * y_axis, sx * x_axis, owner + " depth side"});
}

// The wall face on one side of an opening in wall segment `at`.
bool OpeningFace(const worlds::World& world, const worlds::OpeningPlacement& at,
                 const Eigen::Vector2d& base, const std::string& owner,
                 std::vector<ApproachFace>* faces) {
  if (at.wall < 0 || at.wall >= static_cast<int>(world.walls.size())) return false;
  const worlds::Wall& wall = world.walls[at.wall];
  if (at.segment < 0 || at.segment >= wall.NumSegments()) return false;
  const Eigen::Vector2d origin = worlds::SegmentStart(wall, at.segment);
  const Eigen::Vector2d d = worlds::SegmentDirection(wall, at.segment);
  const Eigen::Vector2d normal = worlds::SegmentLeftNormal(wall, at.segment);
  const double u = (base - origin).dot(d);
  const double side = (base - origin).dot(normal) >= 0.0 ? 1.0 : -1.0;
  const bool start_jamb = u < at.offset;
  faces->push_back({start_jamb ? d : Eigen::Vector2d(-d), side * normal,
                    owner + " wall face (walls[" + std::to_string(at.wall) + "] segment " +
                        std::to_string(at.segment) + ")"});
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------
// TrapezoidProfile

TrapezoidProfile TrapezoidProfile::Plan(double distance, double max_speed, double accel) {
  MF_CHECK(std::isfinite(distance) && distance >= 0.0);
  MF_CHECK(std::isfinite(max_speed) && max_speed > 0.0);
  MF_CHECK(std::isfinite(accel) && accel > 0.0);
  TrapezoidProfile p;
  p.distance = distance;
  p.max_speed = max_speed;
  p.accel = accel;
  if (distance == 0.0) return p;
  if (distance >= max_speed * max_speed / accel) {
    p.peak_speed = max_speed;
    p.accel_time = max_speed / accel;
    p.cruise_time = (distance - max_speed * max_speed / accel) / max_speed;
  } else {
    p.peak_speed = std::sqrt(accel * distance);
    p.accel_time = p.peak_speed / accel;
    p.cruise_time = 0.0;
  }
  p.duration = 2.0 * p.accel_time + p.cruise_time;
  return p;
}

double TrapezoidProfile::Position(double t) const {
  if (duration <= 0.0 || t <= 0.0) return 0.0;
  if (t >= duration) return distance;
  const double ramp = 0.5 * peak_speed * accel_time;  // distance of one ramp
  if (t < accel_time) return 0.5 * accel * t * t;
  if (t < accel_time + cruise_time) return ramp + peak_speed * (t - accel_time);
  const double remaining = duration - t;
  return distance - 0.5 * accel * remaining * remaining;
}

double TrapezoidProfile::Speed(double t) const {
  if (duration <= 0.0 || t <= 0.0 || t >= duration) return 0.0;
  if (t < accel_time) return accel * t;
  if (t < accel_time + cruise_time) return peak_speed;
  return accel * (duration - t);
}

// ---------------------------------------------------------------------------
// Trajectory

void Trajectory::AddStraight(double distance_m, double max_speed_mps, double accel_mps2) {
  MF_CHECK(std::isfinite(distance_m));
  Piece piece;
  piece.kind = PieceKind::kStraight;
  piece.start = end();
  piece.t0 = duration();
  piece.amount = distance_m;
  piece.profile = TrapezoidProfile::Plan(std::abs(distance_m), max_speed_mps, accel_mps2);
  piece.duration = piece.profile.duration;
  pieces_.push_back(piece);
}

void Trajectory::AddArc(double radius_m, double angle_rad, double max_speed_mps,
                        double accel_mps2) {
  MF_CHECK(std::isfinite(radius_m) && radius_m > 0.0 && std::isfinite(angle_rad));
  Piece piece;
  piece.kind = PieceKind::kArc;
  piece.start = end();
  piece.t0 = duration();
  piece.amount = angle_rad;
  piece.radius = radius_m;
  piece.profile = TrapezoidProfile::Plan(radius_m * std::abs(angle_rad), max_speed_mps,
                                         accel_mps2);
  piece.duration = piece.profile.duration;
  pieces_.push_back(piece);
}

void Trajectory::AddTurn(double angle_rad, double max_rate_radps, double accel_radps2) {
  MF_CHECK(std::isfinite(angle_rad));
  Piece piece;
  piece.kind = PieceKind::kTurn;
  piece.start = end();
  piece.t0 = duration();
  piece.amount = angle_rad;
  piece.profile = TrapezoidProfile::Plan(std::abs(angle_rad), max_rate_radps, accel_radps2);
  piece.duration = piece.profile.duration;
  pieces_.push_back(piece);
}

void Trajectory::AddWait(double seconds) {
  MF_CHECK(std::isfinite(seconds) && seconds >= 0.0);
  Piece piece;
  piece.kind = PieceKind::kWait;
  piece.start = end();
  piece.t0 = duration();
  piece.duration = seconds;
  pieces_.push_back(piece);
}

Pose2 Trajectory::end() const { return pieces_.empty() ? start_ : PieceEnd(pieces_.back()); }

double Trajectory::duration() const {
  return pieces_.empty() ? 0.0 : pieces_.back().t0 + pieces_.back().duration;
}

Pose2 Trajectory::PieceEnd(const Piece& piece) { return PiecePose(piece, piece.duration); }

Pose2 Trajectory::PiecePose(const Piece& piece, double local_t) {
  Pose2 pose = piece.start;
  const double sign = piece.amount < 0.0 ? -1.0 : 1.0;
  switch (piece.kind) {
    case PieceKind::kStraight: {
      // The end of a piece is its exact amount (no rounding through the profile).
      const double s = local_t >= piece.duration ? piece.amount
                                                 : sign * piece.profile.Position(local_t);
      pose.x += s * std::cos(piece.start.yaw);
      pose.y += s * std::sin(piece.start.yaw);
      break;
    }
    case PieceKind::kArc: {
      const double phi = local_t >= piece.duration
                             ? piece.amount
                             : sign * piece.profile.Position(local_t) / piece.radius;
      const double yaw0 = piece.start.yaw;
      const double yaw1 = yaw0 + phi;
      pose.x += sign * piece.radius * (std::sin(yaw1) - std::sin(yaw0));
      pose.y += sign * piece.radius * (std::cos(yaw0) - std::cos(yaw1));
      pose.yaw = yaw1;
      break;
    }
    case PieceKind::kTurn:
      pose.yaw += local_t >= piece.duration ? piece.amount
                                            : sign * piece.profile.Position(local_t);
      break;
    case PieceKind::kWait:
      break;
  }
  return pose;
}

int Trajectory::PieceAt(double t) const {
  if (pieces_.empty()) return -1;
  // The last piece whose start time is <= t.
  int index = 0;
  for (size_t i = 0; i < pieces_.size(); ++i) {
    if (pieces_[i].t0 <= t) index = static_cast<int>(i);
  }
  return index;
}

Pose2 Trajectory::PoseAt(double t) const {
  if (pieces_.empty()) return start_;
  if (t <= 0.0) return start_;
  if (t >= duration()) return end();
  const Piece& piece = pieces_[PieceAt(t)];
  return PiecePose(piece, t - piece.t0);
}

std::vector<TimedPose> Trajectory::Sample(double fps) const {
  MF_CHECK(std::isfinite(fps) && fps > 0.0);
  const double total = duration();
  const long frames = static_cast<long>(std::floor(total * fps + 1e-9));
  std::vector<TimedPose> poses;
  poses.reserve(static_cast<size_t>(frames) + 1);
  for (long k = 0; k <= frames; ++k) {
    const double t = static_cast<double>(k) / fps;
    poses.push_back({t, PoseAt(t)});
  }
  return poses;
}

// ---------------------------------------------------------------------------
// Collision check

std::string Collision::Describe(double robot_radius) const {
  const std::string where = "(" + Fixed2(point.x()) + ", " + Fixed2(point.y()) + ") m";
  if (leaves_building) {
    return "frame " + std::to_string(frame) + " leaves the building at " + where;
  }
  // Enough decimals that the clearance never reads equal to the radius.
  int decimals = 2;
  while (decimals < 6 && FixedN(clearance, decimals) == FixedN(robot_radius, decimals)) {
    ++decimals;
  }
  return "frame " + std::to_string(frame) + " at " + where + " collides with " + owner +
         " (clearance " + FixedN(clearance, decimals) + " m < robot radius " +
         FixedN(robot_radius, decimals) + " m)";
}

double ObstacleClearance(const std::vector<worlds::Footprint>& footprints,
                         const Eigen::Vector2d& p, std::string* owner) {
  double best = std::numeric_limits<double>::infinity();
  std::string best_owner;
  std::vector<worlds::Footprint> single(1);
  for (const worlds::Footprint& footprint : footprints) {
    single[0] = footprint;
    const double d = worlds::DistanceToObstacles(single, p);
    if (d < best) {
      best = d;
      best_owner = footprint.owner;
    }
  }
  if (owner != nullptr) *owner = best_owner;
  return best;
}

std::optional<Collision> FirstCollision(const std::vector<TimedPose>& poses,
                                        const std::vector<worlds::Footprint>& footprints,
                                        const std::vector<Eigen::Vector2d>& floor_polygon,
                                        double robot_radius) {
  for (size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector2d p(poses[i].pose.x, poses[i].pose.y);
    Collision collision;
    collision.frame = static_cast<int>(i);
    collision.t = poses[i].t;
    collision.point = p;
    if (!worlds::PointInPolygon(p, floor_polygon)) {
      collision.leaves_building = true;
      return collision;
    }
    if (footprints.empty()) continue;
    if (worlds::DistanceToObstacles(footprints, p) >= robot_radius) continue;
    collision.clearance = ObstacleClearance(footprints, p, &collision.owner);
    return collision;
  }
  return std::nullopt;
}

double FreeLength(const Eigen::Vector2d& from, const Eigen::Vector2d& direction,
                  double max_length, const std::vector<worlds::Footprint>& footprints,
                  const std::vector<Eigen::Vector2d>& floor_polygon, double robot_radius,
                  double margin, double step) {
  MF_CHECK(step > 0.0 && max_length >= 0.0);
  auto free_at = [&](double s) {
    const Eigen::Vector2d p = from + s * direction;
    if (!worlds::PointInPolygon(p, floor_polygon)) return false;
    return footprints.empty() ||
           worlds::DistanceToObstacles(footprints, p) >= robot_radius + margin;
  };
  if (!free_at(0.0)) return 0.0;
  double last_free = 0.0;
  const long steps = static_cast<long>(std::ceil(max_length / step));
  for (long k = 1; k <= steps; ++k) {
    const double s = std::min(max_length, static_cast<double>(k) * step);
    if (!free_at(s)) return last_free;
    last_free = s;
  }
  return max_length;
}

bool SegmentBlocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double stop_short,
                    const std::vector<worlds::Footprint>& footprints, std::string* owner) {
  const Eigen::Vector2d r = b - a;
  const double length = r.norm();
  if (length <= stop_short) return false;
  const double t_max = (length - stop_short) / length;
  double best_t = std::numeric_limits<double>::infinity();
  for (const worlds::Footprint& footprint : footprints) {
    const auto& poly = footprint.polygon;
    for (size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d& q1 = poly[i];
      const Eigen::Vector2d& q2 = poly[(i + 1) % poly.size()];
      const Eigen::Vector2d s = q2 - q1;
      const double denom = Cross(r, s);
      if (std::abs(denom) < 1e-15) continue;  // parallel: a touching ray is not blocked
      const double t = Cross(q1 - a, s) / denom;
      const double u = Cross(q1 - a, r) / denom;
      if (t >= 0.0 && t <= t_max && u >= 0.0 && u <= 1.0 && t < best_t) {
        best_t = t;
        if (owner != nullptr) *owner = footprint.owner;
      }
    }
  }
  return std::isfinite(best_t);
}

// ---------------------------------------------------------------------------
// Approach

std::vector<ApproachFace> ApproachFaces(const worlds::World& world,
                                        const worlds::VerticalEdge& edge) {
  constexpr double kMatch = 1e-6;  // metres: the edge base is an outline point
  std::vector<ApproachFace> faces;
  size_t index = 0;
  if (ParseOwner(edge.owner, "walls", &index) && index < world.walls.size()) {
    const worlds::Wall& wall = world.walls[index];
    const worlds::WallOutline outline = worlds::ComputeWallOutline(wall);
    const int n = static_cast<int>(wall.points.size());
    const int segments = wall.NumSegments();
    for (int i = 0; i < n; ++i) {
      double side = 0.0;
      if ((outline.left[i] - edge.base).norm() < kMatch) side = 1.0;
      if ((outline.right[i] - edge.base).norm() < kMatch) side = -1.0;
      if (side == 0.0) continue;
      auto add = [&](int segment, bool towards_end) {
        const Eigen::Vector2d d = worlds::SegmentDirection(wall, segment);
        faces.push_back({towards_end ? d : Eigen::Vector2d(-d),
                         side * worlds::SegmentLeftNormal(wall, segment),
                         edge.owner + " segment " + std::to_string(segment)});
      };
      if (wall.closed) {
        add((i - 1 + segments) % segments, true);
        add(i, false);
      } else {
        if (i > 0) add(i - 1, true);
        if (i < n - 1) add(i, false);
      }
      break;
    }
  } else if (ParseOwner(edge.owner, "doors", &index) && index < world.doors.size()) {
    if (edge.kind == EdgeKind::kDoorLeafEdge) {
      const worlds::PlanBox leaf = worlds::DoorLeafBox(world, static_cast<int>(index));
      const double y = (edge.base - leaf.origin).dot(leaf.YAxis());
      const double side = y >= 0.5 * (leaf.y0 + leaf.y1) ? 1.0 : -1.0;
      faces.push_back({leaf.x_axis, side * leaf.YAxis(), edge.owner + " leaf side"});
    } else {
      OpeningFace(world, world.doors[index].at, edge.base, edge.owner, &faces);
    }
  } else if (ParseOwner(edge.owner, "windows", &index) && index < world.windows.size()) {
    OpeningFace(world, world.windows[index].at, edge.base, edge.owner, &faces);
  } else if (ParseOwner(edge.owner, "desks", &index) && index < world.desks.size()) {
    const worlds::Desk& desk = world.desks[index];
    BoxCornerFaces(desk.center, Direction(desk.yaw), edge.base, edge.owner, &faces);
  } else if (ParseOwner(edge.owner, "props", &index) && index < world.props.size()) {
    const worlds::Prop& prop = world.props[index];
    auto parts = worlds::LoadPropParts(prop, static_cast<int>(index));
    if (parts.ok()) {
      Eigen::Vector3d lo, hi;
      worlds::PropPartsBounds(*parts, &lo, &hi);
      const Eigen::Vector3d center = worlds::PropToWorld(prop, 0.5 * (lo + hi));
      BoxCornerFaces(center.head<2>(), Direction(prop.yaw), edge.base, edge.owner, &faces);
    }
  }
  return faces;
}

Result<ApproachGeometry> ComputeApproach(const Eigen::Vector2d& edge_base,
                                         const ApproachFace& face, double angle_rad,
                                         double distance_m, double lateral_offset_m,
                                         double stop_distance_m, double camera_forward_m) {
  const double o = lateral_offset_m;
  const double D = distance_m;
  if (!(std::abs(angle_rad) < M_PI / 2)) {
    return Error{"the approach angle must be within (-90, 90) degrees"};
  }
  if (!(o >= 0.0) || !(o < D)) {
    return Error{"lateral_offset (" + Fixed2(o) + " m) must be >= 0 and < distance (" +
                 Fixed2(D) + " m)"};
  }
  if (!(stop_distance_m >= 0.0) || !(stop_distance_m < D)) {
    return Error{"stop_distance (" + Fixed2(stop_distance_m) + " m) must be >= 0 and < distance (" +
                 Fixed2(D) + " m)"};
  }
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  ApproachGeometry g;
  g.heading = c * face.along - s * face.free_normal;
  g.aim_point = edge_base + o * face.free_normal;
  g.aim_length = -o * s + std::sqrt(D * D - o * o * c * c);
  g.camera_start = g.aim_point - g.aim_length * g.heading;
  double remaining = 0.0;  // camera metres before A at the stop (negative: past A)
  if (stop_distance_m > o * c) {
    remaining = -o * s + std::sqrt(stop_distance_m * stop_distance_m - o * o * c * c);
    g.stop_reason = "stop_distance";
  } else {
    remaining = -o * s;
    g.stop_reason = "closest_approach";
  }
  g.travel = std::max(0.0, g.aim_length - remaining);
  const Eigen::Vector2d base = g.camera_start - camera_forward_m * g.heading;
  g.start.x = base.x();
  g.start.y = base.y();
  g.start.yaw = std::atan2(g.heading.y(), g.heading.x());
  return g;
}

}  // namespace monofrontier::scenarios
