#include "report/results_file.h"

#include <algorithm>
#include <tuple>
#include <utility>

#include "scoring/run_score.h"

namespace monofrontier::report {
namespace {

// The views below are built from the one definition of each file format
// (scoring/run_score.h); nothing here reads JSON.

Proportion WithInterval(int64_t count, int64_t total,
                        const std::optional<std::vector<double>>& ci95) {
  Proportion p = WilsonProportion(count, total);
  // The harness's interval when given (it is the contract's figure).
  if (ci95) {
    p.ci_low = (*ci95)[0];
    p.ci_high = (*ci95)[1];
  }
  return p;
}

std::optional<Proportion> OptionalProportion(const std::optional<long long>& count,
                                             const std::optional<long long>& total) {
  if (!count || !total) return std::nullopt;
  return WilsonProportion(*count, *total);
}

CellStats Stats(const scoring::CellCounts& c) {
  CellStats s;
  s.runs = c.runs;
  s.fp = WithInterval(c.fp, c.tracks_neg, c.fp_ci95);
  s.fn = WithInterval(c.fn, c.tracks_pos, c.fn_ci95);
  s.frame_fp = OptionalProportion(c.frame_fp, c.frames_neg);
  s.frame_fn = OptionalProportion(c.frame_fn, c.frames_pos);
  s.latency_frames_median = c.latency_frames_median;
  s.latency_m_median = c.latency_m_median;
  s.lines_visible = c.lines_visible;
  s.lines_matched = c.lines_matched;
  s.line_recall = c.line_recall;
  if (!s.line_recall && s.lines_visible && s.lines_matched && *s.lines_visible > 0) {
    s.line_recall = static_cast<double>(*s.lines_matched) / *s.lines_visible;
  }
  s.floor_iou = c.floor_iou;
  s.track_purity = c.track_purity;
  s.continuity_median = c.continuity_median;
  s.continuity_edges = c.continuity_edges;
  s.frontier_cells = c.frontier_cells;
  s.frontier_cells_into_walls = c.frontier_cells_into_walls;
  s.failed_runs = c.failed_runs;
  return s;
}

ResultsFile View(const scoring::Results& in) {
  ResultsFile r;
  r.suite = in.suite;
  r.version = in.version;
  r.model = in.model;
  r.shard_index = in.shard_index;
  r.shard_count = in.shard_count;
  for (const scoring::ResultsRun& run : in.runs) {
    RunEntry entry;
    entry.name = run.name;
    entry.dir = run.dir.empty() ? scoring::RunDirName(run.name) : run.dir;
    entry.frontier_type = run.frontier_type;
    entry.angle_deg = run.angle_deg;
    entry.distance_m = run.distance_m;
    entry.seed = run.seed;
    entry.frames = run.frames;
    r.runs.push_back(std::move(entry));
  }
  for (const scoring::ResultsMethod& method : in.methods) {
    MethodResults m;
    m.name = method.name;
    m.mode = method.mode;
    for (const scoring::ResultsCell& cell : method.cells) {
      m.cells.push_back({cell.frontier_type, cell.angle_deg, cell.distance_m, Stats(cell.counts)});
    }
    if (method.totals) m.totals = Stats(*method.totals);
    if (method.failures) {
      for (const scoring::RunFailure& f : *method.failures) m.failures.emplace_back(f.run, f.reason);
    }
    r.methods.push_back(std::move(m));
  }
  if (in.timing) {
    ResultsTiming t;
    if (in.timing->frames) t.frames = static_cast<double>(*in.timing->frames);
    t.render_ms_per_frame = in.timing->render_ms_per_frame;
    t.oracle_ms_per_frame = in.timing->oracle_ms_per_frame;
    t.detect_ms_per_frame = in.timing->detect_ms_per_frame;
    t.baseline_ms_per_frame = in.timing->baseline_ms_per_frame;
    t.wall_s = in.timing->wall_s;
    r.timing = t;
  }
  if (in.sparse_map) {
    const scoring::SparseMapTotals& sm = *in.sparse_map;
    SparseMapFigures s;
    s.frontier_cells = sm.frontier_cells;
    s.frontier_cells_into_walls = sm.frontier_cells_into_walls;
    s.into_walls_rate = sm.into_walls_rate;
    if (!s.into_walls_rate && s.frontier_cells && s.frontier_cells_into_walls &&
        *s.frontier_cells > 0) {
      s.into_walls_rate = static_cast<double>(*s.frontier_cells_into_walls) / *s.frontier_cells;
    }
    s.true_frontier_edges = sm.true_frontier_edges;
    s.missed_unseen_floor = sm.missed_unseen_floor;
    s.map_points = sm.map_points;
    r.sparse_map = s;
  }
  return r;
}

RunFile View(const scoring::RunRecord& in) {
  RunFile r;
  r.name = in.name;
  r.world = in.world;
  r.frames = in.frames;
  r.fps = in.fps;
  r.topdown = in.topdown;
  r.sparse_map_image = in.sparse_map_image;
  for (const auto& [frame, file] : in.overlays) r.overlays.push_back({frame, file});
  for (const scoring::MethodRecord& method : in.methods) {
    RunMethod m;
    m.name = method.name;
    for (const scoring::TrackRecord& track : method.tracks) {
      TrackRecord t;
      t.id = track.id;
      t.first_frame = track.first_frame;
      t.last_frame = track.last_frame;
      t.edge_id = track.edge_id;
      t.edge_kind = track.edge_kind ? EdgeKindName(*track.edge_kind) : "";
      t.truth = track.truth;
      t.filtering = track.filtering;
      t.smoothing = track.smoothing;
      t.latency_frames = track.latency_frames;
      t.latency_m = track.latency_m;
      t.frames.assign(track.frames.begin(), track.frames.end());
      t.p_filtered = track.p_filtered;
      t.p_smoothed = track.p_smoothed;
      t.truth_at = track.truth_at;
      m.tracks.push_back(std::move(t));
    }
    for (const scoring::EdgeDecision& edge : method.edges) {
      m.edges.push_back({edge.edge_id, EdgeKindName(edge.edge_kind), edge.truth, edge.decision, edge.last_frame});
    }
    if (method.edge_method()) {
      m.frontier_cells = method.frontier_cells;
      m.frontier_cells_into_walls = method.frontier_cells_into_walls;
      m.map_points = method.map_points;
    } else {
      m.lines_visible = method.lines_visible;
      m.lines_matched = method.lines_matched;
      m.floor_iou = method.FloorIou();
    }
    r.methods.push_back(std::move(m));
  }
  return r;
}

}  // namespace

Proportion WilsonProportion(int64_t count, int64_t total) {
  Proportion p;
  p.count = count;
  p.total = total;
  if (total <= 0) return p;
  std::tie(p.ci_low, p.ci_high) =
      scoring::WilsonInterval(static_cast<int>(count), static_cast<int>(total));
  return p;
}

std::string MethodResults::Label() const { return mode.empty() ? name : name + " (" + mode + ")"; }

Result<ResultsFile> ParseResults(const nlohmann::json& results) {
  MF_ASSIGN_OR_RETURN(const scoring::Results parsed, scoring::ResultsFromJson(results));
  return View(parsed);
}

Result<RunFile> ReadRunFile(const std::string& path) {
  MF_ASSIGN_OR_RETURN(const scoring::RunRecord parsed, scoring::ReadRunRecordFile(path));
  return View(parsed);
}

}  // namespace monofrontier::report
