#pragma once

// Scores of one scenario run and their aggregation into the paper's cells
// (DESIGN §5). A run is scored per method into a RunRecord; RunRecords are
// written as run.json and read back, and results.json is a pure function of
// the RunRecords sorted by name, so merged shards equal the unsharded run.
//
// Per-track decisions (DESIGN §5):
//  - truth: the label of the track's edge (the edge it matched most often) at
//    the track's last frame; a track that never matched is a negative.
//  - filtering: the filtered label at the track's last frame.
//  - smoothing: the smoothed marginals' label at the majority of the track's
//    frames (an offline decision over the whole track; at the last frame the
//    smoothed marginal equals the filtered one, so the last frame alone would
//    repeat the filtering decision). A tie takes the last frame's label.
//  - latency (tracks whose truth is frontier and whose filtering decision is
//    right): frames and metres driven from the first sight of the track's
//    edge (the first frame the oracle saw it, which may precede the track's
//    birth) to the first frame from which every filtered label is frontier.
// Per-frame rates count every frame of every reported track against the
// edge label carried to that frame (TrackTruth::Labels).
// Line recall: per frame, the visible ground-truth edges at least
// `min_edge_height_px` tall in the image that some detected line matches.
// Floor IoU: sum over frames of |detector floor ∩ true floor| over the sum of
// |∪|, at the detector's floor-probability resolution.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/edge_kind.h"
#include "core/status.h"
#include "detector/detector.h"
#include "scoring/matching.h"
#include "scoring/methods.h"

