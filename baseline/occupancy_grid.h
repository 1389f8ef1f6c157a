#pragma once

// The 2-D occupancy grid of the sparse-map baseline and its Yamauchi
// frontiers, the usual sparse-map recipe (DESIGN §5.6):
//
//  - Each Integrate() call is one scan: a camera centre and the map points
//    it sees, all in the world frame (z up, floor z = 0, metres).
//  - A point whose height z lies in [band_min_m, band_max_m] (an obstacle
//    the robot would hit) gives its cell a log-odds hit.
//  - For every point, whatever its height, a Bresenham ray on the floor
//    plane from the camera's cell to the point's cell gives a log-odds miss
//    to every cell before the point's cell (the point's own cell is not
//    freed). Nothing else marks a cell free: not the floor in front of the
//    camera, not the robot's footprint.
//  - Within one scan each cell is updated at most once, and a hit wins over
//    a miss (OctoMap's discretised scan insertion).
//  - Points farther than max_range_m from the camera on the floor, and
//    non-finite points, are ignored.
//  - Cells are thresholded: log-odds >= occupied_threshold is occupied,
//    <= free_threshold is free, anything else (also never touched) unknown.
//  - Frontier cells (Yamauchi 1997): free cells 8-adjacent to an unknown
//    cell, except free cells whose centre lies within inflation_radius_m of
//    an occupied cell centre: as in explore_lite, where frontiers grow only
//    from the costmap's FREE_SPACE cells and the inflation layer makes the
//    cells within the robot's inscribed radius of an obstacle non-free (it
//    closes gaps narrower than the robot between mapped obstacle cells).
//    Regions: 8-connected components of frontier cells; a region is
//    kept when cells x cell_m >= min_frontier_size_m (explore_lite's rule and
//    default, 0.5 m). explore_lite marks the unknown cells next to free ones
//    instead; we keep Yamauchi's free-side cells, the oracle's definition
//    (DESIGN §4.3).
//
// Grid layout (the same as oracle/oracle.h, so the two compare cell by
// cell): cell (col, row) covers x in [origin.x + col * cell_m, ... + cell_m)
// and y in [origin.y + row * cell_m, ... + cell_m); masks are cv::Mat with
// rows = y index (row 0 = smallest y: upside down compared with a plan
// picture). Cells outside the grid are neither updated nor unknown.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "core/status.h"

namespace monofrontier::baseline {

// Cell values of OccupancyGrid::Grid().
constexpr uint8_t kCellUnknown = 0;
constexpr uint8_t kCellFree = 128;
constexpr uint8_t kCellOccupied = 255;

struct GridSpec {
  Eigen::Vector2d origin{0.0, 0.0};  // metres, world (x, y) of the corner of cell
                                     // (0, 0); used when cols and rows are > 0;
                                     // default (0, 0)
  int cols = 0;                      // cells along world x, >= 0; 0 together with rows = 0:
                                     // automatic, a 20 m x 20 m grid centred on the first
                                     // camera position; default 0
  int rows = 0;                      // cells along world y, >= 0; default 0 (see cols)
  double cell_m = 0.05;              // metres, cell side, > 0; default 0.05 (the oracle's)

  bool IsAutomatic() const { return cols == 0 && rows == 0; }
  // "grid.cols: ...", "grid.cell_m: must be > 0 metres, got 0", ...
  Status Check() const;
};

// Side of the automatic grid (GridSpec::IsAutomatic), metres.
constexpr double kAutomaticGridSideM = 20.0;

struct OccupancyGridOptions {
  GridSpec grid;                     // layout; default automatic, 0.05 m cells
  double band_min_m = 0.05;          // metres, lowest point height that marks a
                                     // cell occupied (above floor texture and
                                     // triangulation noise), >= 0; default 0.05
  double band_max_m = 0.45;          // metres, highest such height (the robot's
                                     // height), > band_min_m; default 0.45
  double max_range_m = 5.0;          // metres, points farther from the camera on
                                     // the floor are ignored (the oracle's range
                                     // R), > 0; default 5
  double log_odds_hit = 0.85;        // log-odds added by a hit, > 0; default 0.85
                                     // (p = 0.7, OctoMap)
  double log_odds_miss = -0.4;       // log-odds added by a miss, < 0; default -0.4
                                     // (p = 0.4, OctoMap)
  double log_odds_min = -2.0;        // clamp, < 0; default -2 (p = 0.12)
  double log_odds_max = 3.5;         // clamp, > 0; default 3.5 (p = 0.97)
  double occupied_threshold = 0.5;   // log-odds at or above: occupied, in
                                     // (0, log_odds_max]; default 0.5 (one hit)
  double free_threshold = -0.3;      // log-odds at or below: free, in
                                     // [log_odds_min, 0); default -0.3 (one miss)
  double inflation_radius_m = 0.18;  // metres, free cells this close to an
                                     // occupied cell are not frontier (the
                                     // robot radius), >= 0; default 0.18
                                     // (TurtleBot 1)
  double min_frontier_size_m = 0.5;  // metres, frontier regions with
                                     // cells x cell_m below this are dropped
                                     // (explore_lite min_frontier_size), >= 0;
                                     // default 0.5

