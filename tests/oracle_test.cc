#include "oracle/oracle.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "oracle/oracle_image.h"
#include "tests/test_util.h"
#include "worlds/plan_geometry.h"
#include "worlds/plan_image.h"
#include "worlds/world_loader.h"

namespace monofrontier::oracle {
namespace {

using Eigen::Vector2d;
using worlds::Door;
using worlds::Wall;
using worlds::World;

// Tolerances: positions of edges are exact plan geometry (1e-9 m); pixels of
// analytic projections 1e-6 px; grid statements hold to the cell (0.05 m).
constexpr double kGeomTol = 1e-9;
constexpr double kPixelTol = 1e-6;

Wall MakeWall(std::vector<Vector2d> points, bool closed, double thickness = 0.1) {
  Wall wall;
  wall.points = std::move(points);
  wall.closed = closed;
  wall.thickness = thickness;
  wall.height = 2.5;
  return wall;
}

// T-junction: main corridor x in [0, 12], y in [0, 2]; a branch x in
// [5.1, 6.9] going north to y = 8. One closed 0.1 m wall on the floor
// outline, so the free corridor is y in [0.05, 1.95] and the branch's convex
// corners are at (5.15, 1.95) and (6.85, 1.95).
World TWorld() {
  World world;
  world.name = "t_junction";
  const std::vector<Vector2d> outline = {{0, 0}, {12, 0}, {12, 2}, {6.9, 2},
                                         {6.9, 8}, {5.1, 8}, {5.1, 2}, {0, 2}};
  world.walls.push_back(MakeWall(outline, true));
  world.floor.polygon = outline;
  return world;
}
const Vector2d kNearCorner(5.15, 1.95);
const Vector2d kFarCorner(6.85, 1.95);

// Two rooms: A = [0, 6] x [0, 2] (the robot's) and B = [0, 6] x [2, 6],
// split by a wall along y = 2 with a 0.9 m door centred at x = 3 (clear
// opening x in [2.55, 3.45]); hinge at x = 2.55; kLeft swings into B (away
// from the robot), kRight into A.
World DoorWorld(double open, Door::Swing swing = Door::Swing::kLeft) {
  World world;
  world.name = "door";
  const std::vector<Vector2d> outline = {{0, 0}, {6, 0}, {6, 6}, {0, 6}};
  world.walls.push_back(MakeWall(outline, true));
  world.walls.push_back(MakeWall({{0, 2}, {6, 2}}, false));
  world.floor.polygon = outline;
  Door door;
  door.at = {1, 0, 3.0, 0.9};
  door.height = 2.0;
  door.open = open;
  door.hinge = Door::Hinge::kStart;
  door.swing = swing;
  world.doors.push_back(door);
  return world;
}

// The same two rooms with a window (sill 0.9 m) instead of the door.
World WindowWorld() {
  World world = DoorWorld(0.0);
  world.name = "window";
  world.doors.clear();
  worlds::Window window;
  window.at = {1, 0, 3.0, 1.2};
  window.sill = 0.9;
  window.height = 1.2;
  world.windows.push_back(window);
  return world;
}

// A 14 x 14 m empty room.
World BigRoom() {
  World world;
  world.name = "big_room";
  const std::vector<Vector2d> outline = {{0, 0}, {14, 0}, {14, 14}, {0, 14}};
  world.walls.push_back(MakeWall(outline, true));
  world.floor.polygon = outline;
  return world;
}

// BigRoom with a four-legged desk (the default 1.2 x 0.6 m, legs 5 cm)
// centred at (4, 8.2).
World RoomWithDesk() {
  World world = BigRoom();
  worlds::Desk desk;
  desk.name = "desk";
  desk.center = {4.0, 8.2};
  world.desks.push_back(desk);
  return world;
}

Oracle MakeOracle(const World& world, const OracleOptions& options = {},
                  const CameraIntrinsics& intrinsics = {}) {
  auto oracle = Oracle::Create(world, intrinsics, CameraMount{}, options);
  EXPECT_TRUE(oracle.ok()) << (oracle.ok() ? "" : oracle.error().message);
  return std::move(oracle).value();
}

Pose2 Looking(double x, double y, double tx, double ty) {
  return {x, y, std::atan2(ty - y, tx - x)};
}

// The visible edge whose base is at `base` (1 mm), or nullptr.
const EdgeTruth* Find(const FrameTruth& truth, const Vector2d& base) {
  for (const EdgeTruth& e : truth.visible_edges) {
    if ((e.base - base).norm() < 1e-3) return &e;
  }
  return nullptr;
}
// The pointer points into `truth`: a temporary FrameTruth would leave it
// dangling at the end of the statement.
const EdgeTruth* Find(FrameTruth&& truth, const Vector2d& base) = delete;

// Turns in place through a full circle in 30 degree steps (the field of
// view is 62.7 degrees): the robot's surroundings within range become known.
FrameTruth LookAround(Oracle* oracle, double x, double y) {
  FrameTruth truth;
  for (int k = 0; k < 12; ++k) truth = oracle->Observe({x, y, k * M_PI / 6});
  return truth;
}

// ---------------------------------------------------------------------------
// Options and creation.

TEST(OracleOptions, CheckNamesTheField) {
  EXPECT_TRUE(OracleOptions{}.Check().ok());
  OracleOptions options;
  options.cell_m = 0;
  EXPECT_EQ(options.Check().error().message, "oracle.cell_m: must be > 0 metres, got 0");
  options = {};
  options.frontier_radius_m = -1;
  EXPECT_EQ(options.Check().error().message,
            "oracle.frontier_radius_m: must be >= 0 metres, got -1");
  options = {};
  options.robot_height_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(options.Check().error().message, "oracle.robot_height_m: must be > 0 metres, got nan");
}

TEST(Oracle, CreateRejectsBadInput) {
  World world = TWorld();
  OracleOptions options;
  options.range_m = -2;
  auto bad = Oracle::Create(world, CameraIntrinsics{}, CameraMount{}, options);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "oracle.range_m: must be > 0 metres, got -2");
  world.floor.polygon.clear();
  auto no_floor = Oracle::Create(world, CameraIntrinsics{}, CameraMount{});
  ASSERT_FALSE(no_floor.ok());
  EXPECT_EQ(no_floor.error().message, "oracle: the world has no floor polygon");
  options = {};
  options.cell_m = 1e-4;
  auto huge = Oracle::Create(TWorld(), CameraIntrinsics{}, CameraMount{}, options);
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error().message.find("is too large"), std::string::npos) << huge.error().message;
}

