#pragma once

// The report's views of the harness outputs (contract: the harness output
// format of harness/README.md): OUT/results.json and OUT/<run dir>/run.json,
// read through the one definition and the one reader of each format
// (scoring/run_score.h) and shaped for the tables and the HTML report.
// results.json's optional fields that are absent or null become nullopt
// (shown as "–"); run.json is read as the harness writes it. Extra fields
// are ignored. Errors name the field path and what was expected, e.g.
// "methods[0].cells[2].fp: expected an integer, got 1.5"; callers prefix the
// file.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace monofrontier::report {

// `count` out of `total` with its Wilson 95 % interval (fractions in [0, 1]).
struct Proportion {
  int64_t count = 0;
  int64_t total = 0;
  double ci_low = 0.0;   // lower Wilson 95 % bound; 0 when total == 0
  double ci_high = 0.0;  // upper Wilson 95 % bound; 0 when total == 0
  // count / total, 0 when total == 0 (check total before showing it).
  double Rate() const { return total > 0 ? static_cast<double>(count) / total : 0.0; }
};

// Wilson score interval at 95 % of count/total (scoring::WilsonInterval).
Proportion WilsonProportion(int64_t count, int64_t total);

// The figures of one cell, or of a method's totals.
struct CellStats {
  std::optional<int64_t> runs;
  Proportion fp;  // fp over tracks_neg (required fields)
  Proportion fn;  // fn over tracks_pos (required fields)
  std::optional<Proportion> frame_fp;  // frame_fp over frames_neg, when both present
  std::optional<Proportion> frame_fn;  // frame_fn over frames_pos, when both present
  std::optional<double> latency_frames_median;
  std::optional<double> latency_m_median;  // metres
  std::optional<int64_t> lines_visible;
  std::optional<int64_t> lines_matched;
  std::optional<double> line_recall;  // fraction; from the counts when absent
  std::optional<double> floor_iou;    // fraction
  std::optional<double> track_purity;       // fraction
  std::optional<double> continuity_median;  // fraction, over continuity_edges frontier edges
  std::optional<int64_t> continuity_edges;
  // Sparse-map baseline cells: its frontier cells and those lying on a wall.
  std::optional<int64_t> frontier_cells;
  std::optional<int64_t> frontier_cells_into_walls;
  // Runs the method failed on (external methods; not counted above).
  std::optional<int64_t> failed_runs;
};

struct ResultCell {
  std::string frontier_type;
  double angle_deg = 0.0;
  double distance_m = 0.0;
  CellStats stats;
};

struct MethodResults {
  std::string name;  // "crf", "sparse_map", ...
  std::string mode;  // "filtering", "smoothing", "map"; may be empty
  std::vector<ResultCell> cells;
  std::optional<CellStats> totals;
  // The runs the method failed on and why (external methods).
  std::vector<std::pair<std::string, std::string>> failures;
  // "crf (filtering)", or the bare name when mode is empty.
  std::string Label() const;
};

struct RunEntry {
  std::string name;  // "paper/corridor_a0_d2_s1000"
  std::string dir;   // relative to OUT; "runs/<name>" when absent
  std::string frontier_type;  // "" when absent
  std::optional<double> angle_deg;
  std::optional<double> distance_m;
  std::optional<int64_t> seed;
  std::optional<int64_t> frames;
};

struct ResultsTiming {
  std::optional<double> frames;
  std::optional<double> render_ms_per_frame;
  std::optional<double> oracle_ms_per_frame;
  std::optional<double> detect_ms_per_frame;
  std::optional<double> baseline_ms_per_frame;
  std::optional<double> wall_s;
};

struct SparseMapFigures {
  std::optional<int64_t> frontier_cells;
  std::optional<int64_t> frontier_cells_into_walls;
  std::optional<double> into_walls_rate;  // fraction; from the counts when absent
  std::optional<int64_t> true_frontier_edges;
  std::optional<int64_t> missed_unseen_floor;
  std::optional<int64_t> map_points;
};

struct ResultsFile {
  std::string suite;
  std::string version;
  std::string model;
  std::optional<int64_t> shard_index;  // 1-based
  std::optional<int64_t> shard_count;
  std::vector<RunEntry> runs;  // absent: none
  std::vector<MethodResults> methods;  // absent: none
  std::optional<ResultsTiming> timing;
  std::optional<SparseMapFigures> sparse_map;
};

// Parses results.json (what is required: scoring::Results).
Result<ResultsFile> ParseResults(const nlohmann::json& results);

struct TrackRecord {
  int64_t id = 0;
  std::optional<int64_t> first_frame;
  std::optional<int64_t> last_frame;
  int64_t edge_id = -1;   // -1: matched no ground-truth edge
  std::string edge_kind;  // "" when absent
  bool truth = false;     // frontier?
  std::optional<bool> filtering;  // decision of the filtering mode
  std::optional<bool> smoothing;  // decision of the smoothing mode
  std::optional<double> latency_frames;
  std::optional<double> latency_m;
  std::vector<double> frames;      // frame index per step
  std::vector<double> p_filtered;  // P(frontier) per step; empty or as long as frames
  std::vector<double> p_smoothed;  // empty or as long as frames; null entries are NaN
  std::vector<int> truth_at;       // 1, 0, -1 (not visible); empty or as long as frames
};

struct EdgeRecord {
  int64_t edge_id = -1;
  std::string edge_kind;
  bool truth = false;
  std::optional<bool> decision;
  std::optional<int64_t> last_frame;
};

struct RunMethod {
  std::string name;
  std::vector<TrackRecord> tracks;
  std::vector<EdgeRecord> edges;  // the sparse-map baseline's decisions per edge
  std::optional<int64_t> lines_visible;
  std::optional<int64_t> lines_matched;
  std::optional<double> floor_iou;
  std::optional<int64_t> frontier_cells;
  std::optional<int64_t> frontier_cells_into_walls;
  std::optional<int64_t> map_points;
};

struct OverlayRef {
  int64_t frame = 0;
  std::string file;  // relative to the run directory
};

struct RunFile {
  std::string name;
  std::string world;
  std::optional<int64_t> frames;
  std::optional<double> fps;
  std::string topdown;           // relative to the run directory; "" when absent
  std::string sparse_map_image;  // relative to the run directory; "" when absent
  std::vector<OverlayRef> overlays;
  std::vector<RunMethod> methods;
};

// Reads run.json at `path` (scoring::ReadRunRecordFile); per-step arrays
// must be empty or as long as `frames`. Errors start with `path`.
Result<RunFile> ReadRunFile(const std::string& path);

}  // namespace monofrontier::report
