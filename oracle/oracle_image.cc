#include "oracle/oracle_image.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include <opencv2/imgproc.hpp>

namespace monofrontier::oracle {
namespace {

using Eigen::Vector2d;

// BGR colours.
const cv::Scalar kOccupiedTint(60, 60, 200);
const cv::Scalar kKnownTint(235, 170, 90);
const cv::Scalar kBlockedTint(140, 140, 140);
const cv::Scalar kFrontierColor(255, 0, 255);
const cv::Scalar kTrajectoryColor(170, 60, 0);
const cv::Scalar kFovColor(0, 140, 255);
const cv::Scalar kEdgeFrontier(0, 190, 0);
const cv::Scalar kEdgeNonFrontier(30, 75, 150);
const cv::Scalar kEdgeHidden(170, 170, 170);
const cv::Scalar kTextColor(30, 30, 30);
const cv::Scalar kOutline(40, 40, 40);

constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;

cv::Point Fixed(const worlds::PlanTransform& t, const Vector2d& world) {
  const Vector2d p = t.PixelFromWorld(world) * kScale;
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

void Blend(cv::Vec3b* pixel, const cv::Scalar& color, double alpha) {
  for (int k = 0; k < 3; ++k) {
    (*pixel)[k] = cv::saturate_cast<uint8_t>((1 - alpha) * (*pixel)[k] + alpha * color[k]);
  }
}

}  // namespace

Result<cv::Mat> RenderOracleImage(const worlds::World& world, const Oracle& oracle,
                                  const std::vector<Pose2>& trajectory_so_far,
                                  const FrameTruth& frame,
                                  const worlds::PlanImageOptions& options) {
  MF_ASSIGN_OR_RETURN(auto layout_or, worlds::ComputePlanLayout(world, options));
  MF_ASSIGN_OR_RETURN(auto plan_or, worlds::RenderPlanImage(world, options));
  cv::Mat image = std::move(plan_or);
  const worlds::PlanTransform& t = layout_or.transform;
  const double ppm = t.pixels_per_metre;
  const int plan_cols = layout_or.cols - (options.draw_legend ? worlds::kPlanLegendWidthPx : 0);

  // Cell tints, per pixel of the plan area.
  const cv::Mat& occupancy = oracle.occupancy();
  const cv::Mat& traversable = oracle.traversable();
  const cv::Mat& known = oracle.known();
  for (int r = 0; r < image.rows; ++r) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(r);
    for (int c = 0; c < plan_cols; ++c) {
      const Eigen::Vector2i cell = oracle.CellOf(t.WorldFromPixel(Vector2d(c, r)));
      if (!oracle.InGrid(cell.x(), cell.y())) continue;
      const uint8_t occ = occupancy.at<uint8_t>(cell.y(), cell.x());
      if (occ == 255) {
        Blend(&row[c], kOccupiedTint, 0.45);
      } else if (occ == 0) {
        if (traversable.at<uint8_t>(cell.y(), cell.x()) == 0) Blend(&row[c], kBlockedTint, 0.25);
        if (known.at<uint8_t>(cell.y(), cell.x()) != 0) Blend(&row[c], kKnownTint, 0.45);
      }
    }
  }

  // Frontier cells, at least 4 pixels wide so they read at any scale.
  const cv::Mat frontier = oracle.FrontierMask();
  const double half = std::max(0.5 * oracle.cell_m() * ppm, 2.0);
  for (int r = 0; r < frontier.rows; ++r) {
    const uint8_t* f = frontier.ptr<uint8_t>(r);
    for (int c = 0; c < frontier.cols; ++c) {
      if (f[c] == 0) continue;
      const Vector2d p = t.PixelFromWorld(oracle.CellCenter(c, r));
      cv::rectangle(image, cv::Point(static_cast<int>(std::lround(p.x() - half)),
                                     static_cast<int>(std::lround(p.y() - half))),
                    cv::Point(static_cast<int>(std::lround(p.x() + half)) - 1,
                              static_cast<int>(std::lround(p.y() + half)) - 1),
                    kFrontierColor, cv::FILLED);
    }
  }