// ---------------------------------------------------------------------------
// Grid.

TEST(Oracle, OccupancyAndExactErosion) {
  const Oracle oracle = MakeOracle(TWorld());
  const auto occ = [&](double x, double y) {
    const Eigen::Vector2i c = oracle.CellOf({x, y});
    return oracle.occupancy().at<uint8_t>(c.y(), c.x());
  };
  EXPECT_EQ(occ(3.0, 1.0), 0);     // corridor
  EXPECT_EQ(occ(3.0, 2.0), 255);   // wall
  EXPECT_EQ(occ(3.0, 3.0), 128);   // outside the building
  EXPECT_EQ(occ(6.0, 8.0), 255);   // branch end wall
  EXPECT_EQ(occ(6.0, 7.9), 0);
  // Traversable = centre >= 0.18 m from the wall faces (y = 0.05, 1.95),
  // checked cell by cell along the corridor.
  for (int r = 0; r < oracle.rows(); ++r) {
    for (int c = 0; c < oracle.cols(); ++c) {
      const Vector2d p = oracle.CellCenter(c, r);
      if (p.x() < 1 || p.x() > 4 || p.y() < 0 || p.y() > 2) continue;
      const bool expected = std::min(p.y() - 0.05, 1.95 - p.y()) >= 0.18;
      EXPECT_EQ(oracle.traversable().at<uint8_t>(r, c) != 0, expected) << p.transpose();
    }
  }
  // Degenerate: a zero robot radius makes every free cell traversable.
  OracleOptions options;
  options.robot_radius_m = 0;
  const Oracle point_robot = MakeOracle(TWorld(), options);
  EXPECT_EQ(cv::countNonZero(point_robot.traversable()),
            cv::countNonZero(point_robot.occupancy() == 0));
}

TEST(Oracle, FieldOfViewFromIntrinsics) {
  const Oracle pinhole = MakeOracle(TWorld());
  EXPECT_NEAR(pinhole.fov_left(), std::atan(320.0 / 525.0), 1e-12);
  EXPECT_NEAR(pinhole.fov_right(), std::atan(320.0 / 525.0), 1e-12);
  // Barrel distortion: the border sees further out than the pinhole's.
  CameraIntrinsics barrel;
  barrel.distortion.k1 = -0.2;
  const Oracle distorted = MakeOracle(TWorld(), {}, barrel);
  EXPECT_GT(distorted.fov_right(), pinhole.fov_right() + 0.01);
  const double a = distorted.fov_right();
  const Eigen::Vector2d u = barrel.Project({std::tan(a), 0.0, 1.0});  // x right
  EXPECT_NEAR(u.x(), 639.5, 1e-6);
}

// ---------------------------------------------------------------------------
// Known space.

TEST(Oracle, KnownSpaceIsTheFieldOfViewWithinRange) {
  Oracle oracle = MakeOracle(BigRoom());
  const Pose2 pose{7.0, 7.0, 0.3};
  const FrameTruth truth = oracle.Observe(pose);
  const double cell = oracle.cell_m();
  const double half_diag = cell * std::sqrt(0.5);
  int checked_inside = 0;
  for (int r = 0; r < oracle.rows(); ++r) {
    for (int c = 0; c < oracle.cols(); ++c) {
      if (oracle.occupancy().at<uint8_t>(r, c) != 0) continue;
      const Vector2d v = oracle.CellCenter(c, r) - Vector2d(pose.x, pose.y);
      const double d = v.norm();
      double bearing = std::atan2(v.y(), v.x()) - pose.yaw;
      bearing = std::atan2(std::sin(bearing), std::cos(bearing));
      const double slack = d > 0 ? std::asin(std::min(1.0, half_diag / d)) : M_PI;
      const bool known = oracle.known().at<uint8_t>(r, c) != 0;
      // Known cells overlap the wedge; cells a cell inside it are known.
      if (known) {
        EXPECT_LE(d, oracle.options().range_m + half_diag);
        EXPECT_LE(bearing, oracle.fov_left() + slack);
        EXPECT_GE(bearing, -oracle.fov_right() - slack);
      }
      if (d > 2 * cell && d < oracle.options().range_m - cell &&
          bearing < oracle.fov_left() - 2 * slack && bearing > -oracle.fov_right() + 2 * slack) {
        EXPECT_TRUE(known) << v.transpose();
        ++checked_inside;
      }
    }
  }
  EXPECT_GT(checked_inside, 4000);
  EXPECT_EQ(truth.known_cells, cv::countNonZero(oracle.known()));
}

