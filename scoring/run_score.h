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
  std::string name;                 // a scoring::Methods() name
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
  // Scored on the oracle's edges (`edges`) rather than per track.
  bool edge_method() const { return IsMapMethod(name); }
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

nlohmann::json RunRecordToJson(const RunRecord& run);
// Drops the per-frame series of every track (frames, probabilities, labels),
// keeping what AggregateResults needs: memory flat in the number of runs.
void StripSeries(RunRecord* run);
// `where` names the file for errors ("out/runs/x/run.json").
Result<RunRecord> RunRecordFromJson(const nlohmann::json& j, const std::string& where);

struct ResultsMeta {
  std::string suite, version, model;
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
