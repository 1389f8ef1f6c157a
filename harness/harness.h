#pragma once

// The harness (DESIGN §1.2, §5): scenario runs driven through the real
// renderer, the oracle and the detectors; every run scored; the suite
// aggregated into results.json and reported as table.md and report.html.
//
// Output folder (format: harness/README.md):
//   OUT/results.json                 scoring::AggregateResults of the runs
//   OUT/table.md, OUT/report.html    report::WriteReports
//   OUT/runs/<run name>/run.json     scoring::RunRecordToJson
//   OUT/runs/<run name>/topdown.png  the oracle's plan at the last frame
//   OUT/runs/<run name>/overlay_NNNN.jpg  detector lines and true edges
// Every file is written atomically. Same input, options and seeds give
// byte-identical run.json and results.json whatever `jobs`, apart from the
// "timing" objects (wall-clock measurements).
//
// Methods (`methods`): the names of scoring::Methods() (scoring/methods.h),
// which says what each is; harness/method_runner.cc builds them. External
// methods (`externals`) are programs run on an export of each run
// (harness/external.h); a run they fail on is recorded, not fatal.
// The detector is fed the rendered images and the noisy odometry only.

#include <ostream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/status.h"
#include "harness/external.h"
#include "renderer/gl_context.h"
#include "scenarios/suite.h"
#include "scoring/methods.h"
#include "scoring/run_score.h"

namespace monofrontier::harness {

struct HarnessOptions {
  std::string input;                      // scenario or suite YAML
  std::string out;                        // output folder
  // scoring::Methods() names, no repeats; default the shipped crf.
  std::vector<std::string> methods{scoring::kShippedMethod};
  int jobs = 1;                           // parallel workers (one GL context each), 1..64
  int shard_index = 1, shard_count = 1;   // run the K-th (1-based) of N slices
  renderer::GlBackend gl = renderer::GlBackend::kOsMesa;
  std::vector<std::string> runs;          // only these run names (empty = all); each must exist
  int max_frames = 0;                     // > 0: stop each run after N frames
  int label_version = 2;                  // oracle labels (DESIGN §4): 2 occlusion frontiers, 1 the old rule
  std::string model;                      // CRF model YAML; "" = the shipped model
  // Per-method models (--method-model NAME=FILE): a crf method listed here
  // uses its own model instead of `model`, e.g. a ladder rung fitted on
  // what that rung observes (DESIGN §5.7). Each name must be in `methods`.
  std::map<std::string, std::string> method_models;
  // When non-empty, every track method writes what its tracks observed,
  // with the label carried to each frame, as training sequences
  // (training/sequences_file.h) to <sequences_out>/<method>/<run>.jsonl,
  // <run> the run's name after the suite's: the input of `monofrontier
  // train --sequences`.
  std::string sequences_out;
  int overlays = 3;                       // overlay frames per run, 0..10; default 3
  bool reports = true;                    // write table.md and report.html
  bool progress = true;                   // progress bar on stderr
  // External methods (DESIGN §5.9, harness/external.h), scored after
  // `methods`; names unique and unlike every built-in method's.
  std::vector<ExternalMethod> externals;
  double external_timeout_s = 600.0;      // per run and external method, seconds, > 0
  bool keep_external = false;             // keep OUT/external/ (the exported datasets)

  Status Check() const;
};

struct HarnessSummary {
  int runs = 0, frames = 0;
  double wall_s = 0.0;
  nlohmann::json results;  // what results.json holds
};

// Runs the (shard's) runs of `input`, writes the output folder.
Result<HarnessSummary> RunHarness(const HarnessOptions& options, std::ostream& log);

// "K/N" with 1 <= K <= N: the K-th slice holds runs i (0-based, suite
// order) with i % N == K - 1. Error: "--shard: expected K/N with
// 1 <= K <= N, got \"...\"".
Status ParseShard(const std::string& text, int* index, int* count);

struct MergeOptions {
  std::vector<std::string> inputs;  // output folders of `suite` (shards)
  std::string out;                  // merged folder (may be one of the inputs)
  bool reports = true;
  Status Check() const;
};
// Reads every input's results.json and run.json files, copies the run
// folders into `out` and writes results.json (and reports) for all runs, as
// if one unsharded `suite` had run. Errors: a run present in two inputs,
// inputs from different suites, unreadable files (naming them).
Result<nlohmann::json> MergeResults(const MergeOptions& options, std::ostream& log);

// The cell label of a run: its frontier type (the suite cell's
// `frontier_type` or `scenario` key, else the scenario's), followed by
// " <axis>-<value>" for every other matrix axis except angle, distance and
// seed, e.g. "door speed-0.5" in the stress suite.
std::string CellLabel(const scenarios::SuiteRun& run);

// The matrix cell of a run into `record`: frontier type (CellLabel),
// scripted approach angle and distance (0 for other trajectories), seed, fps.
void RunCell(const scenarios::SuiteRun& run, scoring::RunRecord* record);

// The shipped model (source tree, injected by CMake).
std::string DefaultModelPath();

}  // namespace monofrontier::harness
