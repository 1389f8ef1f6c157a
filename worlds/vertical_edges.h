#pragma once

// Candidate vertical edges of a world (DESIGN §4 step 4), at the corners of
// the plan geometry (plan_geometry.h, props.h) that the scene mesh and the
// plan image share, so that all three agree to the millimetre.
//
// Frames and units: world frame, z up, floor at z = 0, metres, radians.
// "Segment coordinates" of wall segment i: s = metres along the segment from
// SegmentStart (direction d), t = metres along SegmentLeftNormal (n).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/edge_kind.h"
#include "core/status.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

struct VerticalEdge {
  int id = 0;          // index in the returned list; stable for a world
  EdgeKind kind = EdgeKind::kConvexCorner;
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

}  // namespace monofrontier::worlds
