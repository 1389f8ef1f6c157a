#include "worlds/scene_mesh.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "tests/test_util.h"
#include "worlds/plan_geometry.h"
#include "worlds/vertical_edges.h"

namespace monofrontier::worlds {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kTol = 1e-5;  // metres / square metres; float vertex storage

// A world with nothing in it: no floor polygon, no ceiling.
World EmptyWorld() {
  World world;
  world.name = "test";
  world.ceiling.enabled = false;
  return world;
}

Wall MakeWall(std::vector<Vector2d> points, double thickness = 0.1, double height = 2.5) {
  Wall wall;
  wall.points = std::move(points);
  wall.thickness = thickness;
  wall.height = height;
  wall.material = "paint";
  return wall;
}

Vector3d Position(const MeshVertex& v) { return {v.position[0], v.position[1], v.position[2]}; }
Vector3d Normal(const MeshVertex& v) { return {v.normal[0], v.normal[1], v.normal[2]}; }

struct Box3 {
  Vector3d lo = Vector3d::Constant(1e30), hi = Vector3d::Constant(-1e30);
};
Box3 Bounds(const MeshBatch& batch) {
  Box3 box;
  for (const MeshVertex& v : batch.vertices) {
    box.lo = box.lo.cwiseMin(Position(v));
    box.hi = box.hi.cwiseMax(Position(v));
  }
  return box;
}

void ExpectNear(const Vector3d& actual, const Vector3d& expected, double tol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol);
  EXPECT_NEAR(actual.y(), expected.y(), tol);
  EXPECT_NEAR(actual.z(), expected.z(), tol);
}

// Sum of triangle areas whose geometric normal (from the winding) is within
// ~1 degree of `direction`.
double AreaFacing(const MeshBatch& batch, const Vector3d& direction) {
  double area = 0.0;
  for (size_t i = 0; i + 2 < batch.indices.size(); i += 3) {
    const Vector3d a = Position(batch.vertices[batch.indices[i]]);
    const Vector3d b = Position(batch.vertices[batch.indices[i + 1]]);
    const Vector3d c = Position(batch.vertices[batch.indices[i + 2]]);
    const Vector3d cross = (b - a).cross(c - a);
    if (cross.norm() < 1e-12) continue;
    if (cross.normalized().dot(direction.normalized()) > 0.9998) area += 0.5 * cross.norm();
  }
  return area;
}