  // "band_max_m: must be > band_min_m (0.05), got 0.01", ...
  Status Check() const;
};

// One kept frontier region (8-connected frontier cells).
struct FrontierRegion {
  std::vector<Eigen::Vector2i> cells;  // (col, row), in row-major order
  Eigen::Vector2d centroid{0.0, 0.0};  // metres, world, mean of the cell centres
  double size_m = 0.0;                 // cells.size() x cell_m (explore_lite's size)
};

class OccupancyGrid {
 public:
  // Errors: options.Check(). With an automatic grid spec the grid is
  // allocated by the first Integrate() (or Allocate()).
  static Result<OccupancyGrid> Create(const OccupancyGridOptions& options);

  // Allocates an automatic grid centred on `centre_xy`; no-op when already
  // allocated.
  void Allocate(const Eigen::Vector2d& centre_xy);
  bool allocated() const { return !log_odds_.empty(); }

  // One scan (see the file comment); updates Grid() and the frontiers.
  void Integrate(const Eigen::Vector3d& camera_in_world,
                 const std::vector<Eigen::Vector3d>& points_in_world);
  // The log-odds part of Integrate() only; call UpdateFrontiers() after a
  // batch of scans.
  void IntegrateScan(const Eigen::Vector3d& camera_in_world,
                     const std::vector<Eigen::Vector3d>& points_in_world);
  void UpdateFrontiers();

  // --- Layout (valid once allocated) ---
  const GridSpec& spec() const {
    return spec_;
  }  // the actual layout (cols, rows > 0
     // once allocated)
  Eigen::Vector2i CellOf(const Eigen::Vector2d& point_in_world) const;
  Eigen::Vector2d CellCenter(int col, int row) const;
  bool InGrid(int col, int row) const {
    return col >= 0 && row >= 0 && col < spec_.cols && row < spec_.rows;
  }

  // CV_8UC1 rows x cols: kCellUnknown 0, kCellFree 128, kCellOccupied 255.
  const cv::Mat& Grid() const { return grid_; }
  const cv::Mat& LogOdds() const { return log_odds_; }  // CV_32FC1
  // CV_8UC1, 255 at the cells of kept frontier regions.
  const cv::Mat& FrontierMask() const { return frontier_mask_; }
  // Kept regions, ordered by their first cell in row-major order.
  const std::vector<FrontierRegion>& Frontiers() const { return frontiers_; }
  // The oracle's labelling rule: a kept frontier cell centre lies within
  // radius_m (inclusive) of `xy`.
  bool HasFrontierNear(const Eigen::Vector2d& xy, double radius_m) const;

  int free_cells() const { return free_cells_; }
  int occupied_cells() const { return occupied_cells_; }
  int frontier_cells() const { return frontier_cells_; }

  // CV_8UC3 BGR top-down picture, world y up (row 0 = largest y),
  // `pixels_per_cell` pixels per cell: unknown grey, free white, occupied
  // black, kept frontier cells magenta.
  cv::Mat Image(int pixels_per_cell = 2) const;

  const OccupancyGridOptions& options() const { return options_; }

 private:
  OccupancyGrid() = default;
  void AllocateWithSpec(const GridSpec& spec);
  void Touch(int index, uint32_t kind);

  OccupancyGridOptions options_;
  GridSpec spec_;
  cv::Mat log_odds_;       // CV_32FC1
  cv::Mat grid_;           // CV_8UC1
  cv::Mat frontier_mask_;  // CV_8UC1
  std::vector<FrontierRegion> frontiers_;
  std::vector<uint32_t> stamp_;  // per cell: scan stamp * 2 + (1 if hit)
  std::vector<int> touched_;     // cells updated by the current scan
  uint32_t scan_ = 0;
  int min_col_ = 0, min_row_ = 0, max_col_ = -1, max_row_ = -1;  // ever-touched bounds
  int free_cells_ = 0, occupied_cells_ = 0, frontier_cells_ = 0;
};

}  // namespace monofrontier::baseline
