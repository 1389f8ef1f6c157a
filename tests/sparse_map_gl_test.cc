// The sparse-map baseline on rendered frames (DESIGN §5.6): the same scenario
// with textured and with plain walls, fed the scenario's noisy odometry,
// scored against the oracle on its grid. Driver: Mesa 22.3 llvmpipe
// (OSMesa), Debian 12.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "baseline/sparse_map.h"
#include "harness/simulation.h"
#include "renderer/gl_context.h"
#include "scenarios/scenario.h"
#include "scoring/sparse_map_metrics.h"
#include "tests/test_util.h"

namespace monofrontier {
namespace {

struct Outcome {
  int frames = 0;
  baseline::MapStats stats;
  scoring::SparseMapMetrics last;  // at the last frame
  // Over every 10th frame and the last: visible edges and label agreement.
  int edges = 0, edges_agree = 0, true_frontier_edges = 0, missed_frontier_edges = 0,
      missed_unseen_floor = 0;
  double median_ms = 0.0;
  int points_near_walls = 0;  // map points within 0.15 m (plan) of an occupied cell
  int points_on_floor = 0;    // map points below the height band
};

// Runs tests/data/sparse_map/drive.yaml with the walls' texture contrast
// set to `wall_contrast` (0 = plain paint).
Outcome RunDrive(double wall_contrast) {
  Outcome out;
  auto ctx = renderer::TryCreateGlContext(renderer::GlBackend::kOsMesa);
  EXPECT_TRUE(ctx.ok()) << ctx.error().message;
  if (!ctx.ok()) return out;
  EXPECT_TRUE((*ctx)->MakeCurrent().ok());
  auto scenario = scenarios::LoadScenario(testing::SourcePath("tests/data/sparse_map/drive.yaml"));
  EXPECT_TRUE(scenario.ok()) << scenario.error().message;
  if (!scenario.ok()) return out;
  scenario->set["wall_contrast"] = wall_contrast;
  auto run = harness::SimulatedRun::Create(ctx->get(), *scenario, harness::SimulationOptions{});
  EXPECT_TRUE(run.ok()) << run.error().message;
  if (!run.ok()) return out;
  const oracle::Oracle& oracle = (*run)->oracle();

  // The baseline on the oracle's grid, so that they compare cell by cell.
  baseline::SparseMapOptions options;
  options.grid.grid.origin = oracle.grid_origin();
  options.grid.grid.cols = oracle.cols();
  options.grid.grid.rows = oracle.rows();
  options.grid.grid.cell_m = oracle.cell_m();
  options.grid.band_max_m = scenario->robot_height;
  const scenarios::Scenario& s = (*run)->resolved().scenario;
  auto map = baseline::SparseMap::Create(options, s.camera, s.mount);
  EXPECT_TRUE(map.ok()) << map.error().message;
  if (!map.ok()) return out;

  std::vector<double> ms;
  harness::SimulatedFrame frame;
  for (;;) {
    auto more = (*run)->Next(&frame);
    EXPECT_TRUE(more.ok()) << more.error().message;
    if (!more.ok() || !*more) break;
    // Inputs: the rendered colour image and the noisy odometry, nothing else.
    const Status status =
        (*map)->Process(frame.buffers->rgb, frame.world_from_camera_odometry, frame.t);
    EXPECT_TRUE(status.ok()) << status.error().message;
    ms.push_back((*map)->stats().process_ms);
    ++out.frames;
    const bool last = out.frames == (*run)->frames();
    if (out.frames % 10 != 0 && !last) continue;
    scoring::SparseMapGrids grids{(*map)->Grid(), (*map)->FrontierMask(),
                                  (*map)->grid_spec().origin, (*map)->grid_spec().cell_m};
    auto m = scoring::ComputeSparseMapMetrics(
        grids, oracle, Eigen::Vector2d(frame.truth_pose.x, frame.truth_pose.y),
        frame.truth->visible_edges);
    EXPECT_TRUE(m.ok()) << m.error().message;
    if (!m.ok()) break;
    out.edges += m->edges;
    out.edges_agree += m->edges_agree;
    out.true_frontier_edges += m->true_frontier_edges;
    out.missed_frontier_edges += m->missed_frontier_edges;
    out.missed_unseen_floor += m->missed_unseen_floor;
    if (last) out.last = *m;
  }
  out.stats = (*map)->stats();
  std::sort(ms.begin(), ms.end());
  if (!ms.empty()) out.median_ms = ms[ms.size() / 2];
  for (const Eigen::Vector3d& p : (*map)->MapPoints()) {
    out.points_on_floor += p.z() < options.grid.band_min_m;
    const Eigen::Vector2i c = oracle.CellOf(p.head<2>());
    bool near = false;
    for (int dr = -3; dr <= 3 && !near; ++dr) {
      for (int dc = -3; dc <= 3 && !near; ++dc) {
        near = oracle.InGrid(c.x() + dc, c.y() + dr) &&
               oracle.occupancy().at<uint8_t>(c.y() + dr, c.x() + dc) == 255;
      }
    }
    out.points_near_walls += near;
  }
  if (const char* dir = std::getenv("MF_SPARSE_MAP_DEBUG_DIR")) {
    cv::imwrite(std::string(dir) + "/grid_contrast_" + std::to_string(wall_contrast) + ".png",
                (*map)->GridImage(4));
  }
  std::printf(
      "sparse_map wall_contrast=%.2f: frames %d, median %.2f ms/frame, map points %d (near walls "
      "%d, floor %d, in band %d), occupied %d (near obstacles %.3f), frontier cells %d, into "
      "walls %d (%.3f: occupied %d, outside %d, near obstacle %d, beyond wall %d), near true "
      "frontier %d; edges %d, agree %d (%.3f), true frontier %d, missed %d, unseen floor %d\n",
      wall_contrast, out.frames, out.median_ms, out.stats.map_points, out.points_near_walls,
      out.points_on_floor, out.stats.points_in_band, out.last.occupied_cells,
      out.last.occupied_near_obstacle_share, out.last.frontier_cells, out.last.into_walls,
      out.last.into_walls_share, out.last.in_occupied, out.last.outside_building,
      out.last.near_obstacle, out.last.beyond_wall, out.last.near_true_frontier, out.edges,
      out.edges_agree, out.edges > 0 ? double(out.edges_agree) / out.edges : 0.0,
      out.true_frontier_edges, out.missed_frontier_edges, out.missed_unseen_floor);
  return out;
}

// Measured (Release, ideal sensor, default odometry noise, seed 6; the
// numbers are deterministic for this build but move by a few per cent with
// option changes, e.g. a 15 px KLT window with 500 features gave 0.16 into
// walls here and 0.31 for plain walls): 299 frames, 1191 map points (556
// within 0.15 m of a wall, 148 in the height band), 121 occupied cells of
// which 90.1 % lie within 0.15 m of a true obstacle, 128 frontier cells of
// which 11 lead into walls (8.6 %) and 125 lie within r_f of an oracle
// frontier cell; labels agree with the oracle's on 39 of 86 visible
// edge-frames (45 %: the sparse far field leaves frontiers beside the end
// corners, which the oracle already knows).
TEST(SparseMapGl, TexturedWallsAreMappedWhereTheyAre) {
  const Outcome o = RunDrive(0.6);
  ASSERT_GT(o.frames, 250);
  EXPECT_GT(o.stats.map_points, 800);
  EXPECT_GT(o.points_near_walls, 300);
  EXPECT_GT(o.last.occupied_cells, 80);
  EXPECT_GE(o.last.occupied_near_obstacle_share, 0.8);
  ASSERT_GT(o.last.frontier_cells, 50);
  EXPECT_LE(o.last.into_walls_share, 0.2);
  EXPECT_GE(o.last.near_true_frontier, 0.8 * o.last.frontier_cells);
  ASSERT_GT(o.edges, 50);
  EXPECT_GE(o.edges_agree, 0.3 * o.edges);
}

// The paper's Section 4 effect. Measured (as above): 770 map points, all on
// the floor (16 within 0.15 m of a wall, none in the height band), no
// occupied cell, 597 frontier cells of which 240 lead into walls (40.2 %:
// 68 inside wall footprints, 56 outside the building, 116 in the strip at
// the walls' base the robot cannot enter) — the floor is mapped up to the
// unmapped walls, so they show as openings. The bound 0.25 leaves a margin
// of 0.15 below the measurement and lies well above the textured walls'
// 0.086. (On a longer corridor whose end wall stayed beyond the 5 m mapping
// range, with a turn into the branch, the shares were 0.24 plain vs 0.29
// textured: the effect needs a plain wall facing the camera within range.)
TEST(SparseMapGl, PlainWallsGiveFrontiersIntoWalls) {
  const Outcome o = RunDrive(0.0);
  ASSERT_GT(o.frames, 250);
  EXPECT_GT(o.stats.map_points, 500);  // the carpet floor is mapped
  EXPECT_LE(o.points_near_walls, 0.05 * o.stats.map_points);
  EXPECT_LE(o.last.occupied_cells, 10);
  ASSERT_GT(o.last.frontier_cells, 200);
  EXPECT_GE(o.last.into_walls_share, 0.25);
}

}  // namespace
}  // namespace monofrontier