double TotalArea(const MeshBatch& batch) {
  double area = 0.0;
  for (size_t i = 0; i + 2 < batch.indices.size(); i += 3) {
    const Vector3d a = Position(batch.vertices[batch.indices[i]]);
    const Vector3d b = Position(batch.vertices[batch.indices[i + 1]]);
    const Vector3d c = Position(batch.vertices[batch.indices[i + 2]]);
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

const MeshBatch* FindBatch(const SceneMesh& mesh, ClassId class_id, int nth = 0) {
  for (const MeshBatch& batch : mesh.batches) {
    if (batch.class_id == class_id && nth-- == 0) return &batch;
  }
  return nullptr;
}

bool HasVertexNear(const SceneMesh& mesh, const Vector3d& p, double tol) {
  for (const MeshBatch& batch : mesh.batches) {
    for (const MeshVertex& v : batch.vertices) {
      if ((Position(v) - p).norm() < tol) return true;
    }
  }
  return false;
}

SceneMesh Build(const World& world) {
  auto mesh = BuildSceneMesh(world);
  EXPECT_TRUE(mesh.ok()) << (mesh.ok() ? "" : mesh.error().message);
  return mesh.ok() ? std::move(mesh).value() : SceneMesh{};
}

// A wall 4 m along x with a door in its middle.
World DoorWorld(double open, Door::Hinge hinge, Door::Swing swing, double frame_width = 0.05) {
  World world = EmptyWorld();
  world.walls.push_back(MakeWall({{0, 0}, {4, 0}}));
  Door door;
  door.at.wall = 0;
  door.at.segment = 0;
  door.at.offset = 2.0;
  door.at.width = 0.9;
  door.height = 2.0;
  door.open = open;
  door.hinge = hinge;
  door.swing = swing;
  door.leaf_thickness = 0.04;
  door.frame_width = frame_width;
  world.doors.push_back(door);
  return world;
}

// A 5 x 4 m room: closed rectangular wall, floor, ceiling, a door, a window
// and a desk of each style.
World RoomWorld() {
  World world = EmptyWorld();
  world.floor.polygon = {{0, 0}, {5, 0}, {5, 4}, {0, 4}};
  world.ceiling.enabled = true;
  Wall wall = MakeWall({{0, 0}, {5, 0}, {5, 4}, {0, 4}});
  wall.closed = true;
  world.walls.push_back(wall);
  world.walls.push_back(MakeWall({{2.5, 0.05}, {2.5, 1.5}}));
  Door door;
  door.at = {0, 1, 2.0, 0.9};
  door.open = M_PI / 3;
  world.doors.push_back(door);
  Window window;
  window.at = {0, 2, 2.0, 1.2};
  world.windows.push_back(window);
  Desk legs;
  legs.center = {1.2, 2.5};
  legs.yaw = 0.3;
  world.desks.push_back(legs);
  Desk panels;
  panels.center = {3.5, 2.5};
  panels.style = Desk::Style::kPanels;
  world.desks.push_back(panels);
  return world;
}

void WriteCubeObj(const std::string& obj_path, const std::string& mtl_name) {
  std::ofstream mtl(std::filesystem::path(obj_path).parent_path() / mtl_name);
  mtl << "newmtl red\nKd 0.2 0.4 0.6\n";
  std::ofstream obj(obj_path);
  obj << "mtllib " << mtl_name << "\nusemtl red\n";
  // Unit cube [0,1]^3, faces counter-clockwise seen from outside.
  obj << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";
  obj << "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
}

TEST(SceneMesh, StraightWallHasExactBoundsAndFaceAreas) {
  World world = EmptyWorld();
  world.walls.push_back(MakeWall({{0, 0}, {4, 0}}, 0.1, 2.5));
  const SceneMesh mesh = Build(world);
  ASSERT_EQ(mesh.batches.size(), 1u);
  const MeshBatch& wall = mesh.batches[0];
  EXPECT_EQ(wall.class_id, ClassId::kWall);
  EXPECT_EQ(wall.material, "paint");
  const Box3 box = Bounds(wall);
  ExpectNear(box.lo, {0, -0.05, 0}, kTol);
  ExpectNear(box.hi, {4, 0.05, 2.5}, kTol);
  EXPECT_NEAR(AreaFacing(wall, {0, 1, 0}), 10.0, kTol);
  EXPECT_NEAR(AreaFacing(wall, {0, -1, 0}), 10.0, kTol);
  EXPECT_NEAR(AreaFacing(wall, {0, 0, 1}), 0.4, kTol);
  EXPECT_NEAR(AreaFacing(wall, {1, 0, 0}), 0.25, kTol);
  EXPECT_NEAR(AreaFacing(wall, {-1, 0, 0}), 0.25, kTol);
  EXPECT_NEAR(TotalArea(wall), 20.9, kTol);
  // u runs along the wall in metres, v is the height.
  for (const MeshVertex& v : wall.vertices) {
    if (std::abs(v.normal[1]) > 0.99) {
      EXPECT_NEAR(v.uv[0], v.position[0], kTol);
      EXPECT_NEAR(v.uv[1], v.position[2], kTol);
    }
  }
}

TEST(SceneMesh, LWallCornersAreAtTheMiterPoints) {
  World world = EmptyWorld();
  world.walls.push_back(MakeWall({{0, 0}, {4, 0}, {4, 3}}, 0.1, 2.5));
  const SceneMesh mesh = Build(world);
  // Turning left at (4, 0): the outer corner is on the right side.
  EXPECT_TRUE(HasVertexNear(mesh, {4.05, -0.05, 0}, 1e-6));
  EXPECT_TRUE(HasVertexNear(mesh, {4.05, -0.05, 2.5}, 1e-6));
  EXPECT_TRUE(HasVertexNear(mesh, {3.95, 0.05, 0}, 1e-6));
  // Outer faces: 4.05 m and 3.05 m long; inner: 3.95 m and 2.95 m.
  const MeshBatch& wall = mesh.batches[0];
  EXPECT_NEAR(AreaFacing(wall, {0, -1, 0}), 4.05 * 2.5, kTol);
  EXPECT_NEAR(AreaFacing(wall, {1, 0, 0}), 3.05 * 2.5, kTol);
  EXPECT_NEAR(AreaFacing(wall, {0, 1, 0}), 3.95 * 2.5 + 0.25, kTol);  // + end cap
  EXPECT_NEAR(AreaFacing(wall, {0, 0, 1}), 0.1 * (4.0 + 3.0), kTol);
  const Box3 box = Bounds(wall);
  ExpectNear(box.lo, {0, -0.05, 0}, kTol);
  ExpectNear(box.hi, {4.05, 3, 2.5}, kTol);
}

TEST(SceneMesh, SharpJointMiterIsClamped) {
  World world = EmptyWorld();
  // 10 degree hairpin: the unclamped miter would be 0.05 / sin(5 deg) = 0.57 m.
  const double a = 10.0 * M_PI / 180.0;
  world.walls.push_back(MakeWall({{0, 0}, {4, 0}, {4 - 3 * std::cos(a), 3 * std::sin(a)}}));
  const WallOutline outline = ComputeWallOutline(world.walls[0]);
  EXPECT_NEAR((outline.right[1] - Vector2d(4, 0)).norm(), kMaxMiterRatio * 0.05, 1e-9);
  EXPECT_NEAR((outline.left[1] - Vector2d(4, 0)).norm(), kMaxMiterRatio * 0.05, 1e-9);
}

TEST(SceneMesh, ClosedWallJoinsLastPointToFirst) {
  World world = EmptyWorld();
  Wall wall = MakeWall({{0, 0}, {4, 0}, {4, 3}, {0, 3}});
  wall.closed = true;
  world.walls.push_back(wall);
  const SceneMesh mesh = Build(world);
  const MeshBatch& batch = mesh.batches[0];
  // No end caps: outside faces 4.1 and 3.1 m, inside 3.9 and 2.9 m.
  EXPECT_NEAR(AreaFacing(batch, {0, -1, 0}), (4.1 + 3.9) * 2.5, kTol);
  EXPECT_NEAR(AreaFacing(batch, {-1, 0, 0}), (3.1 + 2.9) * 2.5, kTol);
  EXPECT_NEAR(AreaFacing(batch, {0, 0, 1}), 4.1 * 3.1 - 3.9 * 2.9, kTol);
  EXPECT_TRUE(HasVertexNear(mesh, {-0.05, -0.05, 0}, 1e-6));
}

TEST(SceneMesh, DoorOpeningRemovesWidthTimesHeightFromBothFaces) {
  const SceneMesh mesh = Build(DoorWorld(0.0, Door::Hinge::kStart, Door::Swing::kLeft));
  const MeshBatch* wall = FindBatch(mesh, ClassId::kWall);
  ASSERT_NE(wall, nullptr);
  EXPECT_NEAR(AreaFacing(*wall, {0, 1, 0}), 10.0 - 0.9 * 2.0, kTol);
  EXPECT_NEAR(AreaFacing(*wall, {0, -1, 0}), 10.0 - 0.9 * 2.0, kTol);
  EXPECT_NEAR(AreaFacing(*wall, {0, 0, 1}), 0.4, kTol);
  // The casing covers the jambs and the head: no reveal faces in the wall.
  EXPECT_NEAR(AreaFacing(*wall, {1, 0, 0}), 0.25, kTol);
  EXPECT_NEAR(AreaFacing(*wall, {0, 0, -1}), 0.0, kTol);
  // Casing: 5 cm wide, 2 cm deeper than the wall, up to 2.05 m.
  const MeshBatch* frame = FindBatch(mesh, ClassId::kDoorFrame);
  ASSERT_NE(frame, nullptr);
  const Box3 box = Bounds(*frame);
  ExpectNear(box.lo, {1.5, -0.06, 0}, kTol);
  ExpectNear(box.hi, {2.5, 0.06, 2.05}, kTol);
  EXPECT_NEAR(AreaFacing(*frame, {0, 0, -1}), 0.9 * 0.12, kTol);  // head soffit
}

TEST(SceneMesh, DoorWithoutFrameHasRevealFaces) {
  const SceneMesh mesh = Build(DoorWorld(0.0, Door::Hinge::kStart, Door::Swing::kLeft, 0.0));
  EXPECT_EQ(FindBatch(mesh, ClassId::kDoorFrame), nullptr);
  const MeshBatch* wall = FindBatch(mesh, ClassId::kWall);
  ASSERT_NE(wall, nullptr);
  EXPECT_NEAR(AreaFacing(*wall, {0, 1, 0}), 8.2, kTol);
  EXPECT_NEAR(AreaFacing(*wall, {1, 0, 0}), 0.25 + 0.1 * 2.0, kTol);  // end cap + jamb
  EXPECT_NEAR(AreaFacing(*wall, {-1, 0, 0}), 0.25 + 0.1 * 2.0, kTol);
  EXPECT_NEAR(AreaFacing(*wall, {0, 0, -1}), 0.9 * 0.1, kTol);  // head soffit
}

// Open edges of a batch after welding vertices closer than 1e-6 m: edges used
// by other than exactly two triangles in opposite directions.
std::vector<std::pair<Vector3d, Vector3d>> OpenEdges(const MeshBatch& batch) {
  std::vector<Vector3d> unique;
  std::vector<int> weld(batch.vertices.size());
  for (size_t i = 0; i < batch.vertices.size(); ++i) {
    const Vector3d p = Position(batch.vertices[i]);
    int found = -1;
    for (size_t k = 0; k < unique.size() && found < 0; ++k) {
      if ((unique[k] - p).norm() < 1e-6) found = static_cast<int>(k);
    }
    if (found < 0) {
      found = static_cast<int>(unique.size());
      unique.push_back(p);
    }
    weld[i] = found;
  }
  std::map<std::pair<int, int>, int> directed;
  for (size_t i = 0; i < batch.indices.size(); i += 3) {
    for (int e = 0; e < 3; ++e) {
      const int a = weld[batch.indices[i + e]], b = weld[batch.indices[i + (e + 1) % 3]];
      ++directed[{a, b}];
    }
  }
  std::vector<std::pair<Vector3d, Vector3d>> open;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) {
      open.emplace_back(unique[edge.first], unique[edge.second]);
    }
  }
  return open;
}

