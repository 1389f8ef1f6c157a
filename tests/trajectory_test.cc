#include "scenarios/trajectory.h"

#include <cmath>

#include <gtest/gtest.h>

#include "worlds/vertical_edges.h"
#include "worlds/world_loader.h"

namespace monofrontier::scenarios {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kExact = 1e-12;  // metres/radians/seconds: a few flops of rounding

// ---- velocity profile --------------------------------------------------------

TEST(TrapezoidProfile, TrapezoidDurationAndSymmetry) {
  // 2 m at 0.3 m/s with 0.5 m/s^2: ramps of 0.6 s covering 0.09 m each.
  const TrapezoidProfile p = TrapezoidProfile::Plan(2.0, 0.3, 0.5);
  EXPECT_NEAR(p.duration, 2.0 / 0.3 + 0.3 / 0.5, kExact);
  EXPECT_NEAR(p.accel_time, 0.6, kExact);
  EXPECT_NEAR(p.peak_speed, 0.3, kExact);
  EXPECT_NEAR(p.Position(0.6), 0.09, kExact);
  EXPECT_NEAR(p.Position(p.duration / 2), 1.0, kExact);
  EXPECT_NEAR(p.Position(p.duration), 2.0, kExact);
  EXPECT_NEAR(p.Position(p.duration + 5), 2.0, kExact);
  EXPECT_NEAR(p.Speed(p.duration / 2), 0.3, kExact);
  EXPECT_NEAR(p.Speed(0.3), 0.15, kExact);
  EXPECT_EQ(p.Speed(0.0), 0.0);
  EXPECT_EQ(p.Speed(p.duration), 0.0);
}

TEST(TrapezoidProfile, TriangleWhenTooShortForCruise) {
  // 0.04 m < v^2 / a = 0.18 m: peaks at sqrt(a d) = sqrt(0.02) m/s.
  const TrapezoidProfile p = TrapezoidProfile::Plan(0.04, 0.3, 0.5);
  EXPECT_NEAR(p.peak_speed, std::sqrt(0.02), kExact);
  EXPECT_EQ(p.cruise_time, 0.0);
  EXPECT_NEAR(p.duration, 2.0 * std::sqrt(0.04 / 0.5), kExact);
  EXPECT_NEAR(p.Position(p.duration / 2), 0.02, kExact);
}

TEST(TrapezoidProfile, ZeroDistanceTakesNoTime) {
  const TrapezoidProfile p = TrapezoidProfile::Plan(0.0, 0.3, 0.5);
  EXPECT_EQ(p.duration, 0.0);
  EXPECT_EQ(p.Position(1.0), 0.0);
}

// ---- pieces ----------------------------------------------------------------

TEST(Trajectory, StraightLengthDurationAndSampling) {
  Trajectory trajectory(Pose2{1.0, 1.0, 0.0});
  trajectory.AddStraight(2.0, 0.3, 0.5);
  const double duration = 2.0 / 0.3 + 0.3 / 0.5;  // 7.2667 s
  EXPECT_NEAR(trajectory.duration(), duration, kExact);
  EXPECT_NEAR(trajectory.end().x, 3.0, kExact);
  EXPECT_NEAR(trajectory.end().y, 1.0, kExact);
  const std::vector<TimedPose> poses = trajectory.Sample(30.0);
  ASSERT_EQ(poses.size(), 219u);  // frames 0..218 (218 / 30 s = duration)
  EXPECT_EQ(poses[0].t, 0.0);
  EXPECT_NEAR(poses[0].pose.x, 1.0, kExact);
  EXPECT_NEAR(poses.back().t, 218.0 / 30.0, kExact);
  EXPECT_NEAR(poses.back().pose.x, 3.0, 1e-9);
  for (size_t i = 1; i < poses.size(); ++i) {
    EXPECT_GE(poses[i].pose.x, poses[i - 1].pose.x);  // never backwards
    EXPECT_LE(poses[i].pose.x - poses[i - 1].pose.x, 0.3 / 30.0 + 1e-12);  // speed limit
    EXPECT_NEAR(poses[i].pose.y, 1.0, kExact);
  }
}

TEST(Trajectory, StraightBackwardsKeepsHeading) {
  Trajectory trajectory(Pose2{0.0, 0.0, kPi / 2});
  trajectory.AddStraight(-1.0, 0.2, 0.5);
  EXPECT_NEAR(trajectory.end().x, 0.0, kExact);
  EXPECT_NEAR(trajectory.end().y, -1.0, kExact);
  EXPECT_NEAR(trajectory.end().yaw, kPi / 2, kExact);
}

TEST(Trajectory, ArcEndPose) {
  Trajectory left(Pose2{0.0, 0.0, 0.0});
  left.AddArc(1.0, 90 * kDeg, 0.2, 0.5);
  EXPECT_NEAR(left.end().x, 1.0, kExact);
  EXPECT_NEAR(left.end().y, 1.0, kExact);
  EXPECT_NEAR(left.end().yaw, kPi / 2, kExact);
  EXPECT_NEAR(left.duration(), (kPi / 2) / 0.2 + 0.2 / 0.5, kExact);
  // Every sample lies on the circle about (0, 1) and faces along it.
  for (const TimedPose& p : left.Sample(30.0)) {
    EXPECT_NEAR(std::hypot(p.pose.x, p.pose.y - 1.0), 1.0, kExact);
    EXPECT_NEAR(p.pose.yaw, std::atan2(p.pose.x, 1.0 - p.pose.y), 1e-9);
  }
  Trajectory right(Pose2{2.0, 3.0, kPi / 2});
  right.AddArc(0.5, -180 * kDeg, 0.2, 0.5);  // U-turn to the right
  EXPECT_NEAR(right.end().x, 3.0, kExact);
  EXPECT_NEAR(right.end().y, 3.0, kExact);
  EXPECT_NEAR(right.end().yaw, -kPi / 2, kExact);
}

TEST(Trajectory, TurnInPlaceKeepsPosition) {
  Trajectory trajectory(Pose2{1.5, -2.0, 0.25});
  trajectory.AddTurn(45 * kDeg, 30 * kDeg, 60 * kDeg);
  // pi/4 at pi/6 rad/s with pi/3 rad/s^2: 1.5 s + 0.5 s.
  EXPECT_NEAR(trajectory.duration(), 2.0, kExact);
  EXPECT_NEAR(trajectory.end().yaw, 0.25 + kPi / 4, kExact);
  for (const TimedPose& p : trajectory.Sample(30.0)) {
    EXPECT_EQ(p.pose.x, 1.5);
    EXPECT_EQ(p.pose.y, -2.0);
  }
}

TEST(Trajectory, WaitAndChaining) {
  Trajectory trajectory(Pose2{0.0, 0.0, 0.0});
  trajectory.AddWait(1.0);
  trajectory.AddStraight(1.0, 0.5, 0.5);
  trajectory.AddTurn(-kPi / 2, kPi / 4, kPi / 2);
  trajectory.AddStraight(1.0, 0.5, 0.5);
  ASSERT_EQ(trajectory.pieces().size(), 4u);
  EXPECT_NEAR(trajectory.pieces()[1].t0, 1.0, kExact);
  EXPECT_NEAR(trajectory.PoseAt(0.5).x, 0.0, kExact);
  EXPECT_NEAR(trajectory.end().x, 1.0, kExact);
  EXPECT_NEAR(trajectory.end().y, -1.0, kExact);
  EXPECT_EQ(trajectory.PieceAt(0.5), 0);
  EXPECT_EQ(trajectory.PieceAt(1.5), 1);
  // Piece boundaries are continuous.
  for (const Trajectory::Piece& piece : trajectory.pieces()) {
    const Pose2 before = trajectory.PoseAt(piece.t0 - 1e-9);
    const Pose2 after = trajectory.PoseAt(piece.t0 + 1e-9);
    EXPECT_NEAR(before.x, after.x, 1e-6);
    EXPECT_NEAR(before.y, after.y, 1e-6);
    EXPECT_NEAR(before.yaw, after.yaw, 1e-6);
  }
}

TEST(Trajectory, EmptyTrajectoryIsOneFrame) {
  const Trajectory trajectory(Pose2{1.0, 2.0, 3.0});
  EXPECT_EQ(trajectory.duration(), 0.0);
  const std::vector<TimedPose> poses = trajectory.Sample(30.0);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].pose.y, 2.0);
}