TEST(Oracle, ObstaclesCastShadows) {
  World world = BigRoom();
  // A 0.4 m square pillar 2 m ahead of the robot.
  world.walls.push_back(MakeWall({{9.0, 6.8}, {9.4, 6.8}, {9.4, 7.2}, {9.0, 7.2}}, true));
  Oracle oracle = MakeOracle(world);
  oracle.Observe({7.0, 7.0, 0.0});
  const auto known = [&](double x, double y) {
    const Eigen::Vector2i c = oracle.CellOf({x, y});
    return oracle.known().at<uint8_t>(c.y(), c.x()) != 0;
  };
  EXPECT_TRUE(known(8.5, 7.0));    // in front of the pillar
  EXPECT_FALSE(known(10.0, 7.0));  // behind it
  EXPECT_FALSE(known(11.5, 7.1));
  EXPECT_TRUE(known(10.0, 8.0));   // beside the shadow
  EXPECT_FALSE(known(5.0, 7.0));   // behind the robot
}

// ---------------------------------------------------------------------------
// Edges and labels.

TEST(Oracle, EdgeProjectionIsAnalytic) {
  Oracle oracle = MakeOracle(TWorld());
  const FrameTruth truth = oracle.Observe({3.0, 1.4, 0.0});
  const EdgeTruth* e = Find(truth, kNearCorner);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->kind, EdgeKind::kConvexCorner);
  EXPECT_EQ(e->owner, "walls[0]");
  const double depth = kNearCorner.x() - 3.0, left = kNearCorner.y() - 1.4;
  EXPECT_NEAR(e->distance_m, std::hypot(depth, left), kGeomTol);
  // Level camera 0.30 m above the floor: the base is 0.30 m below the axis;
  // the top (2.5 m) is above the image, clipped at its border v = -0.5.
  EXPECT_NEAR(e->image_bottom.x(), 319.5 - 525.0 * left / depth, kPixelTol);
  EXPECT_NEAR(e->image_bottom.y(), 239.5 + 525.0 * 0.30 / depth, kPixelTol);
  EXPECT_NEAR(e->image_top.x(), e->image_bottom.x(), kPixelTol);
  EXPECT_NEAR(e->image_top.y(), -0.5, 1e-6);
  // Only edges that start at the floor are candidates (no window here).
  for (const auto& edge : oracle.candidate_edges()) EXPECT_LE(edge.z_bottom, kFloorEdgeTolerance);
}

TEST(Oracle, EdgesOutOfViewRangeOrBehindWallsAreNotVisible) {
  Oracle oracle = MakeOracle(TWorld());
  const FrameTruth truth = oracle.Observe({3.0, 1.0, M_PI});  // looking west
  EXPECT_EQ(Find(truth, kNearCorner), nullptr);  // behind the camera
  OracleOptions short_range;
  short_range.range_m = 2.0;
  Oracle near = MakeOracle(TWorld(), short_range);
  const FrameTruth near_truth = near.Observe({3.0, 1.4, 0.0});
  EXPECT_EQ(Find(near_truth, kNearCorner), nullptr);  // 2.22 m away
  // The branch's end corners (y = 7.95) are hidden by the corridor wall.
  const FrameTruth ahead = oracle.Observe({3.0, 1.0, 0.5});
  EXPECT_EQ(Find(ahead, {5.15, 7.95}), nullptr);
  EXPECT_EQ(Find(ahead, {6.85, 7.95}), nullptr);
}

TEST(Oracle, TJunctionBranchCornersAreFrontierWhenApproached) {
  // Driving east along the corridor, 0.55 m from its north wall: the
  // camera sees into the branch at a shallow angle past the near corner;
  // the unexplored branch lies beside both corners.
  Oracle oracle = MakeOracle(TWorld());
  int frames = 0;
  for (double x = 2.0; x <= 3.0 + 1e-9; x += 0.25) {
    const FrameTruth truth = oracle.Observe({x, 1.4, 0.0});
    const EdgeTruth* near = Find(truth, kNearCorner);
    const EdgeTruth* far = Find(truth, kFarCorner);
    ASSERT_NE(near, nullptr) << "x = " << x;
    ASSERT_NE(far, nullptr) << "x = " << x;
    EXPECT_TRUE(near->frontier_v1) << "x = " << x;
    EXPECT_TRUE(far->frontier_v1) << "x = " << x;
    EXPECT_GT(truth.frontier_cells, 0);
    ++frames;
  }
  EXPECT_EQ(frames, 5);
}