TEST(SceneMesh, WallWithOpeningsIsClosedExceptItsBottom) {
  for (const bool closed : {false, true}) {
    World world = EmptyWorld();
    Wall wall = MakeWall({{0, 0}, {4, 0}, {4, 3}, {1, 3}});
    wall.closed = closed;
    world.walls.push_back(wall);
    Door door;
    door.at = {0, 0, 2.0, 0.9};
    door.frame_width = 0.0;
    world.doors.push_back(door);
    Window window;
    window.at = {0, 1, 1.5, 1.0};
    window.frame_width = 0.0;
    world.windows.push_back(window);
    window.at = {0, 2, 1.0, 0.8};  // ends 0.6 m from the segment's end
    world.windows.push_back(window);
    const SceneMesh mesh = Build(world);
    const MeshBatch* batch = FindBatch(mesh, ClassId::kWall);
    ASSERT_NE(batch, nullptr);
    for (const auto& [a, b] : OpenEdges(*batch)) {
      EXPECT_TRUE(std::abs(a.z()) < 1e-9 && std::abs(b.z()) < 1e-9)
          << "open edge (" << a.transpose() << ") - (" << b.transpose() << ")";
    }
  }
}

TEST(SceneMesh, FullHeightDoorCutsTheWallTop) {
  World world = DoorWorld(0.0, Door::Hinge::kStart, Door::Swing::kLeft, 0.0);
  world.doors[0].height = 2.5;
  const SceneMesh mesh = Build(world);
  const MeshBatch* wall = FindBatch(mesh, ClassId::kWall);
  ASSERT_NE(wall, nullptr);
  EXPECT_NEAR(AreaFacing(*wall, {0, 0, 1}), 0.1 * (4.0 - 0.9), kTol);
  EXPECT_NEAR(AreaFacing(*wall, {0, 1, 0}), 2.5 * (4.0 - 0.9), kTol);
}

