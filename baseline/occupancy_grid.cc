#include "baseline/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace monofrontier::baseline {
namespace {

// Cells of the automatic grid are at most this many (a 0.005 m cell on a
// 20 m side); explicit specs are bounded the same way.
constexpr long kMaxCells = 16L * 1000 * 1000;
// Tolerance of the metre comparisons (region size, radius).
constexpr double kEps = 1e-9;

std::string Number(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

}  // namespace

Status GridSpec::Check() const {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) {
    return Error{"grid.cell_m: must be > 0 metres, got " + Number(cell_m)};
  }
  if (cols < 0 || rows < 0 || (cols == 0) != (rows == 0)) {
    return Error{"grid.cols, grid.rows: must both be > 0, or both 0 (automatic), got " +
                 std::to_string(cols) + " x " + std::to_string(rows)};
  }
  if (!origin.allFinite()) return Error{"grid.origin: must be finite"};
  const double side = kAutomaticGridSideM / cell_m;
  const double cells = IsAutomatic() ? side * side : static_cast<double>(cols) * rows;
  if (cells > static_cast<double>(kMaxCells)) {
    return Error{"grid: " + Number(cells) + " cells is too many (at most " +
                 std::to_string(kMaxCells) + "): raise cell_m"};
  }
  return Status::Ok();
}

Status OccupancyGridOptions::Check() const {
  MF_RETURN_IF_ERROR(grid.Check());
  OptionCheck check("");
  for (const auto& [name, v] : {std::pair<const char*, double>{"band_min_m", band_min_m},
                                {"band_max_m", band_max_m},
                                {"max_range_m", max_range_m},
                                {"log_odds_hit", log_odds_hit},
                                {"log_odds_miss", log_odds_miss},
                                {"log_odds_min", log_odds_min},
                                {"log_odds_max", log_odds_max},
                                {"occupied_threshold", occupied_threshold},
                                {"free_threshold", free_threshold},
                                {"inflation_radius_m", inflation_radius_m},
                                {"min_frontier_size_m", min_frontier_size_m}}) {
    check.Finite(name, v);
  }
  const std::string min = FormatOptionValue(log_odds_min), max = FormatOptionValue(log_odds_max);
  return check.Ge("band_min_m", band_min_m, 0, "metres")
      .That(band_max_m > band_min_m, "band_max_m",
            "> band_min_m (" + FormatOptionValue(band_min_m) + ")", band_max_m)
      .Gt("max_range_m", max_range_m, 0, "metres")
      .Gt("log_odds_hit", log_odds_hit, 0)
      .That(log_odds_miss < 0.0, "log_odds_miss", "< 0", log_odds_miss)
      .That(log_odds_min < 0.0, "log_odds_min", "< 0", log_odds_min)
      .Gt("log_odds_max", log_odds_max, 0)
      .That(occupied_threshold > 0.0 && occupied_threshold <= log_odds_max, "occupied_threshold",
            "in (0, log_odds_max = " + max + "]", occupied_threshold)
      .That(free_threshold < 0.0 && free_threshold >= log_odds_min, "free_threshold",
            "in [log_odds_min = " + min + ", 0)", free_threshold)
      .Ge("inflation_radius_m", inflation_radius_m, 0, "metres")
      .Ge("min_frontier_size_m", min_frontier_size_m, 0, "metres");
}

Result<OccupancyGrid> OccupancyGrid::Create(const OccupancyGridOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  OccupancyGrid grid;
  grid.options_ = options;
  grid.spec_ = options.grid;
  if (!options.grid.IsAutomatic()) grid.AllocateWithSpec(options.grid);
  return grid;
}

void OccupancyGrid::Allocate(const Eigen::Vector2d& centre_xy) {
  if (allocated()) return;
  GridSpec spec = options_.grid;
  const int side = static_cast<int>(std::ceil(kAutomaticGridSideM / spec.cell_m - kEps));
  spec.cols = spec.rows = side;
  spec.origin = centre_xy - Eigen::Vector2d::Constant(0.5 * side * spec.cell_m);
  AllocateWithSpec(spec);
}

void OccupancyGrid::AllocateWithSpec(const GridSpec& spec) {
  spec_ = spec;
  log_odds_ = cv::Mat(spec.rows, spec.cols, CV_32FC1, cv::Scalar(0));
  grid_ = cv::Mat(spec.rows, spec.cols, CV_8UC1, cv::Scalar(kCellUnknown));
  frontier_mask_ = cv::Mat(spec.rows, spec.cols, CV_8UC1, cv::Scalar(0));
  stamp_.assign(static_cast<size_t>(spec.rows) * spec.cols, 0);
}

Eigen::Vector2i OccupancyGrid::CellOf(const Eigen::Vector2d& p) const {
  // Clamped far outside the grid so that the int conversion stays defined.
  const auto index = [&](double v, double o) {
    return static_cast<int>(std::clamp(std::floor((v - o) / spec_.cell_m), -1e9, 1e9));
  };
  return {index(p.x(), spec_.origin.x()), index(p.y(), spec_.origin.y())};
}

