#pragma once

// Robot trajectories on the floor plan: rest-to-rest velocity profiles,
// pieces (straight, arc, turn in place, wait) sampled at a frame rate, the
// geometry of the `approach` primitive (DESIGN §5), and the collision check
// against the world's obstacle footprints (worlds/footprints.h).
//
// Frames and units: world frame, z up, floor z = 0 (DESIGN §3); metres,
// seconds, radians. A pose is the robot base (Pose2): x forward, y left.
// Yaw stays continuous along a trajectory (a full left turn ends at
// start yaw + 2 pi); it is not wrapped.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/status.h"
#include "worlds/footprints.h"
#include "worlds/vertical_edges.h"
#include "worlds/world.h"

namespace monofrontier::scenarios {

// A ground-truth base pose at time t (seconds from the trajectory start).
struct TimedPose {
  double t = 0.0;
  Pose2 pose;
};

// A rest-to-rest trapezoidal velocity profile over `distance` (in the
// progress unit: metres for straights and arcs, radians for turns): constant
// acceleration `accel` up to `max_speed`, cruise, constant deceleration to
// rest. When the distance is too short to reach max_speed
// (distance < max_speed^2 / accel) the profile is triangular and peaks at
// sqrt(accel * distance). Duration: distance / max_speed + max_speed / accel
// (trapezoid) or 2 sqrt(distance / accel) (triangle); 0 for distance 0.
struct TrapezoidProfile {
  double distance = 0.0;     // >= 0
  double max_speed = 0.0;    // > 0, per second
  double accel = 0.0;        // > 0, per second^2
  double peak_speed = 0.0;   // speed actually reached
  double accel_time = 0.0;   // seconds spent accelerating (= decelerating)
  double cruise_time = 0.0;  // seconds at peak_speed
  double duration = 0.0;     // seconds, 2 accel_time + cruise_time

  // Requires distance >= 0, max_speed > 0, accel > 0 (MF_CHECK).
  static TrapezoidProfile Plan(double distance, double max_speed, double accel);
  // Progress and speed at time t (clamped to [0, duration]).
  double Position(double t) const;
  double Speed(double t) const;
};

// A piecewise trajectory that starts at rest at `start`; every piece starts
// and ends at rest (the robot stops between pieces).
class Trajectory {
 public:
  enum class PieceKind { kStraight, kArc, kTurn, kWait };
  struct Piece {
    PieceKind kind = PieceKind::kWait;
    Pose2 start;             // pose at the start of the piece
    double t0 = 0.0;         // seconds from the trajectory start
    double amount = 0.0;     // straight: signed metres (< 0 reverses);
                             // arc, turn: signed radians of heading change
                             // (> 0 = left, counter-clockwise); wait: 0
    double radius = 0.0;     // arc: metres, > 0
    TrapezoidProfile profile;  // over |amount| (straight), the arc length
                               // radius * |amount| (arc) or |amount| (turn)
    double duration = 0.0;   // seconds
  };

  Trajectory() = default;
  explicit Trajectory(const Pose2& start) : start_(start) {}

  // Each Add*() appends a piece that starts where the previous one ends.
  // Preconditions (MF_CHECK): finite arguments, speeds and accelerations
  // > 0, radius > 0, seconds >= 0. Scenario::Check() validates user input.
  void AddStraight(double distance_m, double max_speed_mps, double accel_mps2);
  void AddArc(double radius_m, double angle_rad, double max_speed_mps, double accel_mps2);
  void AddTurn(double angle_rad, double max_rate_radps, double accel_radps2);
  void AddWait(double seconds);

  const Pose2& start() const { return start_; }
  Pose2 end() const;
  double duration() const;  // seconds
  const std::vector<Piece>& pieces() const { return pieces_; }

  // Base pose at time t (clamped to [0, duration()]).
  Pose2 PoseAt(double t) const;
  // Index of the piece that is active at time t (clamped); -1 if none.
  int PieceAt(double t) const;
  // Poses at t_k = k / fps for k = 0 .. floor(duration * fps) (frame 0 at
  // t = 0; the last frame is at or before the end). Requires fps > 0.
  std::vector<TimedPose> Sample(double fps) const;

 private:
  static Pose2 PieceEnd(const Piece& piece);
  static Pose2 PiecePose(const Piece& piece, double local_t);

  Pose2 start_;
  std::vector<Piece> pieces_;
};

// ---------------------------------------------------------------------------
// Collision check.

// The first pose of a sequence whose robot disc is not free.
struct Collision {
  int frame = 0;                  // index into the pose sequence
  double t = 0.0;                 // seconds
  Eigen::Vector2d point{0, 0};    // metres, base position
  bool leaves_building = false;   // true: the base is outside the floor polygon
  std::string owner;              // nearest footprint's owner ("walls[0]")
  double clearance = 0.0;         // metres, distance to that footprint