TEST(SceneMesh, ClosedDoorLeafFillsTheOpeningMinusGaps) {
  const SceneMesh mesh = Build(DoorWorld(0.0, Door::Hinge::kStart, Door::Swing::kLeft));
  const MeshBatch* leaf = FindBatch(mesh, ClassId::kDoor);
  ASSERT_NE(leaf, nullptr);
  const Box3 box = Bounds(*leaf);
  const double g = kDoorLeafGap;
  ExpectNear(box.lo, {1.55 + g, -0.02, g}, kTol);
  ExpectNear(box.hi, {2.45 - g, 0.02, 2.0 - g}, kTol);
}

TEST(SceneMesh, DoorOpen90AboutStartHingeSwingsLeft) {
  const SceneMesh mesh = Build(DoorWorld(M_PI / 2, Door::Hinge::kStart, Door::Swing::kLeft));
  const MeshBatch* leaf = FindBatch(mesh, ClassId::kDoor);
  ASSERT_NE(leaf, nullptr);
  const double g = kDoorLeafGap, lt = 0.04, w = 0.9 - 2 * g;
  // Hinge on the leaf's left face at the start jamb (1.55 + g, 0.02).
  const Box3 box = Bounds(*leaf);
  ExpectNear(box.lo, {1.55 + g, 0.02, g}, kTol);
  ExpectNear(box.hi, {1.55 + g + lt, 0.02 + w, 2.0 - g}, kTol);
  // The free edge is the leaf's far end, on the +y (left) side.
  EXPECT_TRUE(HasVertexNear(mesh, {1.55 + g, 0.02 + w, g}, 1e-5));
  EXPECT_TRUE(HasVertexNear(mesh, {1.55 + g + lt, 0.02 + w, g}, 1e-5));
}