TEST(Oracle, ConcaveRoomCornersAreNotFrontier) {
  Oracle oracle = MakeOracle(TWorld());
  const FrameTruth truth = oracle.Observe({3.0, 1.0, M_PI});  // towards the west end
  EXPECT_GT(truth.frontier_cells, 0);  // the unexplored rest of the world
  for (const Vector2d& corner : {Vector2d(0.05, 0.05), Vector2d(0.05, 1.95)}) {
    const EdgeTruth* e = Find(truth, corner);
    ASSERT_NE(e, nullptr) << corner.transpose();
    EXPECT_EQ(e->kind, EdgeKind::kConcaveCorner);
    EXPECT_FALSE(e->frontier);
  }
}

TEST(Oracle, LabelsChangeOnceTheRobotHasSeenBehindTheCorners) {
  Oracle oracle = MakeOracle(TWorld());
  const FrameTruth before = oracle.Observe({3.0, 1.4, 0.0});
  ASSERT_NE(Find(before, kNearCorner), nullptr);
  ASSERT_NE(Find(before, kFarCorner), nullptr);
  EXPECT_TRUE(Find(before, kNearCorner)->frontier);
  EXPECT_TRUE(Find(before, kFarCorner)->frontier_v1);  // version 2: it hides nothing
  // Drive into the junction and up the branch, looking around on the way.
  LookAround(&oracle, 6.0, 1.0);
  for (double y = 1.0; y <= 5.0 + 1e-9; y += 0.5) oracle.Observe({6.0, y, M_PI / 2});
  LookAround(&oracle, 6.0, 5.0);
  // Back at the first pose: the branch is known, its corners no longer
  // border unknown space.
  const FrameTruth after = oracle.Observe({3.0, 1.4, 0.0});
  ASSERT_NE(Find(after, kNearCorner), nullptr);
  ASSERT_NE(Find(after, kFarCorner), nullptr);
  EXPECT_FALSE(Find(after, kNearCorner)->frontier);
  EXPECT_FALSE(Find(after, kFarCorner)->frontier);
  EXPECT_GT(after.known_cells, before.known_cells);
  EXPECT_EQ(after.frame, before.frame + 12 + 9 + 12 + 1);
}

TEST(Oracle, ClosedDoorJambsAreNotFrontier) {
  Oracle oracle = MakeOracle(DoorWorld(0.0));
  // Room A is fully seen; room B behind the closed door is unknown but not
  // reachable, so there is no frontier at all.
  EXPECT_EQ(LookAround(&oracle, 3.0, 1.0).frontier_cells, 0);
  std::set<std::string> seen;
  for (double x = 0.6; x <= 5.4 + 1e-9; x += 0.6) {
    const FrameTruth truth = oracle.Observe(Looking(x, 0.7, 3.0, 2.0));
    EXPECT_EQ(truth.frontier_cells, 0);
    for (const EdgeTruth& e : truth.visible_edges) {
      EXPECT_FALSE(e.frontier) << EdgeKindName(e.kind) << " at " << e.base.transpose();
      if (e.kind == EdgeKind::kDoorJamb) seen.insert(std::to_string(e.id));
    }
  }
  EXPECT_EQ(seen.size(), 2u);  // the two room-A faces of the jambs
}

TEST(Oracle, DoorOpen90DegreesHasFrontierJambs) {
  // Opened towards the robot: the far (room B) corners of both jambs look
  // into unexplored room B.
  {
    Oracle oracle = MakeOracle(DoorWorld(M_PI / 2, Door::Swing::kRight));
    LookAround(&oracle, 3.0, 1.0);
    const FrameTruth truth = oracle.Observe(Looking(3.3, 0.7, 3.0, 2.0));
    EXPECT_GT(truth.frontier_cells, 0);
    const EdgeTruth* hinge = Find(truth, {2.55, 2.06});
    const EdgeTruth* latch = Find(truth, {3.45, 2.06});
    ASSERT_NE(hinge, nullptr);
    ASSERT_NE(latch, nullptr);
    EXPECT_EQ(hinge->kind, EdgeKind::kDoorJamb);
    EXPECT_TRUE(hinge->frontier);
    EXPECT_TRUE(latch->frontier);
  }
  // Opened away from the robot: the leaf stands along the hinge jamb and
  // hides room B behind it, so the latch jamb and the leaf's free edge are
  // the frontier edges; the hinge jamb's room-A corner is not.
  {
    Oracle oracle = MakeOracle(DoorWorld(M_PI / 2, Door::Swing::kLeft));
    LookAround(&oracle, 3.0, 1.0);
    const FrameTruth truth = oracle.Observe(Looking(3.3, 0.7, 3.0, 2.0));
    const EdgeTruth* hinge = Find(truth, {2.55, 1.94});
    const EdgeTruth* latch = Find(truth, {3.45, 2.06});
    ASSERT_NE(hinge, nullptr);
    ASSERT_NE(latch, nullptr);
    EXPECT_FALSE(hinge->frontier);
    EXPECT_TRUE(latch->frontier);
    bool leaf_frontier = false;
    for (const EdgeTruth& e : truth.visible_edges) {
      if (e.kind == EdgeKind::kDoorLeafEdge && e.frontier) leaf_frontier = true;
    }
    EXPECT_TRUE(leaf_frontier);
  }
}