Eigen::Vector2d OccupancyGrid::CellCenter(int col, int row) const {
  return spec_.origin + spec_.cell_m * Eigen::Vector2d(col + 0.5, row + 0.5);
}

void OccupancyGrid::Touch(int index, uint32_t kind) {
  stamp_[index] = kind;
  touched_.push_back(index);
}

void OccupancyGrid::Integrate(const Eigen::Vector3d& camera_in_world,
                              const std::vector<Eigen::Vector3d>& points_in_world) {
  IntegrateScan(camera_in_world, points_in_world);
  UpdateFrontiers();
}

void OccupancyGrid::IntegrateScan(const Eigen::Vector3d& camera_in_world,
                                  const std::vector<Eigen::Vector3d>& points_in_world) {
  if (!camera_in_world.allFinite()) return;
  Allocate(camera_in_world.head<2>());
  ++scan_;
  const uint32_t miss = scan_ * 2, hit = scan_ * 2 + 1;
  touched_.clear();
  const Eigen::Vector2d camera = camera_in_world.head<2>();
  const double range2 = options_.max_range_m * options_.max_range_m;
  const auto usable = [&](const Eigen::Vector3d& p) {
    return p.allFinite() && (p.head<2>() - camera).squaredNorm() <= range2;
  };
  // Hits first, so that a ray of this scan never frees a cell this scan hits.
  for (const Eigen::Vector3d& p : points_in_world) {
    if (!usable(p) || p.z() < options_.band_min_m || p.z() > options_.band_max_m) continue;
    const Eigen::Vector2i c = CellOf(p.head<2>());
    if (!InGrid(c.x(), c.y())) continue;
    const int index = c.y() * spec_.cols + c.x();
    if (stamp_[index] != hit) Touch(index, hit);
  }
  const Eigen::Vector2i from = CellOf(camera);
  for (const Eigen::Vector3d& p : points_in_world) {
    if (!usable(p)) continue;
    const Eigen::Vector2i to = CellOf(p.head<2>());
    // Integer Bresenham from the camera's cell, stopping before `to`.
    int x = from.x(), y = from.y();
    const int dx = std::abs(to.x() - x), dy = -std::abs(to.y() - y);
    const int sx = x < to.x() ? 1 : -1, sy = y < to.y() ? 1 : -1;
    int err = dx + dy;
    while (x != to.x() || y != to.y()) {
      if (InGrid(x, y)) {
        const int index = y * spec_.cols + x;
        if (stamp_[index] < miss) Touch(index, miss);
      }
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        x += sx;
      }
      if (e2 <= dx) {
        err += dx;
        y += sy;
      }
    }
  }
  float* odds = log_odds_.ptr<float>();
  uint8_t* cells = grid_.ptr<uint8_t>();
  for (int index : touched_) {
    const double delta = stamp_[index] == hit ? options_.log_odds_hit : options_.log_odds_miss;
    const float value = static_cast<float>(
        std::clamp(odds[index] + delta, options_.log_odds_min, options_.log_odds_max));
    odds[index] = value;
    const uint8_t before = cells[index];
    const uint8_t after = value >= options_.occupied_threshold ? kCellOccupied
                          : value <= options_.free_threshold   ? kCellFree
                                                               : kCellUnknown;
    cells[index] = after;
    free_cells_ += (after == kCellFree) - (before == kCellFree);
    occupied_cells_ += (after == kCellOccupied) - (before == kCellOccupied);
    const int col = index % spec_.cols, row = index / spec_.cols;
    if (max_col_ < min_col_) {
      min_col_ = max_col_ = col;
      min_row_ = max_row_ = row;
    } else {
      min_col_ = std::min(min_col_, col);
      max_col_ = std::max(max_col_, col);
      min_row_ = std::min(min_row_, row);
      max_row_ = std::max(max_row_, row);
    }
  }
}

