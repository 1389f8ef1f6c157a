#pragma once

// Metrics of the sparse-map baseline (DESIGN §5.6) against the oracle: how much
// of the baseline's frontier leads into walls (the paper's Section 4
// failure), how close its occupied cells are to true obstacles, and how its
// edge labels compare with the oracle's on the oracle's visible edges (the
// baseline is scored detector-free, directly on those edges).
//
// The baseline's grid must have the oracle's layout (oracle/oracle.h: same
// origin, cell size, cols and rows): create the baseline with
// GridSpec{oracle.grid_origin(), oracle.cols(), oracle.rows(), oracle.cell_m()}.
//
// Rules, cell by cell (a baseline frontier cell = 255 in frontier_mask):
//  - "Into walls": a baseline frontier cell that is not in the robot's
//    traversable component of the oracle, counted in the first class that
//    applies:
//      in_occupied       oracle occupancy 255 (an obstacle's footprint);
//      outside_building  oracle occupancy 128 (centre outside the floor);
//      near_obstacle     free, but not traversable: its centre is closer than
//                        the robot radius to an obstacle or the outline, so
//                        the robot cannot drive there (the free strip at
//                        the base of a wall the map did not see);
//      beyond_wall       traversable, but in another 4-connected traversable
//                        component than the robot's cell (behind a wall or a
//                        closed door).
//    into_walls = the sum; into_walls_share = into_walls / frontier_cells
//    (0 without frontier cells). The robot's component is that of the cell
//    holding robot_xy, or, when that cell is not traversable, of the
//    nearest traversable cell centre within robot radius + one cell.
//  - near_true_frontier: baseline frontier cells whose centre lies within
//    frontier_radius_m of an oracle frontier cell centre (oracle.FrontierMask()).
//  - occupied_near_obstacle: baseline occupied cells (grid 255) whose centre
//    lies within occupied_tolerance_m of an oracle occupied cell centre.
//  - Edges (only the `edges` given, usually FrameTruth::visible_edges): the
//    baseline labels an edge frontier when a baseline frontier cell centre
//    lies within frontier_radius_m (inclusive) of its base, the oracle's rule
//    (SparseMap::HasFrontierNear). missed_frontier_edges: oracle frontier,
//    baseline non-frontier; of them missed_unseen_floor: no baseline free
//    cell centre within frontier_radius_m of the base ("the map never saw the
//    floor there").

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "core/status.h"
#include "oracle/oracle.h"

namespace monofrontier::scoring {

struct SparseMapMetricsOptions {
  double frontier_radius_m = -1.0;     // metres, r_f; < 0: the oracle's
                                       // frontier_radius_m; default -1
  double occupied_tolerance_m = 0.15;  // metres, an occupied baseline cell
                                       // counts as on an obstacle within this
                                       // distance, >= 0; default 0.15
  // "sparse_map_metrics occupied_tolerance_m: must be >= 0 metres, got -1"
  Status Check() const;
};

// The baseline's grid in the oracle's layout.
struct SparseMapGrids {
  cv::Mat grid;                      // CV_8UC1: 0 unknown, 128 free, 255 occupied
                                     // (baseline::SparseMap::Grid())
  cv::Mat frontier_mask;             // CV_8UC1: 255 kept frontier cell (SparseMap::FrontierMask())
  Eigen::Vector2d origin{0.0, 0.0};  // metres, corner of cell (0, 0)
  double cell_m = 0.0;               // metres
};

struct SparseMapMetrics {
  // Frontier cells.
  int frontier_cells = 0;
  int into_walls = 0;  // in_occupied + outside_building + near_obstacle + beyond_wall
  int in_occupied = 0;
  int outside_building = 0;
  int near_obstacle = 0;
  int beyond_wall = 0;
  double into_walls_share = 0.0;  // into_walls / frontier_cells, 0 when none
  int near_true_frontier = 0;
  // Occupied and free cells.
  int occupied_cells = 0;
  int occupied_near_obstacle = 0;
  double occupied_near_obstacle_share = 0.0;  // 0 when no occupied cell
  int free_cells = 0;
  // Edges.
  int edges = 0;
  int true_frontier_edges = 0;
  int baseline_frontier_edges = 0;
  int edges_agree = 0;                // same label as the oracle
  int false_frontier_edges = 0;       // baseline frontier, oracle non-frontier
  int missed_frontier_edges = 0;      // oracle frontier, baseline non-frontier
  int missed_unseen_floor = 0;        // of the missed, no baseline free cell within r_f
  std::vector<bool> baseline_labels;  // per edge of `edges`, the baseline's label
};

// Errors: options.Check(); "sparse_map_metrics: ..." when the grids are not
// CV_8UC1 of the oracle's size or their origin or cell size differ from the
// oracle's (the message gives both layouts), or when no traversable cell is
// near robot_xy.
Result<SparseMapMetrics> ComputeSparseMapMetrics(const SparseMapGrids& baseline,
                                                 const oracle::Oracle& oracle,
                                                 const Eigen::Vector2d& robot_xy,
                                                 const std::vector<oracle::EdgeTruth>& edges,
                                                 const SparseMapMetricsOptions& options = {});

}  // namespace monofrontier::scoring
