#pragma once

// Candidate vertical edges of a world (DESIGN §4 step 4), and the plan
// geometry that the scene mesh (scene_mesh.cc), the plan image
// (plan_image.cc) and this edge list share so that they agree to the
// millimetre: mitered wall outlines, opening spans, door leaf and casing
// boxes, desk parts and prop meshes.
//
// Frames and units: world frame, z up, floor at z = 0, metres, radians.
// "Segment coordinates" of wall segment i: s = metres along the segment from
// SegmentStart (direction d), t = metres along SegmentLeftNormal (n).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/status.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

// ---------------------------------------------------------------------------
// Candidate vertical edges.

struct VerticalEdge {
  int id = 0;          // index in the returned list; stable for a world
  std::string kind;    // "convex_corner", "concave_corner", "wall_end",
                       // "door_jamb", "door_leaf_edge", "window_frame",
                       // "desk_edge", "prop_edge"
  Eigen::Vector2d base{0, 0};  // metres, (x, y) of the edge on the floor plan
  double z_bottom = 0.0;       // metres, lower end of the edge
  double height = 0.0;         // metres, upper end of the edge (absolute z)
  std::string owner;           // "walls[0]", "doors[1]", "desks[0]", ...
};

// Every vertical edge of the geometry BuildSceneMesh() makes that spans
// [z_bottom, height] with height >= min_height, in a deterministic order:
// walls (per wall: start cap, joints in point order, end cap), doors,
// windows, desks, props. Edges that start at the floor have
// z_bottom <= 0.002 (door leaves keep a 2 mm floor gap); window-frame edges
// start at the sill (z_bottom = sill) and are listed when they reach
// min_height. Positions are those of the mesh corners (< 1 mm).
//  - wall joints: the left and right mitered offset points; the side the
//    polyline turns towards is the concave side. Straight joints (turn
//    < 0.5 degrees) have no edge.
//  - door_jamb: the casing's corners at the clear opening, both faces
//    (4 per door; at the wall faces when frame_width = 0).
//  - door_leaf_edge: the two corners of the leaf's free end, only when the
//    leaf is open by more than 1 degree (closed, it sits in the jambs).
//  - window_frame: the casing's corners at the clear opening, both faces.
//  - desk_edge: the 4 corners of every leg, or of both side panels.
//  - prop_edge: the 4 vertical corners of the prop's yawed bounding box when
//    it stands on the floor (z_min <= 0.05 m). Unreadable prop meshes are
//    skipped with a warning on stderr (BuildSceneMesh reports them).
std::vector<VerticalEdge> CandidateVerticalEdges(const World& world, double min_height);

// ---------------------------------------------------------------------------
// Shared plan geometry.

// Signed area of a polygon, positive when counter-clockwise.
double SignedArea(const std::vector<Eigen::Vector2d>& polygon);
// Even-odd point-in-polygon test (either orientation).
bool PointInPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon);
// Ear-clipping triangulation of a simple polygon (convex or concave, either
// orientation). Triangles index `polygon` and are counter-clockwise seen from
// +z. Degenerate (collinear) input yields fewer triangles, never a crash.
std::vector<std::array<int, 3>> TriangulatePolygon(const std::vector<Eigen::Vector2d>& polygon);

// The part of `polygon` (convex) where lo <= (p - origin).dot(axis) <= hi;
// lo and hi may be infinite (Sutherland-Hodgman).
std::vector<Eigen::Vector2d> ClipPolygonToSlab(const std::vector<Eigen::Vector2d>& polygon,
                                               const Eigen::Vector2d& origin,
                                               const Eigen::Vector2d& axis, double lo, double hi);

// Miters longer than kMaxMiterRatio * thickness / 2 (joints sharper than
// about 29 degrees) are clamped to that length along the bisector.
constexpr double kMaxMiterRatio = 4.0;
// How far door and window casings stand out of each wall face, metres.
constexpr double kCasingProtrusion = 0.01;
// Gap between a door leaf and its jambs, head and the floor, metres.
constexpr double kDoorLeafGap = 0.002;

