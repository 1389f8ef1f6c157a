#include "worlds/plan_image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "worlds/plan_geometry.h"
#include "worlds/polygon.h"
#include "worlds/props.h"

namespace monofrontier::worlds {
namespace {

using Eigen::Vector2d;

// Fixed-point fraction bits for sub-pixel drawing.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;

// BGR colours.
const cv::Scalar kBackground(255, 255, 255);
const cv::Scalar kFloorColor(228, 238, 242);
const cv::Scalar kGridColor(205, 205, 205);
const cv::Scalar kLabelColor(90, 90, 90);
const cv::Scalar kWallColor(45, 45, 45);
const cv::Scalar kDoorFrameColor(50, 80, 110);
const cv::Scalar kDoorLeafColor(30, 90, 165);
const cv::Scalar kWindowColor(235, 195, 110);
const cv::Scalar kDeskColor(40, 105, 160);
const cv::Scalar kPropColor(150, 150, 150);
const cv::Scalar kPropOutline(90, 90, 90);
const cv::Scalar kLightColor(0, 215, 255);
const cv::Scalar kStartColor(0, 0, 230);
const cv::Scalar kPoseColor(150, 70, 20);
const cv::Scalar kTextColor(30, 30, 30);

std::string Number(double value) {
  if (value == 0.0) value = 0.0;  // no "-0" labels
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

class Painter {
 public:
  Painter(cv::Mat* image, const PlanTransform& transform) : image_(image), t_(transform) {}

  cv::Point Fixed(const Vector2d& world) const {
    const Vector2d p = t_.PixelFromWorld(world) * kScale;
    return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
  }
  cv::Point Pixel(const Vector2d& world) const {
    const Vector2d p = t_.PixelFromWorld(world);
    return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
  }
  double Px(double metres) const { return metres * t_.pixels_per_metre; }
  int Thickness(double metres, int at_least) const {
    return std::max(at_least, static_cast<int>(std::lround(Px(metres))));
  }

  void Fill(const std::vector<Vector2d>& polygon, const cv::Scalar& color) {
    if (polygon.size() < 3) return;
    std::vector<cv::Point> points;
    for (const Vector2d& p : polygon) points.push_back(Fixed(p));
    const cv::Point* data = points.data();
    const int count = static_cast<int>(points.size());
    cv::fillPoly(*image_, &data, &count, 1, color, cv::LINE_AA, kShift);
  }
  void Outline(const std::vector<Vector2d>& polygon, const cv::Scalar& color, int thickness) {
    std::vector<cv::Point> points;
    for (const Vector2d& p : polygon) points.push_back(Fixed(p));
    cv::polylines(*image_, points, true, color, thickness, cv::LINE_AA, kShift);
  }
  void Line(const Vector2d& a, const Vector2d& b, const cv::Scalar& color, int thickness) {
    cv::line(*image_, Fixed(a), Fixed(b), color, thickness, cv::LINE_AA, kShift);
  }
  void Polyline(const std::vector<Vector2d>& line, const cv::Scalar& color, int thickness) {
    std::vector<cv::Point> points;
    for (const Vector2d& p : line) points.push_back(Fixed(p));
    cv::polylines(*image_, points, false, color, thickness, cv::LINE_AA, kShift);
  }
  void Arrow(const Vector2d& from, const Vector2d& to, const cv::Scalar& color, int thickness) {
    cv::arrowedLine(*image_, Fixed(from), Fixed(to), color, thickness, cv::LINE_AA, kShift, 0.35);
  }
  void Circle(const Vector2d& centre, double radius_m, const cv::Scalar& color, int thickness) {
    cv::circle(*image_, Fixed(centre), static_cast<int>(std::lround(Px(radius_m) * kScale)), color,
               thickness, cv::LINE_AA, kShift);
  }
  void Dot(const Vector2d& centre, int radius_px, const cv::Scalar& color) {
    cv::circle(*image_, Fixed(centre), static_cast<int>(radius_px * kScale), color, cv::FILLED,
               cv::LINE_AA, kShift);
  }
  void Text(const std::string& text, cv::Point origin, double scale, const cv::Scalar& color) {
    cv::putText(*image_, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
  }

 private:
  cv::Mat* image_;
  PlanTransform t_;
};

std::vector<Vector2d> BoxPolygon(const PlanBox& box) {
  const auto corners = box.Corners();
  return {corners.begin(), corners.end()};
}

void DrawPose(Painter* painter, const Pose2& pose, double length, const cv::Scalar& color,
              int thickness) {
  const Vector2d p(pose.x, pose.y);
  const Vector2d heading(std::cos(pose.yaw), std::sin(pose.yaw));
  painter->Arrow(p, p + heading * length, color, thickness);
}

}  // namespace

Status PlanImageOptions::Check() const {
  return OptionCheck("")
      .That(pixels_per_metre > 0 && std::isfinite(pixels_per_metre), pixels_per_metre_name, "> 0",
            pixels_per_metre)
      .AtLeast("margin_px", margin_px, 0);
}

Result<PlanLayout> ComputePlanLayout(const World& world, const PlanImageOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  Vector2d lo = Vector2d::Constant(std::numeric_limits<double>::infinity());
  Vector2d hi = -lo;
  const auto extend = [&](const Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const Vector2d& p : world.floor.polygon) extend(p);
  for (const Wall& wall : world.walls) {
    if (wall.points.size() < 2) continue;
    const WallOutline outline = ComputeWallOutline(wall);
    for (const Vector2d& p : outline.left) extend(p);
    for (const Vector2d& p : outline.right) extend(p);
  }
  if (!(lo.x() <= hi.x())) {
    return Error{"plan image: the world has no floor polygon and no walls"};
  }
  PlanLayout layout;
  layout.min = lo;
  layout.max = hi;
  layout.transform.pixels_per_metre = options.pixels_per_metre;
  layout.transform.min_x = lo.x();
  layout.transform.max_y = hi.y();
  layout.transform.margin_px = options.margin_px;
  const double cols = std::ceil((hi.x() - lo.x()) * options.pixels_per_metre - 1e-9) +
                      2.0 * options.margin_px + (options.draw_legend ? kPlanLegendWidthPx : 0);
  double rows = std::ceil((hi.y() - lo.y()) * options.pixels_per_metre - 1e-9) +
                2.0 * options.margin_px;
  if (options.draw_legend) rows = std::max(rows, static_cast<double>(kPlanLegendMinRows));
  if (cols > kPlanMaxSidePx || rows > kPlanMaxSidePx) {
    const std::string where = world.source_path.empty() ? "" : world.source_path + ": ";
    return Error{where + "plan image: " + Number(cols) + " x " + Number(rows) +
                 " pixels is too large (at most " + std::to_string(kPlanMaxSidePx) +
                 " per side): lower " + options.pixels_per_metre_name};
  }
  layout.cols = std::max(1, static_cast<int>(cols));
  layout.rows = std::max(1, static_cast<int>(rows));
  return layout;
}

Result<cv::Mat> RenderPlanImage(const World& world, const PlanImageOptions& options) {
  MF_ASSIGN_OR_RETURN(auto layout_or, ComputePlanLayout(world, options));
  const PlanLayout& layout = layout_or;
  const PlanTransform& t = layout.transform;
  const double ppm = options.pixels_per_metre;

  // Props first: a missing mesh fails before anything is drawn.
  std::vector<PlanBox> prop_boxes;
  for (size_t i = 0; i < world.props.size(); ++i) {
    const Prop& prop = world.props[i];
    MF_ASSIGN_OR_RETURN(auto parts, LoadPropParts(prop, static_cast<int>(i)));
    Eigen::Vector3d lo, hi;
    PropPartsBounds(parts, &lo, &hi);
    PlanBox box;
    box.origin = prop.position.head<2>();
    box.x_axis = {std::cos(prop.yaw), std::sin(prop.yaw)};
    box.x0 = lo.x(), box.x1 = hi.x(), box.y0 = lo.y(), box.y1 = hi.y();
    prop_boxes.push_back(box);
  }

  cv::Mat image(layout.rows, layout.cols, CV_8UC3, kBackground);
  Painter painter(&image, t);

  painter.Fill(world.floor.polygon, kFloorColor);

  // Grid and metre labels.
  if (options.draw_grid) {
    const Vector2d& lo = layout.min;
    const Vector2d& hi = layout.max;
    const int step = ppm >= 20 ? 1 : (ppm >= 5 ? 5 : 10);  // metres between labels
    for (double x = std::ceil(lo.x()); x <= hi.x() + 1e-9; x += 1.0) {
      painter.Line({x, lo.y()}, {x, hi.y()}, kGridColor, 1);
      if (static_cast<long>(std::lround(x)) % step == 0) {
        const cv::Point p = painter.Pixel({x, lo.y()});
        painter.Text(Number(x), {p.x - 4, p.y + 16}, 0.4, kLabelColor);
      }
    }
    for (double y = std::ceil(lo.y()); y <= hi.y() + 1e-9; y += 1.0) {
      painter.Line({lo.x(), y}, {hi.x(), y}, kGridColor, 1);
      if (static_cast<long>(std::lround(y)) % step == 0) {
        const cv::Point p = painter.Pixel({lo.x(), y});
        const std::string label = Number(y);
        painter.Text(label, {p.x - 10 - 7 * static_cast<int>(label.size()), p.y + 4}, 0.4,
                     kLabelColor);
      }
    }
  }

  // Walls: each segment's mitered quad, minus door and window openings.
  for (size_t wi = 0; wi < world.walls.size(); ++wi) {
    const Wall& wall = world.walls[wi];
    if (wall.points.size() < 2) continue;
    const WallOutline outline = ComputeWallOutline(wall);
    for (int s = 0; s < wall.NumSegments(); ++s) {
      const Vector2d p = SegmentStart(wall, s);
      const Vector2d d = (SegmentEnd(wall, s) - p).normalized();
      const auto quad = SegmentQuad(outline, wall, s);
      const std::vector<Vector2d> polygon(quad.begin(), quad.end());
      double from = -std::numeric_limits<double>::infinity();
      for (const WallOpening& o : SegmentOpenings(world, static_cast<int>(wi), s)) {
        painter.Fill(ClipPolygonToSlab(polygon, p, d, from, o.s0), kWallColor);
        from = std::max(from, o.s1);
      }
      painter.Fill(ClipPolygonToSlab(polygon, p, d, from, std::numeric_limits<double>::infinity()),
                   kWallColor);
    }
  }

  // Windows: two light-blue lines along the wall faces, and the casing jambs.
  for (size_t i = 0; i < world.windows.size(); ++i) {
    const Window& window = world.windows[i];
    const Wall& wall = world.walls[window.at.wall];
    const Vector2d p = SegmentStart(wall, window.at.segment);
    const Vector2d d = (SegmentEnd(wall, window.at.segment) - p).normalized();
    const Vector2d n = SegmentLeftNormal(wall, window.at.segment);
    const double s0 = window.at.offset - 0.5 * window.at.width;
    const double s1 = window.at.offset + 0.5 * window.at.width;
    const double h = 0.5 * wall.thickness;
    for (const double side : {0.6, -0.6}) {
      painter.Line(p + d * s0 + n * (side * h), p + d * s1 + n * (side * h), kWindowColor, 2);
    }
    const auto frame = WindowFrameBoxes(world, static_cast<int>(i));
    for (size_t b = 0; b < frame.size() && b < 2; ++b) painter.Fill(BoxPolygon(frame[b]), kWindowColor);
  }

  // Doors: casing jambs, leaf at its angle, swing arc.
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& door = world.doors[i];
    const auto frame = DoorFrameBoxes(world, static_cast<int>(i));
    for (size_t b = 0; b < frame.size() && b < 2; ++b) {
      painter.Fill(BoxPolygon(frame[b]), kDoorFrameColor);
    }
    const PlanBox leaf = DoorLeafBox(world, static_cast<int>(i));
    const double ym = 0.5 * (leaf.y0 + leaf.y1);
    painter.Line(leaf.Point(0, ym), leaf.Point(leaf.x1, ym), kDoorLeafColor,
                 painter.Thickness(door.leaf_thickness, 2));
    if (std::abs(door.open) > 1e-6) {
      // The free end's path from closed to open, about the hinge.
      const Wall& wall = world.walls[door.at.wall];
      const Vector2d d =
          (SegmentEnd(wall, door.at.segment) - SegmentStart(wall, door.at.segment)).normalized();
      const Vector2d closed_x = door.hinge == Door::Hinge::kStart ? d : Vector2d(-d);
      const double a_closed = std::atan2(closed_x.y(), closed_x.x());
      const double a_open = std::atan2(leaf.x_axis.y(), leaf.x_axis.x());
      double sweep = a_open - a_closed;
      while (sweep > M_PI) sweep -= 2 * M_PI;
      while (sweep < -M_PI) sweep += 2 * M_PI;
      std::vector<Vector2d> arc;
      constexpr int kSteps = 32;
      for (int k = 0; k <= kSteps; ++k) {
        const double a = a_closed + sweep * k / kSteps;
        arc.push_back(leaf.origin + leaf.x1 * Vector2d(std::cos(a), std::sin(a)));
      }
      painter.Polyline(arc, kDoorLeafColor, 1);
    }
  }

  // Desks: outlined top with legs (kLegs) or filled (kPanels).
  for (const Desk& desk : world.desks) {
    const std::vector<PlanBox> boxes = DeskBoxes(desk);
    if (desk.style == Desk::Style::kPanels) {
      painter.Fill(BoxPolygon(boxes[0]), kDeskColor);
    } else {
      painter.Outline(BoxPolygon(boxes[0]), kDeskColor, 2);
      for (size_t b = 1; b < boxes.size(); ++b) painter.Fill(BoxPolygon(boxes[b]), kDeskColor);
    }
  }

  for (const PlanBox& box : prop_boxes) {
    painter.Fill(BoxPolygon(box), kPropColor);
    painter.Outline(BoxPolygon(box), kPropOutline, 1);
  }

  for (const Light& light : world.lighting.lights) {
    if (light.type != Light::Type::kPoint) continue;
    painter.Dot(light.position.head<2>(), 4, kLightColor);
  }

  for (const auto& [name, pose] : world.poses) {
    DrawPose(&painter, pose, 0.3, kPoseColor, 1);
    const cv::Point p = painter.Pixel({pose.x, pose.y});
    painter.Text(name, {p.x + 5, p.y - 5}, 0.35, kPoseColor);
  }
  const double robot_radius = CameraMount{}.robot_radius;
  painter.Circle({world.start.x, world.start.y}, robot_radius, kStartColor, 1);
  DrawPose(&painter, world.start, 0.5, kStartColor, 2);

  // World name (top-left), scale bar and legend.
  const std::string title = world.name.empty() ? std::string("(unnamed world)") : world.name;
  painter.Text(title, {6, std::max(14, std::min(options.margin_px - 14, 24))}, 0.5, kTextColor);

  double bar_m = 0.5;
  for (const double candidate : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
    bar_m = candidate;
    if (candidate * ppm >= 60) break;
  }
  const int bar_px = static_cast<int>(std::lround(bar_m * ppm));
  cv::Point bar_origin;
  if (options.draw_legend) {
    const int x0 = layout.cols - kPlanLegendWidthPx + 10;
    const std::pair<const char*, cv::Scalar> entries[] = {
        {"floor", kFloorColor},          {"wall", kWallColor},
        {"door leaf + swing", kDoorLeafColor}, {"door frame", kDoorFrameColor},
        {"window", kWindowColor},        {"desk", kDeskColor},
        {"prop", kPropColor},            {"light", kLightColor},
        {"start pose", kStartColor},     {"named pose", kPoseColor},
    };
    int y = 24;
    painter.Text("legend", {x0, y}, 0.5, kTextColor);
    y += 12;
    for (const auto& [label, color] : entries) {
      cv::rectangle(image, cv::Rect(x0, y, 16, 12), color, cv::FILLED, cv::LINE_AA);
      cv::rectangle(image, cv::Rect(x0, y, 16, 12), kLabelColor, 1, cv::LINE_AA);
      painter.Text(label, {x0 + 24, y + 11}, 0.4, kTextColor);
      y += 20;
    }
    bar_origin = {x0, y + 24};
  } else {
    bar_origin = {std::max(6, layout.cols - bar_px - 10), std::max(14, options.margin_px / 2)};
  }
  const int legend_room = options.draw_legend ? kPlanLegendWidthPx - 20 : bar_px;
  if (bar_px <= legend_room) {
    cv::line(image, bar_origin, bar_origin + cv::Point(bar_px, 0), kTextColor, 2, cv::LINE_AA);
    cv::line(image, bar_origin + cv::Point(0, -4), bar_origin + cv::Point(0, 4), kTextColor, 1,
             cv::LINE_AA);
    cv::line(image, bar_origin + cv::Point(bar_px, -4), bar_origin + cv::Point(bar_px, 4),
             kTextColor, 1, cv::LINE_AA);
    painter.Text(Number(bar_m) + " m", bar_origin + cv::Point(0, -8), 0.4, kTextColor);
  }
  return image;
}

}  // namespace monofrontier::worlds