void OccupancyGrid::UpdateFrontiers() {
  frontiers_.clear();
  frontier_cells_ = 0;
  if (!allocated()) return;
  frontier_mask_.setTo(0);
  if (max_col_ < min_col_) return;
  // Only the touched bounding box (plus one cell) can hold free cells.
  const cv::Rect roi(
      cv::Point(std::max(min_col_ - 1, 0), std::max(min_row_ - 1, 0)),
      cv::Point(std::min(max_col_ + 2, spec_.cols), std::min(max_row_ + 2, spec_.rows)));
  const cv::Mat grid = grid_(roi);
  cv::Mat unknown, near_unknown, candidates;
  cv::compare(grid, kCellUnknown, unknown, cv::CMP_EQ);
  // The roi's outer ring is unknown in the grid (or the grid's border, where
  // dilate's default border adds nothing).
  cv::dilate(unknown, near_unknown, cv::Mat::ones(3, 3, CV_8U));
  cv::compare(grid, kCellFree, candidates, cv::CMP_EQ);
  cv::bitwise_and(candidates, near_unknown, candidates);
  if (occupied_cells_ > 0 && options_.inflation_radius_m > 0.0) {
    // Cells whose centre is within the radius of an occupied cell centre.
    const double r = options_.inflation_radius_m / spec_.cell_m + kEps;
    const int k = static_cast<int>(std::floor(r));
    cv::Mat kernel(2 * k + 1, 2 * k + 1, CV_8U, cv::Scalar(0));
    for (int dy = -k; dy <= k; ++dy) {
      for (int dx = -k; dx <= k; ++dx)
        kernel.at<uint8_t>(dy + k, dx + k) = dx * dx + dy * dy <= r * r;
    }
    // Occupied cells up to k cells outside the roi inflate into it.
    const cv::Rect wide =
        (roi - cv::Point(k, k) + cv::Size(2 * k, 2 * k)) & cv::Rect(0, 0, spec_.cols, spec_.rows);
    cv::Mat occupied, inflated;
    cv::compare(grid_(wide), kCellOccupied, occupied, cv::CMP_EQ);
    cv::dilate(occupied, inflated, kernel);
    cv::Mat blocked = inflated(roi - wide.tl());
    candidates.setTo(0, blocked);
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(candidates, labels, stats, centroids, 8, CV_32S);
  std::vector<int> keep(n, -1);
  for (int label = 1; label < n; ++label) {
    const int count = stats.at<int>(label, cv::CC_STAT_AREA);
    if (count * spec_.cell_m + kEps < options_.min_frontier_size_m) continue;
    keep[label] = static_cast<int>(frontiers_.size());
    frontiers_.emplace_back();
    frontiers_.back().cells.reserve(count);
  }
  // Labels are numbered in row-major order of their first cell, so the
  // regions come out in that order too.
  cv::Mat mask = frontier_mask_(roi);
  for (int r = 0; r < labels.rows; ++r) {
    const int* row = labels.ptr<int>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (row[c] == 0 || keep[row[c]] < 0) continue;
      FrontierRegion& region = frontiers_[keep[row[c]]];
      const Eigen::Vector2i cell(c + roi.x, r + roi.y);
      region.cells.push_back(cell);
      region.centroid += CellCenter(cell.x(), cell.y());
      mask.at<uint8_t>(r, c) = 255;
    }
  }
  for (FrontierRegion& region : frontiers_) {
    region.centroid /= static_cast<double>(region.cells.size());
    region.size_m = region.cells.size() * spec_.cell_m;
    frontier_cells_ += static_cast<int>(region.cells.size());
  }
}

bool OccupancyGrid::HasFrontierNear(const Eigen::Vector2d& xy, double radius_m) const {
  if (!allocated() || !xy.allFinite() || !(radius_m >= 0.0)) return false;
  const Eigen::Vector2i lo = CellOf(xy - Eigen::Vector2d::Constant(radius_m));
  const Eigen::Vector2i hi = CellOf(xy + Eigen::Vector2d::Constant(radius_m));
  const double r2 = radius_m * radius_m + kEps;
  for (int row = std::max(lo.y(), 0); row <= std::min(hi.y(), spec_.rows - 1); ++row) {
    const uint8_t* mask = frontier_mask_.ptr<uint8_t>(row);
    for (int col = std::max(lo.x(), 0); col <= std::min(hi.x(), spec_.cols - 1); ++col) {
      if (mask[col] != 0 && (CellCenter(col, row) - xy).squaredNorm() <= r2) return true;
    }
  }
  return false;
}

cv::Mat OccupancyGrid::Image(int pixels_per_cell) const {
  pixels_per_cell = std::max(pixels_per_cell, 1);
  if (!allocated()) return cv::Mat();
  cv::Mat small(spec_.rows, spec_.cols, CV_8UC3);
  for (int r = 0; r < spec_.rows; ++r) {
    const uint8_t* cells = grid_.ptr<uint8_t>(r);
    const uint8_t* frontier = frontier_mask_.ptr<uint8_t>(r);
    cv::Vec3b* out = small.ptr<cv::Vec3b>(spec_.rows - 1 - r);  // world y up
    for (int c = 0; c < spec_.cols; ++c) {
      if (frontier[c] != 0) {
        out[c] = cv::Vec3b(255, 0, 255);
      } else if (cells[c] == kCellFree) {
        out[c] = cv::Vec3b(255, 255, 255);
      } else if (cells[c] == kCellOccupied) {
        out[c] = cv::Vec3b(0, 0, 0);
      } else {
        out[c] = cv::Vec3b(128, 128, 128);
      }
    }
  }
  cv::Mat image;
  cv::resize(small, image, cv::Size(), pixels_per_cell, pixels_per_cell, cv::INTER_NEAREST);
  return image;
}

}  // namespace monofrontier::baseline
