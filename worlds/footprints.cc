#include "worlds/footprints.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "worlds/plan_geometry.h"
#include "worlds/polygon.h"
#include "worlds/props.h"

namespace monofrontier::worlds {
namespace {

using Eigen::Vector2d;

std::string Indexed(const char* field, size_t index) {
  return std::string(field) + "[" + std::to_string(index) + "]";
}

// Occupies some height in (0, max_height]: the closed z-range [z0, z1]
// meets it. A zero-height part blocks nothing.
bool Blocks(double z0, double z1, double max_height) {
  return z1 > 0.0 && z1 > z0 && z0 <= max_height;
}

void Add(std::vector<Footprint>* out, std::vector<Vector2d> polygon, const std::string& owner) {
  if (polygon.size() < 3 || std::abs(SignedArea(polygon)) < 1e-12) return;
  if (SignedArea(polygon) < 0) std::reverse(polygon.begin(), polygon.end());
  out->push_back({std::move(polygon), owner});
}

void AddBox(std::vector<Footprint>* out, const PlanBox& box, const std::string& owner) {
  if (box.x1 - box.x0 <= 0 || box.y1 - box.y0 <= 0) return;
  const auto corners = box.Corners();
  Add(out, {corners.begin(), corners.end()}, owner);
}

double PointSegmentDistance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

std::vector<Footprint> ObstacleFootprints(const World& world, double max_height) {
  std::vector<Footprint> out;
  constexpr double kInf = std::numeric_limits<double>::infinity();

  // Walls: each segment's mitered quad, cut at the openings that leave the
  // whole height (0, max_height] clear (doors); an opening with wall below
  // or above it inside that range (windows, low doors) stays blocked.
  for (size_t wi = 0; wi < world.walls.size(); ++wi) {
    const Wall& wall = world.walls[wi];
    if (wall.points.size() < 2 || !Blocks(0.0, wall.height, max_height)) continue;
    const std::string owner = Indexed("walls", wi);
    const WallOutline outline = ComputeWallOutline(wall);
    const double clear_top = std::min(max_height, wall.height);
    for (int s = 0; s < wall.NumSegments(); ++s) {
      const Vector2d p = SegmentStart(wall, s);
      const Vector2d d = (SegmentEnd(wall, s) - p).normalized();
      const auto quad = SegmentQuad(outline, wall, s);
      const std::vector<Vector2d> polygon(quad.begin(), quad.end());
      double from = -kInf;
      for (const WallOpening& o : SegmentOpenings(world, static_cast<int>(wi), s)) {
        if (!(o.z0 <= 0.0 && o.z1 >= clear_top) || o.s1 <= o.s0) continue;
        if (o.s0 > from) Add(&out, ClipPolygonToSlab(polygon, p, d, from, o.s0), owner);
        from = std::max(from, o.s1);
      }
      Add(&out, ClipPolygonToSlab(polygon, p, d, from, kInf), owner);
    }
  }

  for (size_t i = 0; i < world.doors.size(); ++i) {
    const PlanBox leaf = DoorLeafBox(world, static_cast<int>(i));
    if (Blocks(leaf.z0, leaf.z1, max_height)) AddBox(&out, leaf, Indexed("doors", i) + ".leaf");
    for (const PlanBox& box : DoorFrameBoxes(world, static_cast<int>(i))) {
      if (Blocks(box.z0, box.z1, max_height)) AddBox(&out, box, Indexed("doors", i) + ".frame");
    }
  }

  for (size_t i = 0; i < world.windows.size(); ++i) {
    for (const PlanBox& box : WindowFrameBoxes(world, static_cast<int>(i))) {
      if (Blocks(box.z0, box.z1, max_height)) AddBox(&out, box, Indexed("windows", i) + ".frame");
    }
  }

  for (size_t i = 0; i < world.desks.size(); ++i) {
    for (const PlanBox& box : DeskBoxes(world.desks[i])) {
      if (Blocks(box.z0, box.z1, max_height)) AddBox(&out, box, Indexed("desks", i));
    }
  }

  for (size_t i = 0; i < world.props.size(); ++i) {
    const Prop& prop = world.props[i];
    auto parts = LoadPropParts(prop, static_cast<int>(i));
    if (!parts.ok()) {
      std::fprintf(stderr, "warning: %s (the prop does not block)\n",
                   parts.error().message.c_str());
      continue;
    }
    Eigen::Vector3d lo, hi;
    PropPartsBounds(*parts, &lo, &hi);
    if (!Blocks(prop.position.z() + lo.z(), prop.position.z() + hi.z(), max_height)) continue;
    PlanBox box;
    box.origin = prop.position.head<2>();
    box.x_axis = {std::cos(prop.yaw), std::sin(prop.yaw)};
    box.x0 = lo.x(), box.x1 = hi.x(), box.y0 = lo.y(), box.y1 = hi.y();
    AddBox(&out, box, Indexed("props", i));
  }
  return out;
}

double DistanceToObstacles(const std::vector<Footprint>& footprints, const Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Footprint& f : footprints) {
    const auto& poly = f.polygon;
    if (poly.size() < 3) continue;
    if (PointInPolygon(p, poly)) return 0.0;
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      best = std::min(best, PointSegmentDistance(p, poly[j], poly[i]));
    }
  }
  return best;
}

}  // namespace monofrontier::worlds