  // Trajectory, robot and field of view.
  if (!trajectory_so_far.empty()) {
    std::vector<cv::Point> line;
    for (const Pose2& pose : trajectory_so_far) line.push_back(Fixed(t, {pose.x, pose.y}));
    cv::polylines(image, line, false, kTrajectoryColor, 2, cv::LINE_AA, kShift);
    const Pose2& pose = trajectory_so_far.back();
    const Vector2d camera = WorldFromCamera(pose, oracle.mount()).translation().head<2>();
    const double range = oracle.options().range_m;
    std::vector<cv::Point> wedge = {Fixed(t, camera)};
    constexpr int kArcSteps = 48;
    const double a0 = pose.yaw - oracle.fov_right(), a1 = pose.yaw + oracle.fov_left();
    for (int k = 0; k <= kArcSteps; ++k) {
      const double a = a0 + (a1 - a0) * k / kArcSteps;
      wedge.push_back(Fixed(t, camera + range * Vector2d(std::cos(a), std::sin(a))));
    }
    cv::polylines(image, wedge, true, kFovColor, 2, cv::LINE_AA, kShift);
    const Vector2d base(pose.x, pose.y);
    const Vector2d heading(std::cos(pose.yaw), std::sin(pose.yaw));
    cv::circle(image, Fixed(t, base),
               static_cast<int>(std::lround(oracle.options().robot_radius_m * ppm * kScale)),
               kTrajectoryColor, 2, cv::LINE_AA, kShift);
    cv::arrowedLine(image, Fixed(t, base), Fixed(t, base + 0.4 * heading), kTrajectoryColor, 2,
                    cv::LINE_AA, kShift, 0.35);
  }

  // Candidate edges: hidden ones first, the visible ones on top.
  std::set<int> visible;
  for (const EdgeTruth& e : frame.visible_edges) visible.insert(e.id);
  const auto dot = [&](const Vector2d& p, const cv::Scalar& color) {
    cv::circle(image, Fixed(t, p), static_cast<int>(4.5 * kScale), color, cv::FILLED, cv::LINE_AA,
               kShift);
    cv::circle(image, Fixed(t, p), static_cast<int>(4.5 * kScale), kOutline, 1, cv::LINE_AA,
               kShift);
  };
  for (const worlds::VerticalEdge& edge : oracle.candidate_edges()) {
    if (visible.count(edge.id) == 0) dot(edge.base, kEdgeHidden);
  }
  int frontier_edges = 0;
  for (const EdgeTruth& e : frame.visible_edges) {
    dot(e.base, e.frontier ? kEdgeFrontier : kEdgeNonFrontier);
    frontier_edges += e.frontier ? 1 : 0;
  }

  // Frame summary: in the legend column below the oracle entries, else
  // under the world name.
  const std::vector<std::string> caption = {
      "frame " + std::to_string(frame.frame),
      std::to_string(frame.visible_edges.size()) + " visible edges, " +
          std::to_string(frontier_edges) + " frontier",
      std::to_string(frame.frontier_cells) + " frontier cells",
      std::to_string(frame.known_cells) + " known cells"};
  if (options.draw_legend) {
    struct Entry {
      const char* label;
      cv::Scalar color;
      bool round;
    };
    const Entry entries[] = {
        {"occupied (robot height)", kOccupiedTint, false},
        {"known free space", kKnownTint, false},
        {"free, robot cannot fit", kBlockedTint, false},
        {"frontier cells", kFrontierColor, false},
        {"trajectory, robot", kTrajectoryColor, false},
        {"camera field of view", kFovColor, false},
        {"edge: frontier", kEdgeFrontier, true},
        {"edge: not frontier", kEdgeNonFrontier, true},
        {"edge: not visible", kEdgeHidden, true},
    };
    const int y0 = 300;  // below the plan's legend and scale bar
    const int needed = y0 + 20 + 20 * static_cast<int>(std::size(entries)) +
                       18 * static_cast<int>(caption.size()) + 20;
    if (image.rows < needed) {
      cv::copyMakeBorder(image, image, 0, needed - image.rows, 0, 0, cv::BORDER_CONSTANT,
                         cv::Scalar(255, 255, 255));
    }
    const int x0 = image.cols - worlds::kPlanLegendWidthPx + 10;
    int y = y0;
    cv::putText(image, "oracle", {x0, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kTextColor, 1, cv::LINE_AA);
    y += 12;
    for (const Entry& entry : entries) {
      if (entry.round) {
        cv::circle(image, {x0 + 8, y + 6}, 5, entry.color, cv::FILLED, cv::LINE_AA);
        cv::circle(image, {x0 + 8, y + 6}, 5, kOutline, 1, cv::LINE_AA);
      } else {
        cv::rectangle(image, cv::Rect(x0, y, 16, 12), entry.color, cv::FILLED, cv::LINE_AA);
        cv::rectangle(image, cv::Rect(x0, y, 16, 12), kOutline, 1, cv::LINE_AA);
      }
      cv::putText(image, entry.label, {x0 + 24, y + 11}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  kTextColor, 1, cv::LINE_AA);
      y += 20;
    }
    y += 10;
    for (const std::string& line : caption) {
      cv::putText(image, line, {x0, y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kTextColor, 1, cv::LINE_AA);
      y += 18;
    }
  } else {
    int y = std::max(14, std::min(options.margin_px - 14, 24)) + 16;
    std::string line = caption[0];
    for (size_t i = 1; i < caption.size(); ++i) line += ", " + caption[i];
    cv::putText(image, line, {6, y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kTextColor, 1, cv::LINE_AA);
  }
  return image;
}

}  // namespace monofrontier::oracle