namespace monofrontier::scoring {

// Wilson score interval for k successes in n trials; [0, 0] when n == 0.
// z = 1.959964 gives 95 %.
std::pair<double, double> WilsonInterval(int k, int n, double z = 1.959964);

struct TrackRecord {
  int id = 0;
  int first_frame = 0, last_frame = 0;
  int edge_id = -1;               // -1: never matched
  std::optional<EdgeKind> edge_kind;  // none when unmatched ("" in run.json)
  bool truth = false;
  bool truth_alt = false;         // truth under the oracle's other label version
  int matched_frames = 0;         // frames matched to edge_id (purity = this / frames)
  bool filtering = false;         // decision of the filter at the last frame
  bool smoothing = false;         // majority of smoothed labels
  std::optional<int> latency_frames;
  std::optional<double> latency_m;
  std::vector<int> frames;
  // frames.size(), kept when the series are stripped (StripSeries): a
  // re-identified track has a gap, so last - first + 1 overcounts it.
  int frame_count = 0;
  std::vector<double> p_filtered, p_smoothed;
  std::vector<int> truth_at;      // edge label per frame: 1, 0, or -1 when not visible
  std::vector<int> labels;        // carried-forward labels (per-frame rates), 0/1
  // Per-frame counts against `labels` (kept when the series are stripped).
  struct FrameCounts {
    int pos = 0, neg = 0, fp = 0, fn = 0;
  };
  FrameCounts frames_filtering, frames_smoothing;
};

// Baseline decisions on the oracle's edges (no line detector involved).
struct EdgeDecision {
  int edge_id = 0;
  EdgeKind edge_kind = EdgeKind::kConvexCorner;
  bool truth = false;       // oracle label at the edge's last visible frame
  bool decision = false;    // the method's label at that frame
  int last_frame = 0;
};

// Per-step values of one cue split by the step's label (the track's edge
// label carried to that frame), on fixed bins: enough to pool runs and
// compute the per-step AUC (DESIGN §5.7) without keeping every value.
struct CueHistogram {
  static constexpr int kBins = 400;
  std::string name;
  double lo = -1.0, hi = 1.0;       // values outside are clamped to the end bins
  std::vector<long> pos, neg;       // kBins counts each (empty = nothing added)
  void Add(double value, bool frontier);
  // P(value of a frontier step > value of a non-frontier step), ties count
  // half (within a bin); 0.5 when a class is empty.
  double Auc() const;
  long Steps() const;
};

struct MethodRecord {
  std::string name;                 // a scoring::Methods() name or an external method's
  // Why the method failed on this run (external methods, DESIGN §5.9);
  // empty when it ran. A failed record holds nothing else and is not scored.
  std::string failure;
  std::vector<TrackRecord> tracks;  // track methods
  std::vector<EdgeDecision> edges;  // edge methods (sparse_map)
  long lines_visible = 0, lines_matched = 0;
  double floor_intersection = 0, floor_union = 0;  // pixels, summed over frames
  // sparse_map figures (zero for others).
  long frontier_cells = 0, frontier_cells_into_walls = 0;
  long true_frontier_edges = 0, missed_unseen_floor = 0;
  long map_points = 0;
  long map_points_walls = 0;  // within 0.15 m of an obstacle, above 5 cm
  long map_points_floor = 0;  // within 5 cm of the floor plane
  double ms_per_frame = 0.0;        // time inside the method (wall clock)
  std::vector<CueHistogram> cues;   // track methods: per-step cue values by label
  // Track methods: per frontier edge (an edge labelled frontier in some
  // frame where it is visible and at least kRecallMinEdgeHeightPx tall), in
  // edge id order, the share of those tall visible frames covered by its
  // longest-covering track (DESIGN §5.4, continuity).
  std::vector<double> edge_continuity;
  // Scored on the oracle's edges (`edges`) rather than per track.
  bool edge_method() const { return IsMapMethod(name); }
  // floor_intersection / floor_union rounded to 1e-9 as run.json holds it;
  // nullopt when the union is empty.
  std::optional<double> FloorIou() const;
};

struct RunTiming {
  double render_ms_per_frame = 0, oracle_ms_per_frame = 0, detect_ms_per_frame = 0,
         baseline_ms_per_frame = 0, wall_s = 0;
};

struct RunRecord {
  std::string name;
  std::string frontier_type;
  double angle_deg = 0, distance_m = 0;
  long long seed = 0;
  int frames = 0;
  double fps = 0;
  std::string world;
  std::vector<MethodRecord> methods;
  RunTiming timing;
  // Picture files in the run folder.
  std::string topdown, sparse_map_image;
  std::vector<std::pair<int, std::string>> overlays;  // frame, file
};

// Scores one ended track. `path_m[f]` = metres driven (true poses) up to frame f.
TrackRecord ScoreTrack(const detector::TrackHistory& history, const TrackTruth& truth,
                       const std::vector<double>& path_m, double threshold);

// run.json is defined once, by these to_json/from_json pairs: the harness
// writes it, the merge and the report read it. Every field is required
// except sparse_map_image and the latencies (null when absent); the
// probabilities may be null (NaN); per-step series are empty or as long as
// `frames`. Numbers are rounded to 1e-9 where written. Optional when read
// (files written before they existed): a track's truth_alt (default: truth)
// and matched_frames (default 0), a track method's cues (default none).
// Edge kinds are written by name (EdgeKindName; "" for an unmatched track).
void to_json(nlohmann::json& j, const CueHistogram& c);
void from_json(const nlohmann::json& j, CueHistogram& c);
void to_json(nlohmann::json& j, const TrackRecord& t);
void from_json(const nlohmann::json& j, TrackRecord& t);
void to_json(nlohmann::json& j, const EdgeDecision& e);
void from_json(const nlohmann::json& j, EdgeDecision& e);
void to_json(nlohmann::json& j, const MethodRecord& m);
void from_json(const nlohmann::json& j, MethodRecord& m);
void to_json(nlohmann::json& j, const RunTiming& t);
void from_json(const nlohmann::json& j, RunTiming& t);
void to_json(nlohmann::json& j, const RunRecord& run);
void from_json(const nlohmann::json& j, RunRecord& run);

nlohmann::json RunRecordToJson(const RunRecord& run);
// Drops the per-frame series of every track (frames, probabilities, labels),
// keeping what AggregateResults needs: memory flat in the number of runs.
void StripSeries(RunRecord* run);
// `where` names the file for errors ("out/runs/x/run.json: methods[0].name:
// missing (required)"); empty: the message starts with the field.
Result<RunRecord> RunRecordFromJson(const nlohmann::json& j, const std::string& where);

// The one reader of the harness's JSON files (results.json, run.json) for
// every program that reads them back (report, merge). ParseJsonText parses
// `text` read from `path`: nesting deeper than kMaxJsonDepth is refused
// before parsing (DESIGN §8.3), and a syntax error names the file and the
// position ("out/results.json: parse error at line 3, column 1: ...").
Result<nlohmann::json> ParseJsonText(const std::string& text, const std::string& path);
// The file at `path` (ReadFile: its size limit and the system's reason)
// through ParseJsonText.
Result<nlohmann::json> ReadJsonFile(const std::string& path);
// run.json at `path`: ReadJsonFile, then RunRecordFromJson(j, path).
Result<RunRecord> ReadRunRecordFile(const std::string& path);

// results.json is defined once, by the structs and to_json/from_json pairs
// below: AggregateResults writes it and the report reads it. Readers need
// only methods[i].name and .cells, each cell's frontier_type, angle_deg,
// distance_m, tracks_pos, tracks_neg, fp and fn (the same counts in totals),
// and runs[i].name; whatever else is absent (or null) is nullopt. Counts must
// lie in [0, their denominator]. Extra fields are ignored.
// Track methods' counts under the oracle's other label version, and how
// many track labels it changes ("alt_labels").
struct AltLabels {
  long long tracks_pos = 0, tracks_neg = 0, fp = 0, fn = 0;
  double fp_rate = 0, fn_rate = 0;
  long long labels_differ = 0;
};

struct CellCounts {
  std::optional<long long> runs;
  long long tracks_pos = 0, tracks_neg = 0, fp = 0, fn = 0;
  std::optional<double> fp_rate, fn_rate;
  std::optional<std::vector<double>> fp_ci95, fn_ci95;            // [low, high]
  std::optional<double> latency_frames_median, latency_m_median;  // written as null if none
  // Track methods.
  std::optional<long long> frames_pos, frames_neg, frame_fp, frame_fn;
  std::optional<double> frame_fp_rate, frame_fn_rate;
  std::optional<long long> lines_visible, lines_matched;
  std::optional<double> line_recall, floor_iou;  // written as null if none
  std::optional<double> track_purity;            // written as null if none
  // Median edge continuity over the frontier edges, and their number.
  std::optional<double> continuity_median;       // written as null if none
  std::optional<long long> continuity_edges;
  std::optional<AltLabels> alt_labels;           // under the oracle's other label version
  // Runs of the cell on which the method failed (not counted above).
  std::optional<long long> failed_runs;
  // Edge methods (sparse_map).
  std::optional<long long> frontier_cells, frontier_cells_into_walls;
  std::optional<double> into_walls_rate;
  std::optional<long long> true_frontier_edges, missed_unseen_floor, map_points, map_points_walls,
      map_points_floor;
  // Which of the two groups the cell has (not a field: read as "has
  // frontier_cells").
  bool edge_method = false;
};

struct ResultsCell {
  std::string frontier_type;
  double angle_deg = 0, distance_m = 0;
  CellCounts counts;  // flattened into the cell's object
};

// One cue's per-step AUC pooled over the runs ("cue_auc": {name: {auc, steps}}).
struct CueAuc {
  double auc = 0.5;
  long long steps = 0;
};

// A run on which a method failed, and why (external methods).
struct RunFailure {
  std::string run, reason;
};

struct ResultsMethod {
  std::string name;
  std::string mode;  // "filtering", "smoothing", "map"; "" when absent
  std::vector<ResultsCell> cells;
  std::optional<CellCounts> totals;
  std::optional<std::map<std::string, CueAuc>> cue_auc;  // track methods
  std::optional<double> ms_per_frame;
  std::optional<std::vector<RunFailure>> failures;  // written when any run failed
};

struct ResultsRun {
  std::string name;
  std::string dir;            // "" when absent (readers use RunDirName)
  std::string frontier_type;  // "" when absent
  std::optional<double> angle_deg, distance_m;
  std::optional<long long> seed, frames;
};

struct ResultsTiming {
  std::optional<long long> frames;
  std::optional<double> render_ms_per_frame, oracle_ms_per_frame, detect_ms_per_frame,
      baseline_ms_per_frame, wall_s;
};

// The sparse map's totals, repeated at the top level.
struct SparseMapTotals {
  std::optional<long long> frontier_cells, frontier_cells_into_walls;
  std::optional<double> into_walls_rate;
  std::optional<long long> true_frontier_edges, missed_unseen_floor, map_points, map_points_walls,
      map_points_floor;
};

// "oracle_labels": the label version the tracks' truth uses and the other one
// (truth_alt, alt_labels).
struct OracleLabels {
  long long version = 2, alt_version = 1;
};

struct Results {
  std::string suite, version, model;                  // "" when absent
  // "method_models": {"crf_oracle_all": "FILE", ...}, only when given.
  std::optional<std::map<std::string, std::string>> method_models;
  std::optional<long long> shard_index, shard_count;  // "shard": {"index", "count"}
  std::optional<std::vector<std::string>> methods_requested;
  std::optional<long long> max_frames, opencv_threads;
  std::optional<OracleLabels> oracle_labels;
  std::vector<ResultsRun> runs;
  std::vector<ResultsMethod> methods;
  std::optional<SparseMapTotals> sparse_map;
  std::optional<ResultsTiming> timing;
};

void to_json(nlohmann::json& j, const AltLabels& a);
void from_json(const nlohmann::json& j, AltLabels& a);
void to_json(nlohmann::json& j, const RunFailure& f);
void from_json(const nlohmann::json& j, RunFailure& f);
void to_json(nlohmann::json& j, const CueAuc& c);
void from_json(const nlohmann::json& j, CueAuc& c);
void to_json(nlohmann::json& j, const OracleLabels& o);
void from_json(const nlohmann::json& j, OracleLabels& o);
void to_json(nlohmann::json& j, const CellCounts& c);
void from_json(const nlohmann::json& j, CellCounts& c);
void to_json(nlohmann::json& j, const ResultsCell& c);
void from_json(const nlohmann::json& j, ResultsCell& c);
void to_json(nlohmann::json& j, const ResultsMethod& m);
void from_json(const nlohmann::json& j, ResultsMethod& m);
void to_json(nlohmann::json& j, const ResultsRun& r);
void from_json(const nlohmann::json& j, ResultsRun& r);
void to_json(nlohmann::json& j, const ResultsTiming& t);
void from_json(const nlohmann::json& j, ResultsTiming& t);
void to_json(nlohmann::json& j, const SparseMapTotals& s);
void from_json(const nlohmann::json& j, SparseMapTotals& s);
void to_json(nlohmann::json& j, const Results& r);
void from_json(const nlohmann::json& j, Results& r);

// Reads results.json; errors start with the field ("methods[0].cells[2].fp:
// expected an integer, got "2"), or are "expected a JSON object".
Result<Results> ResultsFromJson(const nlohmann::json& j);

struct ResultsMeta {
  std::string suite, version, model;
  std::map<std::string, std::string> method_models;  // --method-model NAME=FILE
  std::vector<std::string> methods;  // as asked for (--methods)
  int max_frames = 0;
  int label_version = 2;  // the oracle's label version the tracks' truth uses
  int opencv_threads = 1;
  int shard_index = 1, shard_count = 1;
  double wall_s = 0;  // whole command
};
// results.json from runs (any order; sorted by name inside). Cells ordered
// by frontier type (corridor, door, desk as in the paper, then others
// alphabetically), then angle, then distance.
nlohmann::json AggregateResults(std::vector<RunRecord> runs, const ResultsMeta& meta);

// Folder of a run's files relative to the output directory: "runs/<name>".
std::string RunDirName(const std::string& run_name);

}  // namespace monofrontier::scoring