TEST(Oracle, DoorOpenTenCentimetresIsNotFrontier) {
  // The leaf's free end 10 cm out of the frame: narrower than the robot.
  const double open = std::asin(0.10 / (0.9 - 2 * worlds::kDoorLeafGap));
  const World world = DoorWorld(open);
  Oracle oracle = MakeOracle(world);
  const auto component = [&](double x, double y) {
    const Eigen::Vector2i c = oracle.CellOf({x, y});
    return oracle.traversable().at<uint8_t>(c.y(), c.x()) != 0;
  };
  EXPECT_TRUE(component(3.0, 1.0));
  EXPECT_TRUE(component(3.0, 4.0));
  EXPECT_EQ(LookAround(&oracle, 3.0, 1.0).frontier_cells, 0);
  int jambs = 0;
  for (double x = 0.6; x <= 5.4 + 1e-9; x += 0.6) {
    const FrameTruth truth = oracle.Observe(Looking(x, 0.7, 3.0, 2.0));
    EXPECT_EQ(truth.frontier_cells, 0);
    for (const EdgeTruth& e : truth.visible_edges) {
      EXPECT_FALSE(e.frontier) << EdgeKindName(e.kind) << " at " << e.base.transpose();
      jambs += e.kind == EdgeKind::kDoorJamb ? 1 : 0;
    }
  }
  EXPECT_GT(jambs, 0);
  // Degenerate: opened to a 0.6 m gap the robot fits through, room B is
  // reachable and becomes frontier space.
  Oracle wider = MakeOracle(DoorWorld(std::asin(0.6 / (0.9 - 2 * worlds::kDoorLeafGap))));
  EXPECT_GT(LookAround(&wider, 3.0, 1.0).frontier_cells, 0);
}

// ---------------------------------------------------------------------------
// Label version 2 (occlusion frontiers, DESIGN §4 step 5) against version 1.

TEST(OracleOptions, LabelVersionAndOcclusionRadiusAreChecked) {
  OracleOptions options;
  EXPECT_EQ(options.label_version, 2);
  options.label_version = 3;
  EXPECT_EQ(options.Check().error().message, "oracle.label_version: must be 1 or 2, got 3");
  options = {};
  options.occlusion_radius_m = -0.1;
  EXPECT_EQ(options.Check().error().message,
            "oracle.occlusion_radius_m: must be >= 0 metres, got -0.1");
}

// A 4 x 3 m room, nothing else in it.
World SmallRoom() {
  World world;
  world.name = "small_room";
  const std::vector<Vector2d> outline = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};
  world.walls.push_back(MakeWall(outline, true));
  world.floor.polygon = outline;
  return world;
}

TEST(OracleLabelV2, ConeSideNearAConcaveCornerLabelsNothing) {
  // The camera at (3.4, 2.5) turned so that the right border of the view
  // cone meets the south wall at x = 3.6, 0.35 m short of the concave
  // corner (3.95, 0.05): the unseen sliver between the cone's side and the
  // wall makes frontier cells 0.4 m from the corner. Nothing hides them.
  Oracle oracle = MakeOracle(SmallRoom());
  const Vector2d camera(3.4, 2.5);
  const double yaw = std::atan2(0.05 - 2.5, 3.6 - 3.4) + oracle.fov_right();
  const FrameTruth truth = oracle.Observe({camera.x(), camera.y(), yaw});
  const EdgeTruth* corner = Find(truth, {3.95, 0.05});
  ASSERT_NE(corner, nullptr);
  EXPECT_EQ(corner->kind, EdgeKind::kConcaveCorner);
  EXPECT_GT(truth.frontier_cells, 0);
  EXPECT_TRUE(corner->frontier_v1);   // version 1: a frontier cell within r_f
  EXPECT_FALSE(corner->frontier_v2);  // version 2: the corner hides nothing
  EXPECT_FALSE(corner->frontier);     // version 2 is the default
  // Version 1 selected: the same geometry, the old label.
  OracleOptions v1;
  v1.label_version = 1;
  Oracle old = MakeOracle(SmallRoom(), v1);
  const FrameTruth old_truth = old.Observe({camera.x(), camera.y(), yaw});
  const EdgeTruth* old_corner = Find(old_truth, {3.95, 0.05});
  ASSERT_NE(old_corner, nullptr);
  EXPECT_TRUE(old_corner->frontier);
}

TEST(OracleLabelV2, DeskOnTheConeSideIsNotFrontier) {
  // A four-legged desk whose far-left leg lies just inside the left border
  // of the view cone; the floor beyond the border was never in view. The
  // legs hide no floor a robot could reach and no desk edge is frontier,
  // while version 1 calls the legs by the cone's side frontier.
  const World world = RoomWithDesk();
  Oracle oracle = MakeOracle(world);
  // The left border through (4.6, 8.6) at the last pose: just past the
  // rear right leg at (4.57, 8.47).
  const double yaw = std::atan2(8.6 - 7.0, 4.6 - 2.0) - oracle.fov_left() + 0.02;
  // Driving 1 m while turning left 0.03 rad per 0.1 m: the border sweeps
  // outwards, so the floor beyond its last place was never in view; the
  // legs' shadows were seen from the other places.
  FrameTruth truth;
  for (int k = 0; k <= 10; ++k) truth = oracle.Observe({1.0 + 0.1 * k, 7.0, yaw - 0.03 * (10 - k)});
  int desk_edges = 0, v1_frontier = 0;
  for (const EdgeTruth& e : truth.visible_edges) {
    if (e.kind != EdgeKind::kDeskEdge) continue;
    ++desk_edges;
    v1_frontier += e.frontier_v1 ? 1 : 0;
    EXPECT_FALSE(e.frontier_v2) << "desk edge at " << e.base.transpose();
  }
  EXPECT_GT(desk_edges, 0);
  EXPECT_GT(v1_frontier, 0);
}

