#include "scoring/sparse_map_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace monofrontier::scoring {
namespace {

constexpr double kEps = 1e-9;

std::string Layout(int cols, int rows, const Eigen::Vector2d& origin, double cell) {
  std::ostringstream s;
  s << cols << " x " << rows << " cells, origin (" << origin.x() << ", " << origin.y() << "), cell "
    << cell << " m";
  return s.str();
}

// Euclidean distance, metres, from each cell centre to the nearest cell
// centre where `target` is non-zero (large where there is none).
cv::Mat DistanceTo(const cv::Mat& target, double cell_m) {
  cv::Mat others, distance;
  cv::compare(target, 0, others, cv::CMP_EQ);
  cv::distanceTransform(others, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  distance.convertTo(distance, CV_64F, cell_m);
  return distance;
}

// A cell of `mask` equal to `value` with its centre within radius_m of xy.
bool AnyCellNear(const cv::Mat& mask, uint8_t value, const oracle::Oracle& oracle,
                 const Eigen::Vector2d& xy, double radius_m) {
  const Eigen::Vector2i lo = oracle.CellOf(xy - Eigen::Vector2d::Constant(radius_m));
  const Eigen::Vector2i hi = oracle.CellOf(xy + Eigen::Vector2d::Constant(radius_m));
  const double r2 = radius_m * radius_m + kEps;
  for (int row = std::max(lo.y(), 0); row <= std::min(hi.y(), oracle.rows() - 1); ++row) {
    for (int col = std::max(lo.x(), 0); col <= std::min(hi.x(), oracle.cols() - 1); ++col) {
      if (mask.at<uint8_t>(row, col) == value &&
          (oracle.CellCenter(col, row) - xy).squaredNorm() <= r2) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace

Status SparseMapMetricsOptions::Check() const {
  return OptionCheck("sparse_map_metrics")
      .That(std::isfinite(frontier_radius_m), "frontier_radius_m", "finite (< 0: the oracle's)",
            frontier_radius_m)
      .That(occupied_tolerance_m >= 0.0 && std::isfinite(occupied_tolerance_m),
            "occupied_tolerance_m", ">= 0 metres", occupied_tolerance_m);
}

Result<SparseMapMetrics> ComputeSparseMapMetrics(const SparseMapGrids& baseline,
                                                 const oracle::Oracle& oracle,
                                                 const Eigen::Vector2d& robot_xy,
                                                 const std::vector<oracle::EdgeTruth>& edges,
                                                 const SparseMapMetricsOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  const int cols = oracle.cols(), rows = oracle.rows();
  const double cell = oracle.cell_m();
  for (const cv::Mat* m : {&baseline.grid, &baseline.frontier_mask}) {
    if (m->type() != CV_8UC1 || m->cols != cols || m->rows != rows ||
        (baseline.origin - oracle.grid_origin()).cwiseAbs().maxCoeff() > kEps ||
        std::abs(baseline.cell_m - cell) > kEps) {
      return Error{"sparse_map_metrics: the baseline grid (" +
                   Layout(m->cols, m->rows, baseline.origin, baseline.cell_m) +
                   (m->type() != CV_8UC1 ? ", not CV_8UC1" : "") + ") differs from the oracle's (" +
                   Layout(cols, rows, oracle.grid_origin(), cell) +
                   "); create the baseline with the oracle's grid spec"};
    }
  }

  // The robot's traversable component (4-connected, as the oracle's).
  cv::Mat components;
  cv::connectedComponents(oracle.traversable(), components, 4, CV_32S);
  int robot_component = 0;
  {
    const Eigen::Vector2i c = oracle.CellOf(robot_xy);
    const int reach = static_cast<int>(std::ceil(oracle.options().robot_radius_m / cell)) + 1;
    double best = std::numeric_limits<double>::infinity();
    for (int row = std::max(c.y() - reach, 0); row <= std::min(c.y() + reach, rows - 1); ++row) {
      for (int col = std::max(c.x() - reach, 0); col <= std::min(c.x() + reach, cols - 1); ++col) {
        const int label = components.at<int>(row, col);
        const double d = (oracle.CellCenter(col, row) - robot_xy).norm();
        if (label > 0 && d <= oracle.options().robot_radius_m + cell + kEps && d < best) {
          best = d;
          robot_component = label;
        }
      }
    }
  }
  if (robot_component == 0) {
    std::ostringstream s;
    s << "sparse_map_metrics: the robot at (" << robot_xy.x() << ", " << robot_xy.y()
      << ") is not on the oracle's traversable floor";
    return Error{s.str()};
  }

  SparseMapMetrics m;
  const double rf = options.frontier_radius_m < 0 ? oracle.options().frontier_radius_m
                                                  : options.frontier_radius_m;
  const cv::Mat& occupancy = oracle.occupancy();
  cv::Mat oracle_occupied;
  cv::compare(occupancy, 255, oracle_occupied, cv::CMP_EQ);
  const cv::Mat to_obstacle = DistanceTo(oracle_occupied, cell);
  const cv::Mat to_true_frontier = DistanceTo(oracle.FrontierMask(), cell);
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const uint8_t g = baseline.grid.at<uint8_t>(row, col);
      m.free_cells += g == 128;
      if (g == 255) {
        ++m.occupied_cells;
        m.occupied_near_obstacle +=
            to_obstacle.at<double>(row, col) <= options.occupied_tolerance_m + kEps;
      }
      if (baseline.frontier_mask.at<uint8_t>(row, col) == 0) continue;
      ++m.frontier_cells;
      m.near_true_frontier += to_true_frontier.at<double>(row, col) <= rf + kEps;
      const uint8_t truth = occupancy.at<uint8_t>(row, col);
      if (truth == 255) {
        ++m.in_occupied;
      } else if (truth == 128) {
        ++m.outside_building;
      } else if (oracle.traversable().at<uint8_t>(row, col) == 0) {
        ++m.near_obstacle;
      } else if (components.at<int>(row, col) != robot_component) {
        ++m.beyond_wall;
      }
    }
  }
  m.into_walls = m.in_occupied + m.outside_building + m.near_obstacle + m.beyond_wall;
  m.into_walls_share = m.frontier_cells > 0 ? double(m.into_walls) / m.frontier_cells : 0.0;
  m.occupied_near_obstacle_share =
      m.occupied_cells > 0 ? double(m.occupied_near_obstacle) / m.occupied_cells : 0.0;

  for (const oracle::EdgeTruth& e : edges) {
    const bool label = AnyCellNear(baseline.frontier_mask, 255, oracle, e.base, rf);
    m.baseline_labels.push_back(label);
    ++m.edges;
    m.true_frontier_edges += e.frontier;
    m.baseline_frontier_edges += label;
    m.edges_agree += label == e.frontier;
    m.false_frontier_edges += label && !e.frontier;
    if (e.frontier && !label) {
      ++m.missed_frontier_edges;
      m.missed_unseen_floor += !AnyCellNear(baseline.grid, 128, oracle, e.base, rf);
    }
  }
  return m;
}

}  // namespace monofrontier::scoring