TEST(SceneMesh, DoorOpen90AboutEndHingeSwingsRight) {
  const SceneMesh mesh = Build(DoorWorld(M_PI / 2, Door::Hinge::kEnd, Door::Swing::kRight));
  const MeshBatch* leaf = FindBatch(mesh, ClassId::kDoor);
  ASSERT_NE(leaf, nullptr);
  const double g = kDoorLeafGap, lt = 0.04, w = 0.9 - 2 * g;
  const Box3 box = Bounds(*leaf);
  ExpectNear(box.lo, {2.45 - g - lt, -0.02 - w, g}, kTol);
  ExpectNear(box.hi, {2.45 - g, -0.02, 2.0 - g}, kTol);
}

TEST(SceneMesh, WindowOpeningKeepsTheWallBelowTheSill) {
  World world = EmptyWorld();
  world.floor.polygon = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  world.walls.push_back(MakeWall({{0, 0}, {4, 0}}));
  Window window;
  window.at = {0, 0, 2.0, 1.0};
  window.sill = 0.9;
  window.height = 1.2;
  window.frame_width = 0.0;
  window.backdrop_distance = 3.0;
  window.material = "outdoor";
  world.windows.push_back(window);
  const SceneMesh mesh = Build(world);
  const MeshBatch* wall = FindBatch(mesh, ClassId::kWall);
  ASSERT_NE(wall, nullptr);
  EXPECT_NEAR(AreaFacing(*wall, {0, 1, 0}), 10.0 - 1.2, kTol);
  EXPECT_NEAR(AreaFacing(*wall, {0, 0, 1}), 0.4 + 0.1 * 1.0, kTol);  // top + sill
  EXPECT_NEAR(AreaFacing(*wall, {0, 0, -1}), 0.1 * 1.0, kTol);       // head soffit
  // The inside is +y (left), so the backdrop is 3 m beyond the right face,
  // facing the wall.
  const MeshBatch* backdrop = FindBatch(mesh, ClassId::kWindow);
  ASSERT_NE(backdrop, nullptr);
  EXPECT_EQ(backdrop->material, "outdoor");
  // Half sizes: opening/2 + 1.1 * distance * opening / thickness.
  const Box3 box = Bounds(*backdrop);
  ExpectNear(box.lo, {2.0 - 0.5 - 33.0, -3.05, -0.5}, 1e-4);
  ExpectNear(box.hi, {2.0 + 0.5 + 33.0, -3.05, 1.5 + 0.6 + 39.6}, 1e-4);
  EXPECT_NEAR(AreaFacing(*backdrop, {0, 1, 0}), TotalArea(*backdrop), kTol);
}

TEST(SceneMesh, DeskLegsFootprint) {
  World world = EmptyWorld();
  Desk desk;
  desk.center = {1, 2};
  desk.width = 1.2;
  desk.depth = 0.6;
  desk.height = 0.75;
  desk.top_thickness = 0.03;
  world.desks.push_back(desk);
  const SceneMesh mesh = Build(world);
  const MeshBatch* batch = FindBatch(mesh, ClassId::kDesk);
  ASSERT_NE(batch, nullptr);
  const Box3 box = Bounds(*batch);
  ExpectNear(box.lo, {0.4, 1.7, 0}, kTol);
  ExpectNear(box.hi, {1.6, 2.3, 0.75}, kTol);
  // Everything at floor level belongs to a 5 cm leg inset 5 cm.
  int floor_vertices = 0;
  for (const MeshVertex& v : batch->vertices) {
    if (v.position[2] > 1e-6) continue;
    ++floor_vertices;
    const double x = v.position[0], y = v.position[1];
    const bool in_x = (x > 0.45 - kTol && x < 0.5 + kTol) || (x > 1.5 - kTol && x < 1.55 + kTol);
    const bool in_y = (y > 1.75 - kTol && y < 1.8 + kTol) || (y > 2.2 - kTol && y < 2.25 + kTol);
    EXPECT_TRUE(in_x && in_y) << x << " " << y;
  }
  EXPECT_EQ(floor_vertices, 4 * 8);  // 4 side faces x 2 floor corners per leg
  // Top slab: 1.2 x 0.6 up, and the legs' tops are hidden under it.
  EXPECT_NEAR(AreaFacing(*batch, {0, 0, 1}), 1.2 * 0.6 + 4 * 0.05 * 0.05, kTol);
}