TEST(OracleLabelV2, TJunctionCornerBeforeAndAfterTheRobotPassesIt) {
  // Approaching along the corridor: the near branch corner hides the
  // unexplored branch (frontier); the far corner hides nothing (the
  // branch's shadow line passes 0.3 m from it, which made it frontier in
  // version 1).
  Oracle oracle = MakeOracle(TWorld());
  for (double x = 2.0; x <= 3.0 + 1e-9; x += 0.25) {
    const FrameTruth truth = oracle.Observe({x, 1.4, 0.0});
    const EdgeTruth* near = Find(truth, kNearCorner);
    const EdgeTruth* far = Find(truth, kFarCorner);
    ASSERT_NE(near, nullptr) << "x = " << x;
    ASSERT_NE(far, nullptr) << "x = " << x;
    EXPECT_TRUE(near->frontier_v2) << "x = " << x;
    EXPECT_TRUE(near->frontier_v1) << "x = " << x;
    EXPECT_FALSE(far->frontier_v2) << "x = " << x;
    EXPECT_TRUE(far->frontier_v1) << "x = " << x;
  }
  // Past the junction, the branch looked into and driven up: turned back
  // west, both corners are in view again and hide nothing unknown.
  LookAround(&oracle, 6.0, 1.0);
  for (double y = 1.0; y <= 5.0 + 1e-9; y += 0.5) oracle.Observe({6.0, y, M_PI / 2});
  LookAround(&oracle, 6.0, 5.0);
  const FrameTruth after = oracle.Observe({9.0, 1.0, M_PI});
  const EdgeTruth* near = Find(after, kNearCorner);
  const EdgeTruth* far = Find(after, kFarCorner);
  ASSERT_NE(near, nullptr);
  ASSERT_NE(far, nullptr);
  EXPECT_FALSE(near->frontier_v2);
  EXPECT_FALSE(far->frontier_v2);
}

TEST(OracleLabelV2, BothJambsOfAnOpenDoor) {
  // The door opened 90 degrees towards the robot; room A looked around,
  // then the robot faces the doorway: the room-B corners of both jambs
  // bound the view into unexplored room B and hide the rest of it.
  Oracle oracle = MakeOracle(DoorWorld(M_PI / 2, Door::Swing::kRight));
  LookAround(&oracle, 3.0, 1.0);
  const FrameTruth truth = oracle.Observe(Looking(3.3, 0.7, 3.0, 2.0));
  const EdgeTruth* hinge = Find(truth, {2.55, 2.06});
  const EdgeTruth* latch = Find(truth, {3.45, 2.06});
  ASSERT_NE(hinge, nullptr);
  ASSERT_NE(latch, nullptr);
  EXPECT_TRUE(hinge->frontier_v2);
  EXPECT_TRUE(latch->frontier_v2);
  // Closed, the same pose: room B is unreachable, no jamb is frontier in
  // either version.
  Oracle closed = MakeOracle(DoorWorld(0.0));
  LookAround(&closed, 3.0, 1.0);
  for (const EdgeTruth& e : closed.Observe(Looking(3.3, 0.7, 3.0, 2.0)).visible_edges) {
    EXPECT_FALSE(e.frontier_v1) << EdgeKindName(e.kind) << " at " << e.base.transpose();
    EXPECT_FALSE(e.frontier_v2) << EdgeKindName(e.kind) << " at " << e.base.transpose();
  }
}