// ---- collision check ---------------------------------------------------------

std::vector<worlds::Footprint> Block() {
  // A 1 x 2 m block at x in [2, 3].
  return {{{{2, -1}, {3, -1}, {3, 1}, {2, 1}}, "walls[0]"}};
}
const std::vector<Eigen::Vector2d> kFloor = {{-5, -5}, {5, -5}, {5, 5}, {-5, 5}};

TEST(FirstCollision, ReportsFirstPoseTooClose) {
  std::vector<TimedPose> poses;
  for (double x : {0.0, 0.5, 1.0, 1.5, 1.9, 2.5}) poses.push_back({x, Pose2{x, 0.0, 0.0}});
  const std::optional<Collision> collision = FirstCollision(poses, Block(), kFloor, 0.18);
  ASSERT_TRUE(collision.has_value());
  EXPECT_EQ(collision->frame, 4);
  EXPECT_NEAR(collision->clearance, 0.1, 1e-12);
  EXPECT_EQ(collision->Describe(0.18),
            "frame 4 at (1.90, 0.00) m collides with walls[0] (clearance 0.10 m < robot radius "
            "0.18 m)");
}

TEST(FirstCollision, ClearanceRoundingNeverReadsEqual) {
  Collision collision;
  collision.frame = 3;
  collision.point = {1.0, -0.001};
  collision.owner = "desks[1]";
  collision.clearance = 0.1796;
  EXPECT_EQ(collision.Describe(0.18),
            "frame 3 at (1.00, 0.00) m collides with desks[1] (clearance 0.1796 m < robot "
            "radius 0.1800 m)");
}