TEST(SceneMesh, DeskPanelsFootprint) {
  World world = EmptyWorld();
  Desk desk;
  desk.center = {0, 0};
  desk.yaw = M_PI / 2;  // local x along world y
  desk.style = Desk::Style::kPanels;
  world.desks.push_back(desk);
  const SceneMesh mesh = Build(world);
  const MeshBatch* batch = FindBatch(mesh, ClassId::kDesk);
  ASSERT_NE(batch, nullptr);
  const Box3 box = Bounds(*batch);
  ExpectNear(box.lo, {-0.3, -0.6, 0}, kTol);
  ExpectNear(box.hi, {0.3, 0.6, 0.75}, kTol);
  for (const MeshVertex& v : batch->vertices) {
    const double x = v.position[0], y = v.position[1], z = v.position[2];
    if (z < 1e-6) {  // side panels: 3 cm thick at local x = +-0.6 (world y)
      EXPECT_TRUE(std::abs(std::abs(y) - 0.6) < kTol || std::abs(std::abs(y) - 0.57) < kTol) << y;
      EXPECT_LE(std::abs(x), 0.3 + kTol);
    }
    // Between the panels, nothing reaches below the back panel's 10 cm.
    if (std::abs(y) < 0.57 - kTol) {
      EXPECT_GT(z, 0.1 - kTol);
    }
  }
  // The back panel (local +y = world -x) spans the gap between the panels.
  EXPECT_TRUE(HasVertexNear(mesh, {-0.3, 0.57, 0.1}, kTol));
  EXPECT_TRUE(HasVertexNear(mesh, {-0.27, -0.57, 0.1}, kTol));
  EXPECT_TRUE(HasVertexNear(mesh, {-0.27, -0.57, 0.72}, kTol));
}

TEST(SceneMesh, InstancesAreUniqueNumberedAndNormalsAgreeWithWinding) {
  const SceneMesh mesh = Build(RoomWorld());
  const std::vector<std::string> names = {
      "floor",           "ceiling",       "walls[0]",          "walls[1]",
      "doors[0].leaf",   "doors[0].frame", "windows[0].frame", "windows[0].backdrop",
      "desks[0]",        "desks[1]"};
  ASSERT_EQ(mesh.instances.size(), names.size());
  for (size_t k = 0; k < mesh.instances.size(); ++k) {
    EXPECT_EQ(mesh.instances[k].id, k + 1);
    EXPECT_EQ(mesh.instances[k].name, names[k]);
  }
  EXPECT_EQ(mesh.instances[5].class_id, ClassId::kDoorFrame);
  EXPECT_EQ(mesh.instances[7].class_id, ClassId::kWindow);
  std::set<int> used;
  for (const MeshBatch& batch : mesh.batches) {
    ASSERT_GE(batch.instance_id, 1);
    ASSERT_LE(batch.instance_id, mesh.instances.size());
    EXPECT_EQ(mesh.instances[batch.instance_id - 1].class_id, batch.class_id);
    used.insert(batch.instance_id);
    ASSERT_EQ(batch.indices.size() % 3, 0u);
    for (const uint32_t i : batch.indices) ASSERT_LT(i, batch.vertices.size());
    for (const MeshVertex& v : batch.vertices) EXPECT_NEAR(Normal(v).norm(), 1.0, 1e-6);
    // Every built surface is flat: its winding normal is the vertex normal.
    for (size_t i = 0; i < batch.indices.size(); i += 3) {
      const MeshVertex& a = batch.vertices[batch.indices[i]];
      const Vector3d e1 = Position(batch.vertices[batch.indices[i + 1]]) - Position(a);
      const Vector3d e2 = Position(batch.vertices[batch.indices[i + 2]]) - Position(a);
      const Vector3d n = e1.cross(e2);
      ASSERT_GT(n.norm(), 1e-12);
      EXPECT_GT(n.normalized().dot(Normal(a)), 0.9999) << mesh.instances[batch.instance_id - 1].name;
    }
  }
  EXPECT_EQ(used.size(), names.size());
}