// Seen obliquely from room A, the latch jamb's reveal (0.12 m deep, the
// wall and its casing) faces the camera: its room-A corner is convex with both faces
// in view and hides nothing, only its room-B corner hides room B (with
// silhouette_labels, step 6). Version 1 and the closest approach alone
// (r_occ 0.15 m is more than the 0.12 m between the corners) label both.
// The hinge jamb's room-A corner is a silhouette with room B behind it.
TEST(OracleLabelV2, OnlyTheHidingCornerOfAJambWhoseRevealIsSeen) {
  OracleOptions options;
  options.silhouette_labels = true;
  Oracle oracle = MakeOracle(DoorWorld(M_PI / 2, Door::Swing::kLeft), options);
  LookAround(&oracle, 1.5, 1.0);
  const FrameTruth truth = oracle.Observe(Looking(1.5, 0.9, 3.45, 2.0));
  const EdgeTruth* room_a = Find(truth, {3.45, 1.94});
  const EdgeTruth* room_b = Find(truth, {3.45, 2.06});
  const EdgeTruth* hinge = Find(truth, {2.55, 1.94});
  ASSERT_NE(room_a, nullptr);
  ASSERT_NE(room_b, nullptr);
  ASSERT_NE(hinge, nullptr);
  EXPECT_FALSE(room_a->silhouette);
  EXPECT_FALSE(room_a->frontier_v2);
  EXPECT_TRUE(room_a->frontier_v1);
  EXPECT_TRUE(room_b->silhouette);
  EXPECT_TRUE(room_b->frontier_v2);
  EXPECT_TRUE(hinge->silhouette);
  EXPECT_TRUE(hinge->frontier_v2);
  // A concave corner is never a silhouette: room A's south-east corner,
  // looked at from inside the room.
  int concave = 0;
  for (const EdgeTruth& e : oracle.Observe(Looking(3.0, 1.0, 6.0, 0.0)).visible_edges) {
    if (e.kind != EdgeKind::kConcaveCorner) continue;
    ++concave;
    EXPECT_FALSE(e.silhouette) << e.base.transpose();
  }
  EXPECT_GT(concave, 0);
  // Without silhouette_labels (the default) the closest approach alone
  // labels the room-A corner frontier too; the silhouette is still reported.
  Oracle plain = MakeOracle(DoorWorld(M_PI / 2, Door::Swing::kLeft));
  LookAround(&plain, 1.5, 1.0);
  const FrameTruth plain_truth = plain.Observe(Looking(1.5, 0.9, 3.45, 2.0));
  const EdgeTruth* plain_room_a = Find(plain_truth, {3.45, 1.94});
  ASSERT_NE(plain_room_a, nullptr);
  EXPECT_TRUE(plain_room_a->frontier_v2);
  EXPECT_FALSE(plain_room_a->silhouette);
}

// The silhouette test works at the image's resolution (16 px either side
// of the base). A 5 cm leg seen along its diagonal from 3 m spans 7 cm,
// 12 px: the rays 9 cm either side of its front corner both pass it, and
// that corner hides what the leg hides. From 0.8 m (46 px) the rays, 2.4 cm
// either side, stop at the leg's two faces: the front corner hides nothing,
// only the two side corners do.
TEST(OracleLabelV2, ALegsFrontCornerIsASilhouetteOnlyWhenTheLegIsThinInTheImage) {
  const World world = RoomWithDesk();
  // The front-left leg: x in [3.45, 3.5], y in [7.95, 8.0].
  const Vector2d front(3.45, 7.95), left(3.45, 8.0), right(3.5, 7.95);
  for (const double away : {3.0, 0.8}) {
    Oracle oracle = MakeOracle(world);
    const double d = away / std::sqrt(2.0);
    const FrameTruth truth = oracle.Observe(Looking(front.x() - d, front.y() - d, front.x(), front.y()));
    const EdgeTruth* f = Find(truth, front);
    const EdgeTruth* l = Find(truth, left);
    const EdgeTruth* r = Find(truth, right);
    ASSERT_NE(f, nullptr) << away;
    ASSERT_NE(l, nullptr) << away;
    ASSERT_NE(r, nullptr) << away;
    EXPECT_EQ(f->silhouette, away > 2.0) << away;
    EXPECT_TRUE(l->silhouette) << away;
    EXPECT_TRUE(r->silhouette) << away;
  }
}

TEST(Oracle, WindowFrameEdgesAreCandidatesButNeverFrontier) {
  Oracle oracle = MakeOracle(WindowWorld());
  int window_edges = 0;
  for (const auto& edge : oracle.candidate_edges()) {
    if (edge.kind != EdgeKind::kWindowFrame) continue;
    ++window_edges;
    EXPECT_NEAR(edge.z_bottom, 0.9, kGeomTol);
  }
  EXPECT_EQ(window_edges, 4);
  EXPECT_EQ(LookAround(&oracle, 3.0, 1.0).frontier_cells, 0);
  int visible = 0;
  for (double x = 1.0; x <= 5.0 + 1e-9; x += 0.5) {
    for (const EdgeTruth& e : oracle.Observe(Looking(x, 0.6, 3.0, 2.0)).visible_edges) {
      EXPECT_FALSE(e.frontier);
      visible += e.kind == EdgeKind::kWindowFrame ? 1 : 0;
    }
  }
  EXPECT_GT(visible, 0);
  OracleOptions no_windows;
  no_windows.include_window_frames = false;
  const Oracle without = MakeOracle(WindowWorld(), no_windows);
  EXPECT_EQ(without.candidate_edges().size(), oracle.candidate_edges().size() - 4);
  for (const auto& edge : without.candidate_edges()) {
    EXPECT_NE(edge.kind, EdgeKind::kWindowFrame);
  }
}

TEST(Oracle, RobotOutsideTheBuildingAndReset) {
  Oracle oracle = MakeOracle(TWorld());
  const FrameTruth outside = oracle.Observe({3.0, 5.0, 0.0});  // north of the corridor
  EXPECT_EQ(outside.frame, 0);
  EXPECT_EQ(outside.frontier_cells, 0);
  for (const EdgeTruth& e : outside.visible_edges) EXPECT_FALSE(e.frontier);
  EXPECT_EQ(cv::countNonZero(oracle.FrontierMask()), 0);
  oracle.Observe({3.0, 1.0, 0.0});
  EXPECT_GT(cv::countNonZero(oracle.FrontierMask()), 0);
  oracle.Reset();
  EXPECT_EQ(cv::countNonZero(oracle.known()), 0);
  EXPECT_EQ(oracle.Observe({3.0, 1.0, 0.0}).frame, 0);
}