TEST(FirstCollision, LeavingTheFloor) {
  const std::vector<TimedPose> poses = {{0.0, Pose2{4.0, 0.0, 0.0}}, {0.1, Pose2{5.5, 0.25, 0}}};
  const std::optional<Collision> collision = FirstCollision(poses, {}, kFloor, 0.18);
  ASSERT_TRUE(collision.has_value());
  EXPECT_EQ(collision->Describe(0.18), "frame 1 leaves the building at (5.50, 0.25) m");
}

TEST(FirstCollision, FreePathHasNone) {
  const std::vector<TimedPose> poses = {{0.0, Pose2{0.0, 0.0, 0.0}}, {0.1, Pose2{1.8, 0.0, 0}}};
  EXPECT_FALSE(FirstCollision(poses, Block(), kFloor, 0.18).has_value());
  EXPECT_FALSE(FirstCollision({}, Block(), kFloor, 0.18).has_value());
}

TEST(FreeLength, StopsWithMarginBeforeTheBlock) {
  // Clearance 2 - s >= 0.18 + 0.02 up to s = 1.8.
  const double free = FreeLength({0, 0}, {1, 0}, 5.0, Block(), kFloor, 0.18, 0.02, 0.005);
  EXPECT_NEAR(free, 1.8, 0.005 + 1e-12);
  EXPECT_LE(free, 1.8 + 1e-12);
  EXPECT_EQ(FreeLength({0, 0}, {1, 0}, 1.0, Block(), kFloor, 0.18, 0.02, 0.005), 1.0);
  EXPECT_EQ(FreeLength({1.9, 0}, {1, 0}, 1.0, Block(), kFloor, 0.18, 0.02, 0.005), 0.0);
}

TEST(SegmentBlocked, StopsShortOfTheTarget) {
  std::string owner;
  EXPECT_TRUE(SegmentBlocked({0, 0}, {4, 0}, 0.01, Block(), &owner));
  EXPECT_EQ(owner, "walls[0]");
  // Ends on the block's face: not blocked by the block itself.
  EXPECT_FALSE(SegmentBlocked({0, 0}, {2, 0}, 0.01, Block(), &owner));
  EXPECT_FALSE(SegmentBlocked({0, 2}, {4, 2}, 0.01, Block(), &owner));
}

// ---- approach geometry -------------------------------------------------------

TEST(ComputeApproach, StartDistanceAndAngleAreExact) {
  const Eigen::Vector2d base(5.0, 2.0);
  const ApproachFace face{{1, 0}, {0, -1}, "test"};
  for (double angle_deg : {-20.0, 0.0, 10.0, 20.0, 30.0, 45.0, 60.0}) {
    for (double distance : {1.0, 2.0, 3.0, 5.0}) {
      for (double forward : {0.0, 0.12}) {
        SCOPED_TRACE(::testing::Message() << angle_deg << " deg, " << distance << " m, forward "
                                          << forward);
        const double angle = angle_deg * kDeg;
        Result<ApproachGeometry> g =
            ComputeApproach(base, face, angle, distance, 0.4, 0.6, forward);
        ASSERT_TRUE(g.ok()) << g.error().message;
        // Camera sits `forward` ahead of the base along the heading.
        const Eigen::Vector2d heading(std::cos(g->start.yaw), std::sin(g->start.yaw));
        const Eigen::Vector2d camera =
            Eigen::Vector2d(g->start.x, g->start.y) + forward * heading;
        EXPECT_NEAR((camera - base).norm(), distance, 1e-3);
        EXPECT_NEAR((camera - base).norm(), distance, 1e-12);
        // Angle between heading and the face: +angle closes in on the face.
        EXPECT_NEAR(std::atan2(-heading.dot(face.free_normal), heading.dot(face.along)), angle,
                    1e-9);
        // The path passes the aim point 0.4 m off the face, abeam the edge.
        const Eigen::Vector2d aim = camera + g->aim_length * heading;
        EXPECT_NEAR((aim - Eigen::Vector2d(5.0, 1.6)).norm(), 0.0, 1e-12);
        // The stop is 0.6 m from the edge (0.4 cos(angle) < 0.6 always here).
        EXPECT_EQ(g->stop_reason, "stop_distance");
        EXPECT_NEAR((camera + g->travel * heading - base).norm(), 0.6, 1e-12);
        // Start is on the free side (y < 2), lateral_offset + L sin(angle) off the face.
        EXPECT_NEAR(base.y() - camera.y(), 0.4 + g->aim_length * std::sin(angle), 1e-12);
      }
    }
  }
}

