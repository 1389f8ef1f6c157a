#include "worlds/footprints.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "tests/test_util.h"
#include "worlds/plan_geometry.h"
#include "worlds/polygon.h"
#include "worlds/props.h"

namespace monofrontier::worlds {
namespace {

using Eigen::Vector2d;

constexpr double kTol = 1e-9;  // metres: footprints are exact plan geometry

// A straight wall 4 m along x, 0.1 m thick, 2.5 m high.
World WallWorld() {
  World world;
  Wall wall;
  wall.points = {{0, 0}, {4, 0}};
  wall.thickness = 0.1;
  wall.height = 2.5;
  world.walls.push_back(wall);
  world.floor.polygon = {{-1, -2}, {5, -2}, {5, 2}, {-1, 2}};
  return world;
}

// The wall with a 0.9 m door at its middle (clear opening x in [1.55, 2.45]).
World DoorInWall(double open, double frame_width = 0.05) {
  World world = WallWorld();
  Door door;
  door.at = {0, 0, 2.0, 0.9};
  door.height = 2.0;
  door.open = open;
  door.frame_width = frame_width;
  world.doors.push_back(door);
  return world;
}

World DeskWorld(Desk::Style style) {
  World world;
  Desk desk;
  desk.center = {0, 0};
  desk.width = 1.2;
  desk.depth = 0.6;
  desk.height = 0.75;
  desk.style = style;
  world.desks.push_back(desk);
  return world;
}

int CountOwner(const std::vector<Footprint>& footprints, const std::string& owner) {
  int n = 0;
  for (const Footprint& f : footprints) n += f.owner == owner ? 1 : 0;
  return n;
}

double TotalArea(const std::vector<Footprint>& footprints, const std::string& owner) {
  double area = 0;
  for (const Footprint& f : footprints) {
    if (f.owner == owner) area += SignedArea(f.polygon);
  }
  return area;
}

TEST(ObstacleFootprints, StraightWallIsOneCounterClockwiseQuad) {
  const auto footprints = ObstacleFootprints(WallWorld(), 0.45);
  ASSERT_EQ(footprints.size(), 1u);
  EXPECT_EQ(footprints[0].owner, "walls[0]");
  EXPECT_NEAR(SignedArea(footprints[0].polygon), 4.0 * 0.1, kTol);  // > 0: counter-clockwise
}

TEST(ObstacleFootprints, DoorOpeningIsFreeAtFloorLevel) {
  const World world = DoorInWall(M_PI / 2);
  const auto footprints = ObstacleFootprints(world, 0.45);
  // The wall is split at the clear opening: 1.55 m + 1.55 m of it.
  EXPECT_EQ(CountOwner(footprints, "walls[0]"), 2);
  EXPECT_NEAR(TotalArea(footprints, "walls[0]"), 3.1 * 0.1, kTol);
  // Two jambs (the head is above the robot), and the leaf.
  EXPECT_EQ(CountOwner(footprints, "doors[0].frame"), 2);
  EXPECT_EQ(CountOwner(footprints, "doors[0].leaf"), 1);
  // The opening's centre: 0.45 m to each jamb; the leaf stands at the hinge
  // jamb (x in [1.552, 1.592], y from 0.02 on), its corner is nearer.
  EXPECT_NEAR(DistanceToObstacles(footprints, {2.0, 0.0}), std::hypot(0.408, 0.02), kTol);
  EXPECT_NEAR(DistanceToObstacles(footprints, {2.0, -0.3}), std::hypot(0.45, 0.3 - 0.06), kTol);
  // The leaf at 90 degrees is where DoorLeafBox puts it.
  for (const Footprint& f : footprints) {
    if (f.owner != "doors[0].leaf") continue;
    const auto corners = DoorLeafBox(world, 0).Corners();
    for (const Vector2d& c : corners) {
      double best = std::numeric_limits<double>::infinity();
      for (const Vector2d& p : f.polygon) best = std::min(best, (p - c).norm());
      EXPECT_LT(best, kTol);
    }
  }
}

TEST(ObstacleFootprints, ClosedDoorLeafBlocksTheOpening) {
  const auto footprints = ObstacleFootprints(DoorInWall(0.0), 0.45);
  EXPECT_EQ(DistanceToObstacles(footprints, {2.0, 0.0}), 0.0);
}

TEST(ObstacleFootprints, DoorLowerThanTheRobotStaysBlocked) {
  // A 2.2 m tall robot does not fit under the 2 m door head: the wall above
  // the opening occupies part of (0, 2.2].
  const auto footprints = ObstacleFootprints(DoorInWall(M_PI / 2), 2.2);
  EXPECT_EQ(CountOwner(footprints, "walls[0]"), 1);
  EXPECT_EQ(DistanceToObstacles(footprints, {2.0, 0.0}), 0.0);
}

TEST(ObstacleFootprints, WindowOpeningStaysBlocked) {
  World world = WallWorld();
  Window window;
  window.at = {0, 0, 2.0, 1.2};
  window.sill = 0.9;
  window.height = 1.2;
  world.windows.push_back(window);
  const auto footprints = ObstacleFootprints(world, 0.45);
  EXPECT_EQ(CountOwner(footprints, "walls[0]"), 1);
  EXPECT_NEAR(TotalArea(footprints, "walls[0]"), 0.4, kTol);
  // The casing starts at sill - frame_width = 0.85 m: above the robot.
  EXPECT_EQ(CountOwner(footprints, "windows[0].frame"), 0);
  // A 1 m robot meets both jambs and the sill, not the head (from 2.1 m).
  EXPECT_EQ(CountOwner(ObstacleFootprints(world, 1.0), "windows[0].frame"), 3);
  EXPECT_EQ(DistanceToObstacles(footprints, {2.0, 0.0}), 0.0);
  // Degenerate: a window reaching down to the floor and above the robot is
  // an opening like a door's (nothing of the wall is left in (0, 0.45]).
  world.windows[0].sill = 0.0;
  world.windows[0].frame_width = 0.0;
  EXPECT_GT(DistanceToObstacles(ObstacleFootprints(world, 0.45), {2.0, 0.0}), 0.5);
}

TEST(ObstacleFootprints, LegsDeskTopDoesNotBlockALowRobotButItsLegsDo) {
  const World world = DeskWorld(Desk::Style::kLegs);
  const auto low = ObstacleFootprints(world, 0.45);
  EXPECT_EQ(CountOwner(low, "desks[0]"), 4);  // the legs only
  // From the desk centre to the nearest leg corner (legs 0.05 m square, 0.05 m
  // in from the top's corners: inner corner at (0.5, 0.2)).
  EXPECT_NEAR(DistanceToObstacles(low, {0, 0}), std::hypot(0.5, 0.2), kTol);
  EXPECT_EQ(DistanceToObstacles(low, {0.525, 0.225}), 0.0);  // inside a leg
  // A robot taller than the desk hits the top.
  const auto tall = ObstacleFootprints(world, 1.0);
  EXPECT_EQ(CountOwner(tall, "desks[0]"), 5);
  EXPECT_EQ(DistanceToObstacles(tall, {0, 0}), 0.0);
}

TEST(ObstacleFootprints, PanelsDeskBlocks) {
  const auto footprints = ObstacleFootprints(DeskWorld(Desk::Style::kPanels), 0.45);
  EXPECT_EQ(CountOwner(footprints, "desks[0]"), 3);  // two side panels, back panel
  EXPECT_EQ(DistanceToObstacles(footprints, {0.585, 0.0}), 0.0);   // side panel
  EXPECT_EQ(DistanceToObstacles(footprints, {0.0, 0.285}), 0.0);   // back panel
  EXPECT_NEAR(DistanceToObstacles(footprints, {0.0, 0.0}), 0.27, kTol);
}

TEST(ObstacleFootprints, PropBlocksOnlyWhenItsBottomIsBelowTheRobot) {
  World world;
  Prop prop;
  prop.mesh_path = testing::SourcePath("worlds/meshes/cabinet.obj");
  prop.position = {1.0, 2.0, 0.0};
  prop.yaw = 0.3;
  world.props.push_back(prop);
  auto parts = LoadPropParts(prop, 0);
  ASSERT_TRUE(parts.ok()) << parts.error().message;
  Eigen::Vector3d lo, hi;
  PropPartsBounds(*parts, &lo, &hi);
  const auto footprints = ObstacleFootprints(world, 0.45);
  ASSERT_EQ(footprints.size(), 1u);
  EXPECT_EQ(footprints[0].owner, "props[0]");
  EXPECT_NEAR(SignedArea(footprints[0].polygon), (hi.x() - lo.x()) * (hi.y() - lo.y()), 1e-9);
  // Hanging above the robot: no footprint.
  world.props[0].position.z() = 0.46 - lo.z();
  EXPECT_TRUE(ObstacleFootprints(world, 0.45).empty());
}

TEST(DistanceToObstacles, ExactOnASquare) {
  const std::vector<Footprint> square = {{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}, "square"}};
  EXPECT_EQ(DistanceToObstacles(square, {0.5, 0.5}), 0.0);                // inside
  EXPECT_NEAR(DistanceToObstacles(square, {1.0, 0.5}), 0.0, kTol);         // on the boundary
  EXPECT_NEAR(DistanceToObstacles(square, {2.0, 0.5}), 1.0, kTol);         // to an edge
  EXPECT_NEAR(DistanceToObstacles(square, {0.5, -0.3}), 0.3, kTol);
  EXPECT_NEAR(DistanceToObstacles(square, {2.0, 2.0}), std::sqrt(2.0), kTol);  // to a corner
  EXPECT_NEAR(DistanceToObstacles(square, {-0.3, 1.4}), 0.5, kTol);
  // Clockwise input gives the same answers.
  const std::vector<Footprint> clockwise = {{{{0, 0}, {0, 1}, {1, 1}, {1, 0}}, "square"}};
  EXPECT_NEAR(DistanceToObstacles(clockwise, {2.0, 2.0}), std::sqrt(2.0), kTol);
}

TEST(DistanceToObstacles, NoFootprintsIsInfinitelyFar) {
  EXPECT_EQ(DistanceToObstacles({}, {0, 0}), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace monofrontier::worlds