// ---------------------------------------------------------------------------
// Picture.

TEST(OracleImage, DrawsTheFrameOnThePlan) {
  const World world = TWorld();
  Oracle oracle = MakeOracle(world);
  std::vector<Pose2> path;
  FrameTruth truth;
  for (double x = 1.0; x <= 3.0 + 1e-9; x += 0.25) {
    path.push_back({x, 1.4, 0.0});
    truth = oracle.Observe(path.back());
  }
  worlds::PlanImageOptions options;
  auto image = RenderOracleImage(world, oracle, path, truth, options);
  ASSERT_TRUE(image.ok()) << image.error().message;
  auto layout = worlds::ComputePlanLayout(world, options);
  ASSERT_TRUE(layout.ok());
  EXPECT_EQ(image->cols, layout->cols);
  EXPECT_GE(image->rows, layout->rows);
  EXPECT_EQ(image->type(), CV_8UC3);
  // The near corner's dot is green (frontier), the far end's concave corner
  // (not visible: behind the camera) grey.
  const auto pixel = [&](const Vector2d& p) {
    const Vector2d q = layout->transform.PixelFromWorld(p);
    return image->at<cv::Vec3b>(static_cast<int>(std::lround(q.y())),
                                static_cast<int>(std::lround(q.x())));
  };
  EXPECT_EQ(pixel(kNearCorner), cv::Vec3b(0, 190, 0));
  EXPECT_EQ(pixel({0.05, 0.05}), cv::Vec3b(170, 170, 170));
  // Some frontier cell is drawn magenta.
  const cv::Mat frontier = oracle.FrontierMask();
  cv::Point cell(-1, -1);
  for (int r = 0; r < frontier.rows && cell.x < 0; ++r) {
    for (int c = 0; c < frontier.cols; ++c) {
      if (frontier.at<uint8_t>(r, c) != 0) {
        cell = {c, r};
        break;
      }
    }
  }
  ASSERT_GE(cell.x, 0);
  EXPECT_EQ(pixel(oracle.CellCenter(cell.x, cell.y)), cv::Vec3b(255, 0, 255));
  // Errors come from the plan image.
  options.pixels_per_metre = 0;
  auto bad = RenderOracleImage(world, oracle, path, truth, options);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "pixels_per_metre: must be > 0, got 0");
}

// ---------------------------------------------------------------------------
// Smoke test on a shipped world (and the per-frame cost, printed: DESIGN §7
// keeps timings out of pass/fail).

TEST(OracleSmoke, OfficeCorridorRun) {
  auto world = worlds::LoadWorld(testing::SourcePath("worlds/office.yaml"));
  ASSERT_TRUE(world.ok()) << world.error().message;
  const auto t0 = std::chrono::steady_clock::now();
  Oracle oracle = MakeOracle(*world);
  const auto t1 = std::chrono::steady_clock::now();
  // 300 frames: down the corridor (y = 5) and back, weaving +-20 degrees.
  std::vector<Pose2> path;
  for (int i = 0; i < 300; ++i) {
    const double s = i < 150 ? i / 149.0 : (299 - i) / 149.0;
    const double yaw = (i < 150 ? 0.0 : M_PI) + 0.35 * std::sin(i * 0.2);
    path.push_back({1.0 + 14.0 * s, 5.0, yaw});
  }
  int frontier_labels = 0, other_labels = 0;
  FrameTruth truth;
  double total_ms = 0, worst_ms = 0;
  for (const Pose2& pose : path) {
    const auto a = std::chrono::steady_clock::now();
    truth = oracle.Observe(pose);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
    total_ms += ms;
    worst_ms = std::max(worst_ms, ms);
    for (const EdgeTruth& e : truth.visible_edges) (e.frontier ? frontier_labels : other_labels)++;
  }
  std::printf("[ oracle   ] office: grid %d x %d, %zu candidate edges, %zu footprints; Create %.1f ms; "
              "Observe %.3f ms/frame mean, %.3f ms worst over %zu frames\n",
              oracle.cols(), oracle.rows(), oracle.candidate_edges().size(),
              oracle.footprints().size(),
              std::chrono::duration<double, std::milli>(t1 - t0).count(), total_ms / path.size(),
              worst_ms, path.size());
  EXPECT_EQ(truth.frame, 299);
  EXPECT_GT(frontier_labels, 0);
  EXPECT_GT(other_labels, 0);
  EXPECT_GT(truth.frontier_cells, 0);  // the rooms behind the open doors
  testing::TempDir dir;
  auto image = RenderOracleImage(*world, oracle, path, truth);
  ASSERT_TRUE(image.ok()) << image.error().message;
  ASSERT_TRUE(cv::imwrite(dir.File("office.png"), *image));
  EXPECT_FALSE(cv::imread(dir.File("office.png")).empty());
}

}  // namespace
}  // namespace monofrontier::oracle