TEST(ComputeApproach, ClosestApproachWhenStopDistanceIsNeverReached) {
  // 0.7 m offset at 30 deg never gets closer than 0.7 cos 30 = 0.606 m.
  const ApproachFace face{{1, 0}, {0, -1}, "test"};
  Result<ApproachGeometry> g = ComputeApproach({0, 0}, face, 30 * kDeg, 2.0, 0.7, 0.6, 0.0);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->stop_reason, "closest_approach");
  const Eigen::Vector2d end = g->camera_start + g->travel * g->heading;
  EXPECT_NEAR(end.norm(), 0.7 * std::cos(30 * kDeg), 1e-12);
}

TEST(ComputeApproach, RejectsImpossibleGeometry) {
  const ApproachFace face{{1, 0}, {0, -1}, "test"};
  EXPECT_EQ(ComputeApproach({0, 0}, face, 0.0, 0.5, 0.7, 0.3, 0.0).error().message,
            "lateral_offset (0.70 m) must be >= 0 and < distance (0.50 m)");
  EXPECT_EQ(ComputeApproach({0, 0}, face, 0.0, 2.0, 0.4, 2.0, 0.0).error().message,
            "stop_distance (2.00 m) must be >= 0 and < distance (2.00 m)");
  EXPECT_FALSE(ComputeApproach({0, 0}, face, 90 * kDeg, 2.0, 0.4, 0.6, 0.0).ok());
}

TEST(ApproachFaces, ConvexWallCornerHasBothFaces) {
  // An L-shaped wall turning left at (4, 0): its right side is the convex one.
  Result<worlds::World> world = worlds::LoadWorldFromString(
      "name: l\n"
      "walls:\n"
      "  - points: [[0, 0], [4, 0], [4, 3]]\n"
      "    thickness: 0.2\n"
      "floor: {polygon: [[-2, -2], [6, -2], [6, 4], [-2, 4]]}\n"
      "start: {x: 1, y: 1}\n",
      "l.yaml");
  ASSERT_TRUE(world.ok()) << world.error().message;
  const std::vector<worlds::VerticalEdge> edges = worlds::CandidateVerticalEdges(*world, 0.3);
  const worlds::VerticalEdge* convex = nullptr;
  for (const worlds::VerticalEdge& e : edges) {
    if (e.kind == EdgeKind::kConvexCorner) convex = &e;
  }
  ASSERT_NE(convex, nullptr);
  EXPECT_NEAR((convex->base - Eigen::Vector2d(4.1, -0.1)).norm(), 0.0, 1e-9);
  const std::vector<ApproachFace> faces = ApproachFaces(*world, *convex);
  ASSERT_EQ(faces.size(), 2u);
  // Along the first segment's outer face, driving +x, free side -y ...
  EXPECT_NEAR((faces[0].along - Eigen::Vector2d(1, 0)).norm(), 0.0, kExact);
  EXPECT_NEAR((faces[0].free_normal - Eigen::Vector2d(0, -1)).norm(), 0.0, kExact);
  // ... and along the second segment's outer face, driving -y, free side +x.
  EXPECT_NEAR((faces[1].along - Eigen::Vector2d(0, -1)).norm(), 0.0, kExact);
  EXPECT_NEAR((faces[1].free_normal - Eigen::Vector2d(1, 0)).norm(), 0.0, kExact);
  EXPECT_EQ(faces[0].label, "walls[0] segment 0");
  // A wall end has only its segment's face.
  const std::vector<ApproachFace> end_faces = ApproachFaces(*world, edges[0]);
  ASSERT_EQ(end_faces.size(), 1u);
  EXPECT_NEAR((end_faces[0].along - Eigen::Vector2d(-1, 0)).norm(), 0.0, kExact);
}

}  // namespace
}  // namespace monofrontier::scenarios
