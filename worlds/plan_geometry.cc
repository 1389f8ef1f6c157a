#include "worlds/plan_geometry.h"

#include <algorithm>
#include <cmath>

namespace monofrontier::worlds {
namespace {

Eigen::Vector2d Rotate(const Eigen::Vector2d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace

Eigen::Vector2d SegmentDirection(const Wall& wall, int segment) {
  return (SegmentEnd(wall, segment) - SegmentStart(wall, segment)).normalized();
}

PlanBox SegmentBox(const Wall& wall, int segment) {
  PlanBox box;
  box.origin = SegmentStart(wall, segment);
  box.x_axis = SegmentDirection(wall, segment);
  return box;
}

// ---------------------------------------------------------------------------
// Walls and openings.

WallOutline ComputeWallOutline(const Wall& wall) {
  WallOutline outline;
  const int n = static_cast<int>(wall.points.size());
  const double h = 0.5 * wall.thickness;
  outline.left.resize(n);
  outline.right.resize(n);
  const int segments = wall.NumSegments();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = wall.points[i];
    const bool has_prev = wall.closed || i > 0;
    const bool has_next = wall.closed || i < n - 1;
    Eigen::Vector2d offset;
    if (!has_prev || !has_next) {
      const int segment = has_next ? i : i - 1;
      offset = SegmentLeftNormal(wall, segment) * h;
    } else {
      const int prev = (i - 1 + segments) % segments;
      const int next = i % segments;
      const Eigen::Vector2d n1 = SegmentLeftNormal(wall, prev);
      const Eigen::Vector2d n2 = SegmentLeftNormal(wall, next);
      Eigen::Vector2d bisector = n1 + n2;
      double ratio = kMaxMiterRatio;
      if (bisector.norm() < 1e-9) {
        bisector = n1;  // the wall folds back on itself
      } else {
        bisector.normalize();
        const double cos_half = bisector.dot(n1);
        if (cos_half > 1.0 / kMaxMiterRatio) ratio = 1.0 / cos_half;
      }
      offset = bisector * h * ratio;
    }
    outline.left[i] = p + offset;
    outline.right[i] = p - offset;
  }
  return outline;
}

std::array<Eigen::Vector2d, 4> SegmentQuad(const WallOutline& outline, const Wall& wall,
                                           int segment) {
  const size_t a = static_cast<size_t>(segment);
  const size_t b = (a + 1) % wall.points.size();
  return {outline.left[a], outline.left[b], outline.right[b], outline.right[a]};
}

std::vector<WallOpening> SegmentOpenings(const World& world, int wall, int segment) {
  std::vector<WallOpening> openings;
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& door = world.doors[i];
    if (door.at.wall != wall || door.at.segment != segment) continue;
    WallOpening o;
    o.kind = WallOpening::Kind::kDoor;
    o.index = static_cast<int>(i);
    o.s0 = door.at.offset - 0.5 * door.at.width;
    o.s1 = door.at.offset + 0.5 * door.at.width;
    o.z0 = 0.0;
    o.z1 = door.height;
    o.frame_width = door.frame_width;
    openings.push_back(o);
  }
  for (size_t i = 0; i < world.windows.size(); ++i) {
    const Window& window = world.windows[i];
    if (window.at.wall != wall || window.at.segment != segment) continue;
    WallOpening o;
    o.kind = WallOpening::Kind::kWindow;
    o.index = static_cast<int>(i);
    o.s0 = window.at.offset - 0.5 * window.at.width;
    o.s1 = window.at.offset + 0.5 * window.at.width;
    o.z0 = window.sill;
    o.z1 = window.sill + window.height;
    o.frame_width = window.frame_width;
    openings.push_back(o);
  }
  std::stable_sort(openings.begin(), openings.end(),
                   [](const WallOpening& a, const WallOpening& b) { return a.s0 < b.s0; });
  return openings;
}

std::array<Eigen::Vector2d, 4> PlanBox::Corners() const {
  return {Point(x0, y0), Point(x1, y0), Point(x1, y1), Point(x0, y1)};
}

PlanBox DoorLeafBox(const World& world, int index) {
  const Door& door = world.doors[index];
  const Wall& wall = world.walls[door.at.wall];
  const int segment = door.at.segment;
  const Eigen::Vector2d p = SegmentStart(wall, segment);
  const Eigen::Vector2d d = SegmentDirection(wall, segment);
  const Eigen::Vector2d n = SegmentLeftNormal(wall, segment);
  const double g = kDoorLeafGap;
  const double s0 = door.at.offset - 0.5 * door.at.width;
  const double s1 = door.at.offset + 0.5 * door.at.width;
  const bool start = door.hinge == Door::Hinge::kStart;
  const double swing = door.swing == Door::Swing::kLeft ? 1.0 : -1.0;
  // In the leaf frame (x from the hinge to the free end, y = x + 90 deg) the
  // swing side is +y when sy > 0; positive rotation turns x towards +y.
  const double sy = swing * (start ? 1.0 : -1.0);
  const double lt = door.leaf_thickness;
  PlanBox box;
  // The hinge axis runs along the leaf's swing-side face at the hinge jamb.
  box.origin = p + d * (start ? s0 + g : s1 - g) + n * (swing * 0.5 * lt);
  box.x_axis = Rotate(start ? d : Eigen::Vector2d(-d), sy * door.open);
  box.x0 = 0.0;
  box.x1 = door.at.width - 2.0 * g;
  box.y0 = sy > 0 ? -lt : 0.0;
  box.y1 = sy > 0 ? 0.0 : lt;
  box.z0 = g;
  box.z1 = door.height - g;
  return box;
}

namespace {

std::vector<PlanBox> CasingBoxes(const Wall& wall, int segment, double s0, double s1, double z0,
                                 double z1, double fw) {
  std::vector<PlanBox> boxes;
  if (fw <= 0) return boxes;
  const double e = 0.5 * wall.thickness + kCasingProtrusion;
  const double bottom = std::max(0.0, z0 > 0 ? z0 - fw : 0.0);
  const double top = std::min(wall.height, z1 + fw);
  PlanBox base = SegmentBox(wall, segment);
  base.y0 = -e;
  base.y1 = e;
  PlanBox jamb = base;
  jamb.z0 = bottom;
  jamb.z1 = top;
  jamb.x0 = s0 - fw;
  jamb.x1 = s0;
  boxes.push_back(jamb);
  jamb.x0 = s1;
  jamb.x1 = s1 + fw;
  boxes.push_back(jamb);
  if (z1 < top) {
    PlanBox head = base;
    head.x0 = s0;
    head.x1 = s1;
    head.z0 = z1;
    head.z1 = top;
    boxes.push_back(head);
  }
  if (z0 > bottom) {
    PlanBox sill = base;
    sill.x0 = s0;
    sill.x1 = s1;
    sill.z0 = bottom;
    sill.z1 = z0;
    boxes.push_back(sill);
  }
  return boxes;
}

}  // namespace

std::vector<PlanBox> DoorFrameBoxes(const World& world, int index) {
  const Door& door = world.doors[index];
  return CasingBoxes(world.walls[door.at.wall], door.at.segment,
                     door.at.offset - 0.5 * door.at.width, door.at.offset + 0.5 * door.at.width,
                     0.0, door.height, door.frame_width);
}

std::vector<PlanBox> WindowFrameBoxes(const World& world, int index) {
  const Window& window = world.windows[index];
  return CasingBoxes(world.walls[window.at.wall], window.at.segment,
                     window.at.offset - 0.5 * window.at.width,
                     window.at.offset + 0.5 * window.at.width, window.sill,
                     window.sill + window.height, window.frame_width);
}

std::vector<PlanBox> DeskBoxes(const Desk& desk) {
  constexpr double kLeg = 0.05;
  constexpr double kLegInset = 0.05;
  constexpr double kPanel = 0.03;
  constexpr double kBackPanelLift = 0.1;
  const double w = 0.5 * desk.width, d = 0.5 * desk.depth;
  const double under = desk.height - desk.top_thickness;
  PlanBox base;
  base.origin = desk.center;
  base.x_axis = {std::cos(desk.yaw), std::sin(desk.yaw)};
  std::vector<PlanBox> boxes;
  PlanBox top = base;
  top.x0 = -w, top.x1 = w, top.y0 = -d, top.y1 = d, top.z0 = under, top.z1 = desk.height;
  boxes.push_back(top);
  if (desk.style == Desk::Style::kLegs) {
    const double signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& s : signs) {
      PlanBox leg = base;
      const double xa = s[0] * (w - kLegInset), xb = s[0] * (w - kLegInset - kLeg);
      const double ya = s[1] * (d - kLegInset), yb = s[1] * (d - kLegInset - kLeg);
      leg.x0 = std::min(xa, xb), leg.x1 = std::max(xa, xb);
      leg.y0 = std::min(ya, yb), leg.y1 = std::max(ya, yb);
      leg.z0 = 0.0, leg.z1 = under;
      boxes.push_back(leg);
    }
  } else {
    PlanBox panel = base;
    panel.y0 = -d, panel.y1 = d, panel.z0 = 0.0, panel.z1 = under;
    panel.x0 = -w, panel.x1 = -w + kPanel;
    boxes.push_back(panel);
    panel.x0 = w - kPanel, panel.x1 = w;
    boxes.push_back(panel);
    PlanBox back = base;
    back.x0 = -w + kPanel, back.x1 = w - kPanel;
    back.y0 = d - kPanel, back.y1 = d;
    back.z0 = kBackPanelLift, back.z1 = under;
    boxes.push_back(back);
  }
  return boxes;
}

}  // namespace monofrontier::worlds