TEST(SceneMesh, ConcaveFloorTriangulatesToItsExactArea) {
  for (const bool clockwise : {false, true}) {
    World world = EmptyWorld();
    world.floor.polygon = {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}};
    if (clockwise) std::reverse(world.floor.polygon.begin(), world.floor.polygon.end());
    world.ceiling.enabled = true;
    world.ceiling.height = 2.4;
    const SceneMesh mesh = Build(world);
    const MeshBatch* floor = FindBatch(mesh, ClassId::kFloor);
    const MeshBatch* ceiling = FindBatch(mesh, ClassId::kCeiling);
    ASSERT_NE(floor, nullptr);
    ASSERT_NE(ceiling, nullptr);
    EXPECT_NEAR(AreaFacing(*floor, {0, 0, 1}), 12.0, 1e-9);
    EXPECT_NEAR(TotalArea(*floor), 12.0, 1e-9);
    EXPECT_NEAR(AreaFacing(*ceiling, {0, 0, -1}), 12.0, 1e-9);
    EXPECT_NEAR(Bounds(*ceiling).lo.z(), 2.4, kTol);
    for (const MeshVertex& v : floor->vertices) {
      EXPECT_FLOAT_EQ(v.uv[0], v.position[0]);
      EXPECT_FLOAT_EQ(v.uv[1], v.position[1]);
    }
  }
}

TEST(SceneMesh, DegenerateFloorPolygonGivesNoFloor) {
  World world = EmptyWorld();
  world.floor.polygon = {{0, 0}, {1, 0}, {2, 0}};  // collinear
  const SceneMesh mesh = Build(world);
  for (const MeshBatch& batch : mesh.batches) EXPECT_TRUE(batch.indices.empty());
}

TEST(SceneMesh, PropFromObjLandsAtPoseAndScale) {
  testing::TempDir dir;
  const std::string path = dir.File("cube.obj");
  WriteCubeObj(path, "cube.mtl");
  World world = EmptyWorld();
  Prop prop;
  prop.mesh_path = path;
  prop.position = {2, 1, 0};
  prop.yaw = M_PI / 2;
  prop.scale = {2, 1, 0.5};
  world.props.push_back(prop);
  const SceneMesh mesh = Build(world);
  const MeshBatch* batch = FindBatch(mesh, ClassId::kProp);
  ASSERT_NE(batch, nullptr);
  // Scaled: [0,2] x [0,1] x [0,0.5]; yaw 90: (x, y) -> (-y, x); then + (2, 1).
  const Box3 box = Bounds(*batch);
  ExpectNear(box.lo, {1, 1, 0}, kTol);
  ExpectNear(box.hi, {2, 3, 0.5}, kTol);
  EXPECT_EQ(batch->material, "");
  EXPECT_TRUE(batch->uv_in_metres);  // the file has no UVs
  EXPECT_NEAR(batch->base_color.x(), 0.2, 1e-6);
  EXPECT_NEAR(batch->base_color.y(), 0.4, 1e-6);
  EXPECT_NEAR(batch->base_color.z(), 0.6, 1e-6);
  EXPECT_EQ(batch->indices.size(), 36u);
  EXPECT_EQ(mesh.instances.back().name, "props[0]");
  EXPECT_NEAR(TotalArea(*batch), 2 * (2 * 1 + 2 * 0.5 + 1 * 0.5), kTol);

  // The same file read as y-up: (x, y, z)_file -> (x, -z, y).
  world.props[0].z_up = false;
  world.props[0].yaw = 0;
  world.props[0].scale = {1, 1, 1};
  world.props[0].material = "plastic";
  const SceneMesh turned = Build(world);
  const MeshBatch* b2 = FindBatch(turned, ClassId::kProp);
  ASSERT_NE(b2, nullptr);
  const Box3 box2 = Bounds(*b2);
  ExpectNear(box2.lo, {2, 0, 0}, kTol);
  ExpectNear(box2.hi, {3, 1, 1}, kTol);
  EXPECT_EQ(b2->material, "plastic");
  EXPECT_EQ(b2->base_color, Eigen::Vector3f(1, 1, 1));
}

TEST(SceneMesh, MissingPropFileIsAnErrorNamingIt) {
  testing::TempDir dir;
  World world = EmptyWorld();
  Prop prop;
  prop.mesh_path = dir.File("missing.obj");
  world.props.push_back(prop);
  const auto mesh = BuildSceneMesh(world);
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.error().message, "props[0].mesh: cannot load " + prop.mesh_path +
                                      ": Unable to open file \"" + prop.mesh_path + "\".");
}

TEST(SceneMesh, PropWithoutTrianglesIsAnError) {
  testing::TempDir dir;
  const std::string path = dir.File("points.obj");
  {
    std::ofstream obj(path);
    obj << "v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2\n";
  }
  World world = EmptyWorld();
  Prop prop;
  prop.mesh_path = path;
  world.props.push_back(prop);
  const auto mesh = BuildSceneMesh(world);
  ASSERT_FALSE(mesh.ok());
  // assimp may refuse the file itself or load it without faces.
  EXPECT_EQ(mesh.error().message.rfind("props[0].mesh: ", 0), 0u) << mesh.error().message;
  EXPECT_NE(mesh.error().message.find(path), std::string::npos);
}