  // "frame 37 at (2.31, 0.12) m collides with walls[0] (clearance 0.05 m <
  // robot radius 0.18 m)" or "frame 37 leaves the building at (2.31, 0.12) m"
  // (2 decimals; clearance and radius get more, up to 6, when they would
  // otherwise read equal: "clearance 0.175 m < robot radius 0.180 m").
  std::string Describe(double robot_radius) const;
};

// Obstacle distance at `p` and the owner of the nearest footprint ("" when
// there are none; distance is then +inf).
double ObstacleClearance(const std::vector<worlds::Footprint>& footprints,
                         const Eigen::Vector2d& p, std::string* owner);

// A pose is free when its base lies inside `floor_polygon` and its distance
// to every footprint is >= robot_radius (the contract of
// worlds::DistanceToObstacles). Returns the first pose that is not free.
std::optional<Collision> FirstCollision(const std::vector<TimedPose>& poses,
                                        const std::vector<worlds::Footprint>& footprints,
                                        const std::vector<Eigen::Vector2d>& floor_polygon,
                                        double robot_radius);

// How far a robot disc can drive from `from` along unit `direction`, up to
// `max_length`, with clearance >= robot_radius + margin and inside the floor
// at every `step` metres (so every point in between has clearance
// >= robot_radius + margin - step / 2). Returns 0 when `from` itself fails.
double FreeLength(const Eigen::Vector2d& from, const Eigen::Vector2d& direction,
                  double max_length, const std::vector<worlds::Footprint>& footprints,
                  const std::vector<Eigen::Vector2d>& floor_polygon, double robot_radius,
                  double margin, double step);

// True when the 2-D segment a->b crosses the boundary of any footprint
// strictly before `stop_short` metres from b; *owner names the first one.
bool SegmentBlocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double stop_short,
                    const std::vector<worlds::Footprint>& footprints, std::string* owner);

// ---------------------------------------------------------------------------
// The approach primitive (DESIGN §5).
//
// A target edge lies on one or more "faces": the wall plane (or door wall,
// leaf side, desk/prop side) that holds it. A face is given by
//   along       unit direction along the face, pointing towards the edge:
//               the direction a robot drives when it follows the face up to
//               the edge;
//   free_normal unit normal of the face pointing into free space (out of the
//               solid the face bounds).
// The approach with angle theta (radians), initial camera-to-edge distance D,
// lateral offset o and stop distance d_stop:
//   aim point   A = base + o * free_normal (o metres off the face plane,
//               abeam the edge);
//   heading     h = cos(theta) * along - sin(theta) * free_normal, i.e. the
//               angle between the heading and the face is theta, closing in
//               on the face plane for theta > 0 (theta = 0: parallel to the
//               face, o metres from it; theta < 0: diverging from it);
//   camera path a straight line through A along h; it starts at
//               C0 = A - L h with |C0 - base| = D, i.e.
//               L = -o sin(theta) + sqrt(D^2 - o^2 cos^2(theta)), so the
//               camera starts o + L sin(theta) metres off the face plane;
//   stop        where the camera is d_stop from the edge,
//               u = -o sin(theta) + sqrt(d_stop^2 - o^2 cos^2(theta)) before
//               A, or at the path's closest approach to the edge if it never
//               gets that close (d_stop <= o cos(theta));
//   base        the camera sits mount.forward ahead of the base along h.
struct ApproachFace {
  Eigen::Vector2d along{1, 0};
  Eigen::Vector2d free_normal{0, -1};
  std::string label;  // for messages: "walls[3] segment 0", "desks[1] side"
};

// Faces of a candidate edge, in a fixed order:
//  - wall corners and ends (owner walls[k]): the wall outline faces meeting
//    at the edge: the segment before the joint, then the segment after it
//    (an end cap has only its segment's face);
//  - door_jamb / window_frame: the wall face on the jamb's side of the
//    opening, along towards the opening;
//  - door_leaf_edge: the leaf's long side holding the edge, towards the
//    free end;
//  - desk_edge / prop_edge: the two sides of the desk (or of the prop's
//    bounding box) meeting at that corner: the width side (along local x)
//    first, then the depth side.
// Empty when the edge's geometry cannot be matched (unknown kind or owner).
std::vector<ApproachFace> ApproachFaces(const worlds::World& world,
                                        const worlds::VerticalEdge& edge);

struct ApproachGeometry {
  Pose2 start;                        // base pose at the start
  Eigen::Vector2d camera_start{0, 0};  // C0 on the floor
  Eigen::Vector2d heading{1, 0};      // unit h
  Eigen::Vector2d aim_point{0, 0};    // A
  double aim_length = 0.0;            // L, metres from C0 to A
  double travel = 0.0;                // metres the robot drives to the stop
  std::string stop_reason;            // "stop_distance" or "closest_approach"
};

// The start pose and travel of an approach (see above). Errors (plain
// messages, no position): lateral_offset >= distance, stop_distance >=
// distance, |theta| >= 90 degrees.
Result<ApproachGeometry> ComputeApproach(const Eigen::Vector2d& edge_base,
                                         const ApproachFace& face, double angle_rad,
                                         double distance_m, double lateral_offset_m,
                                         double stop_distance_m, double camera_forward_m);

}  // namespace monofrontier::scenarios
