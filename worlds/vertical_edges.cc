#include "worlds/vertical_edges.h"

#include <cmath>
#include <string>

#include "worlds/plan_geometry.h"
#include "worlds/polygon.h"
#include "worlds/props.h"

namespace monofrontier::worlds {
namespace {

void AddEdge(std::vector<VerticalEdge>* edges, EdgeKind kind, const Eigen::Vector2d& base,
             double z_bottom, double height, const std::string& owner) {
  VerticalEdge edge;
  edge.id = static_cast<int>(edges->size());
  edge.kind = kind;
  edge.base = base;
  edge.z_bottom = z_bottom;
  edge.height = height;
  edge.owner = owner;
  edges->push_back(std::move(edge));
}

std::string Indexed(const char* field, int index) {
  return std::string(field) + "[" + std::to_string(index) + "]";
}

}  // namespace

// ---------------------------------------------------------------------------
// Candidate edges.

std::vector<VerticalEdge> CandidateVerticalEdges(const World& world, double min_height) {
  constexpr double kFloorTolerance = 0.05;              // metres: "starts at the floor"
  constexpr double kStraightJoint = 0.5 * M_PI / 180;   // radians
  constexpr double kLeafOpen = M_PI / 180;              // radians
  std::vector<VerticalEdge> edges;

  for (size_t wi = 0; wi < world.walls.size(); ++wi) {
    const Wall& wall = world.walls[wi];
    if (wall.points.size() < 2 || wall.height < min_height) continue;
    const std::string owner = Indexed("walls", static_cast<int>(wi));
    const WallOutline outline = ComputeWallOutline(wall);
    const int n = static_cast<int>(wall.points.size());
    const int segments = wall.NumSegments();
    if (!wall.closed) {
      AddEdge(&edges, EdgeKind::kWallEnd, outline.left[0], 0.0, wall.height, owner);
      AddEdge(&edges, EdgeKind::kWallEnd, outline.right[0], 0.0, wall.height, owner);
    }
    for (int i = 0; i < n; ++i) {
      if (!wall.closed && (i == 0 || i == n - 1)) continue;
      const Eigen::Vector2d d1 = SegmentDirection(wall, (i - 1 + segments) % segments);
      const Eigen::Vector2d d2 = SegmentDirection(wall, i % segments);
      const double turn = std::atan2(Cross(d1, d2), d1.dot(d2));
      if (std::abs(turn) < kStraightJoint) continue;
      // Turning left, the left side is inside the bend.
      const bool left_turn = turn > 0;
      AddEdge(&edges, left_turn ? EdgeKind::kConcaveCorner : EdgeKind::kConvexCorner,
              outline.left[i], 0.0, wall.height, owner);
      AddEdge(&edges, left_turn ? EdgeKind::kConvexCorner : EdgeKind::kConcaveCorner,
              outline.right[i], 0.0, wall.height, owner);
    }
    if (!wall.closed) {
      AddEdge(&edges, EdgeKind::kWallEnd, outline.left[n - 1], 0.0, wall.height, owner);
      AddEdge(&edges, EdgeKind::kWallEnd, outline.right[n - 1], 0.0, wall.height, owner);
    }
  }

  for (size_t di = 0; di < world.doors.size(); ++di) {
    const Door& door = world.doors[di];
    const Wall& wall = world.walls[door.at.wall];
    const std::string owner = Indexed("doors", static_cast<int>(di));
    const PlanBox frame = SegmentBox(wall, door.at.segment);
    const double e = 0.5 * wall.thickness + (door.frame_width > 0 ? kCasingProtrusion : 0.0);
    if (door.height >= min_height) {
      for (double s : {door.at.offset - 0.5 * door.at.width, door.at.offset + 0.5 * door.at.width}) {
        AddEdge(&edges, EdgeKind::kDoorJamb, frame.Point(s, e), 0.0, door.height, owner);
        AddEdge(&edges, EdgeKind::kDoorJamb, frame.Point(s, -e), 0.0, door.height, owner);
      }
    }
    const PlanBox leaf = DoorLeafBox(world, static_cast<int>(di));
    if (std::abs(door.open) > kLeafOpen && leaf.z1 >= min_height) {
      AddEdge(&edges, EdgeKind::kDoorLeafEdge, leaf.Point(leaf.x1, leaf.y0), leaf.z0, leaf.z1, owner);
      AddEdge(&edges, EdgeKind::kDoorLeafEdge, leaf.Point(leaf.x1, leaf.y1), leaf.z0, leaf.z1, owner);
    }
  }

  for (size_t wi = 0; wi < world.windows.size(); ++wi) {
    const Window& window = world.windows[wi];
    const Wall& wall = world.walls[window.at.wall];
    const std::string owner = Indexed("windows", static_cast<int>(wi));
    const PlanBox frame = SegmentBox(wall, window.at.segment);
    const double e = 0.5 * wall.thickness + (window.frame_width > 0 ? kCasingProtrusion : 0.0);
    const double top = window.sill + window.height;
    if (top < min_height) continue;
    for (double s :
         {window.at.offset - 0.5 * window.at.width, window.at.offset + 0.5 * window.at.width}) {
      AddEdge(&edges, EdgeKind::kWindowFrame, frame.Point(s, e), window.sill, top, owner);
      AddEdge(&edges, EdgeKind::kWindowFrame, frame.Point(s, -e), window.sill, top, owner);
    }
  }

  for (size_t di = 0; di < world.desks.size(); ++di) {
    const Desk& desk = world.desks[di];
    const std::string owner = Indexed("desks", static_cast<int>(di));
    const std::vector<PlanBox> boxes = DeskBoxes(desk);
    const size_t supports = desk.style == Desk::Style::kLegs ? 4 : 2;  // legs / side panels
    for (size_t b = 1; b <= supports && b < boxes.size(); ++b) {
      const PlanBox& box = boxes[b];
      const double xs[4] = {box.x0, box.x1, box.x1, box.x0};
      const double ys[4] = {box.y0, box.y0, box.y1, box.y1};
      for (int c = 0; c < 4; ++c) {
        // A panel's outer corners continue up the top slab's corner.
        const bool outer = std::abs(std::abs(xs[c]) - 0.5 * desk.width) < 1e-9 &&
                           std::abs(std::abs(ys[c]) - 0.5 * desk.depth) < 1e-9;
        const double top = outer ? desk.height : box.z1;
        if (top < min_height) continue;
        AddEdge(&edges, EdgeKind::kDeskEdge, box.Point(xs[c], ys[c]), 0.0, top, owner);
      }
    }
  }

  for (size_t pi = 0; pi < world.props.size(); ++pi) {
    const Prop& prop = world.props[pi];
    auto parts = LoadPropParts(prop, static_cast<int>(pi));
    if (!parts.ok()) {
      std::fprintf(stderr, "warning: %s (no candidate edges for it)\n",
                   parts.error().message.c_str());
      continue;
    }
    Eigen::Vector3d lo, hi;
    PropPartsBounds(*parts, &lo, &hi);
    const double z_bottom = prop.position.z() + lo.z();
    const double z_top = prop.position.z() + hi.z();
    if (z_bottom > kFloorTolerance || z_top < min_height) continue;
    const std::string owner = Indexed("props", static_cast<int>(pi));
    const double xs[4] = {lo.x(), hi.x(), hi.x(), lo.x()};
    const double ys[4] = {lo.y(), lo.y(), hi.y(), hi.y()};
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d p = PropToWorld(prop, Eigen::Vector3d(xs[c], ys[c], 0.0));
      AddEdge(&edges, EdgeKind::kPropEdge, p.head<2>(), z_bottom, z_top, owner);
    }
  }
  return edges;
}

}  // namespace monofrontier::worlds
