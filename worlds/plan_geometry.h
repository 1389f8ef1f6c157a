#pragma once

// The plan geometry that the scene mesh (scene_mesh.cc), the plan image
// (plan_image.cc) and the candidate edges (vertical_edges.cc) share so that
// they agree to the millimetre: mitered wall outlines, opening spans, door
// leaf and casing boxes, desk parts.
//
// Frames and units: world frame, z up, floor at z = 0, metres, radians.
// "Segment coordinates" of wall segment i: s = metres along the segment from
// SegmentStart (direction d), t = metres along SegmentLeftNormal (n).

#include <array>
#include <vector>

#include <Eigen/Core>

#include "worlds/world.h"

namespace monofrontier::worlds {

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

// Unit direction d of wall segment i (SegmentStart to SegmentEnd).
Eigen::Vector2d SegmentDirection(const Wall& wall, int segment);
// The segment frame as a box: origin at SegmentStart, x along the segment,
// zero extents.
PlanBox SegmentBox(const Wall& wall, int segment);

}  // namespace monofrontier::worlds