// The two offset polylines of a wall, thickness/2 either side of the
// centreline, one point per wall point: left = side of SegmentLeftNormal.
// Interior joints (all joints of a closed wall) are mitered: the point is
// the intersection of the adjacent segments' offset lines (clamped, see
// kMaxMiterRatio). Open ends are square.
struct WallOutline {
  std::vector<Eigen::Vector2d> left;
  std::vector<Eigen::Vector2d> right;
};
WallOutline ComputeWallOutline(const Wall& wall);

// The plan quad of segment i: left[i], left[i+1], right[i+1], right[i].
std::array<Eigen::Vector2d, 4> SegmentQuad(const WallOutline& outline, const Wall& wall,
                                           int segment);

// A door or window opening in segment coordinates.
struct WallOpening {
  enum class Kind { kDoor, kWindow };
  Kind kind = Kind::kDoor;
  int index = 0;          // into World::doors or World::windows
  double s0 = 0, s1 = 0;  // metres, clear opening along the segment
  double z0 = 0, z1 = 0;  // metres, clear opening bottom and top
  double frame_width = 0; // metres, casing width around the opening
};
// Openings of one segment sorted by s0 (doors with z0 = 0, z1 = height;
// windows with z0 = sill, z1 = sill + height).
std::vector<WallOpening> SegmentOpenings(const World& world, int wall, int segment);

// An oriented box: plan frame (origin, unit x axis; y axis = x rotated by
// +90 degrees) and extents in it.
struct PlanBox {
  Eigen::Vector2d origin{0, 0};
  Eigen::Vector2d x_axis{1, 0};
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, z0 = 0, z1 = 0;

  Eigen::Vector2d YAxis() const { return {-x_axis.y(), x_axis.x()}; }
  Eigen::Vector2d Point(double x, double y) const { return origin + x * x_axis + y * YAxis(); }
  // Plan corners, counter-clockwise: (x0,y0), (x1,y0), (x1,y1), (x0,y1).
  std::array<Eigen::Vector2d, 4> Corners() const;
};

// Door leaf box (local x from the hinge to the free end, z from the 2 mm
// floor gap to height - 2 mm), at its open angle. See scene_mesh.h.
PlanBox DoorLeafBox(const World& world, int door);
// Casing boxes of a door (start jamb, end jamb, head) or window (start
// jamb, end jamb, head, sill); empty when frame_width <= 0. Heads and sills
// are clamped to the wall's height and the floor.
std::vector<PlanBox> DoorFrameBoxes(const World& world, int door);
std::vector<PlanBox> WindowFrameBoxes(const World& world, int window);
// Desk parts: the top slab first, then 4 legs (kLegs) or the two side
// panels and the back panel (kPanels).
std::vector<PlanBox> DeskBoxes(const Desk& desk);

// A prop mesh read through assimp, in the prop frame: z up (after the y-up
// to z-up turn when z_up = false) and scaled, before yaw and position.
struct PropPart {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;  // unit, same frame
  std::vector<Eigen::Vector2d> uvs;      // the file's UVs; empty if none
  std::vector<uint32_t> indices;         // triangles
  Eigen::Vector3f color{1, 1, 1};        // mean vertex colour if the mesh has
                                         // vertex colours, else its material's
                                         // base colour (glTF) or diffuse colour
};
// Loads props[index]; errors: "props[0].mesh: cannot load /abs/path:
// <assimp error>" and "props[0].mesh: /abs/path has no triangles".
Result<std::vector<PropPart>> LoadPropParts(const Prop& prop, int index);
// Bounding box of all parts' positions (in the parts' frame).
void PropPartsBounds(const std::vector<PropPart>& parts, Eigen::Vector3d* lo, Eigen::Vector3d* hi);
// Prop frame -> world: yaw about z, then position.
Eigen::Vector3d PropToWorld(const Prop& prop, const Eigen::Vector3d& p);

}  // namespace monofrontier::worlds