// ---------------------------------------------------------------------------

TEST(VerticalEdges, LWallHasEndsAndBothCornerSides) {
  World world = EmptyWorld();
  world.walls.push_back(MakeWall({{0, 0}, {4, 0}, {4, 3}}));
  const auto edges = CandidateVerticalEdges(world, 0.3);
  ASSERT_EQ(edges.size(), 6u);
  const std::vector<std::string> kinds = {"wall_end",       "wall_end", "concave_corner",
                                          "convex_corner",  "wall_end", "wall_end"};
  for (size_t i = 0; i < edges.size(); ++i) {
    EXPECT_EQ(edges[i].id, static_cast<int>(i));
    EXPECT_EQ(EdgeKindName(edges[i].kind), kinds[i]);
    EXPECT_EQ(edges[i].owner, "walls[0]");
    EXPECT_DOUBLE_EQ(edges[i].height, 2.5);
    EXPECT_DOUBLE_EQ(edges[i].z_bottom, 0.0);
  }
  EXPECT_NEAR((edges[2].base - Vector2d(3.95, 0.05)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((edges[3].base - Vector2d(4.05, -0.05)).norm(), 0.0, 1e-9);
  // Too low for the requested height: nothing.
  EXPECT_TRUE(CandidateVerticalEdges(world, 3.0).empty());
}

TEST(VerticalEdges, StraightJointHasNoCorner) {
  World world = EmptyWorld();
  world.walls.push_back(MakeWall({{0, 0}, {2, 0}, {4, 0}}));
  EXPECT_EQ(CandidateVerticalEdges(world, 0.3).size(), 4u);
}

TEST(VerticalEdges, EveryEdgeIsAMeshCornerWithin1mm) {
  testing::TempDir dir;
  const std::string path = dir.File("cube.obj");
  WriteCubeObj(path, "cube.mtl");
  World world = RoomWorld();
  Prop prop;
  prop.mesh_path = path;
  prop.position = {4, 3, 0};
  prop.yaw = 0.4;
  world.props.push_back(prop);
  const SceneMesh mesh = Build(world);
  const auto edges = CandidateVerticalEdges(world, 0.3);
  std::map<std::string, int> count;
  for (const VerticalEdge& e : edges) {
    ++count[EdgeKindName(e.kind)];
    EXPECT_TRUE(HasVertexNear(mesh, {e.base.x(), e.base.y(), e.z_bottom}, 1e-3))
        << e.id << " " << EdgeKindName(e.kind) << " bottom";
    EXPECT_TRUE(HasVertexNear(mesh, {e.base.x(), e.base.y(), e.height}, 1e-3))
        << e.id << " " << EdgeKindName(e.kind) << " top";
    EXPECT_GE(e.height, 0.3);
  }
  EXPECT_EQ(count["convex_corner"], 4);
  EXPECT_EQ(count["concave_corner"], 4);
  EXPECT_EQ(count["wall_end"], 4);  // walls[1]
  EXPECT_EQ(count["door_jamb"], 4);
  EXPECT_EQ(count["door_leaf_edge"], 2);
  EXPECT_EQ(count["window_frame"], 4);
  EXPECT_EQ(count["desk_edge"], 16 + 8);
  EXPECT_EQ(count["prop_edge"], 4);
  for (const VerticalEdge& e : edges) {
    if (e.kind == EdgeKind::kWindowFrame) {
      EXPECT_DOUBLE_EQ(e.z_bottom, 0.9);
    }
  }
}

TEST(VerticalEdges, ClosedDoorHasNoLeafEdges) {
  const auto edges =
      CandidateVerticalEdges(DoorWorld(0.0, Door::Hinge::kStart, Door::Swing::kLeft), 0.3);
  for (const VerticalEdge& e : edges) EXPECT_NE(e.kind, EdgeKind::kDoorLeafEdge);
  int jambs = 0;
  for (const VerticalEdge& e : edges) {
    if (e.kind != EdgeKind::kDoorJamb) continue;
    ++jambs;
    EXPECT_NEAR(std::abs(e.base.y()), 0.06, 1e-12);
    EXPECT_TRUE(std::abs(e.base.x() - 1.55) < 1e-12 || std::abs(e.base.x() - 2.45) < 1e-12);
  }
  EXPECT_EQ(jambs, 4);
}

}  // namespace
}  // namespace monofrontier::worlds
