#pragma once

// Bounds a suite's results are held to (DESIGN §5.9): `monofrontier suite
// --bounds FILE.yaml` (exit status 3 when one fails) and the ctest CI
// scenario tests state them in one format:
//
//   methods:
//     crf:                          # a method of the results (built-in or external)
//       mode: filtering             # optional: filtering (default) or smoothing
//       pooled:                     # optional: over every run of the suite
//         max_fp_rate: 9/75         # a fraction K/N or a number in [0, 1]
//         max_fn_rate: 0.81
//         min_line_recall: 0.5      # in [0, 1]
//         max_latency_m: 1.0        # maximum median latency, metres (>= 0)
//         max_latency_frames: 40    # maximum median latency, frames (>= 0)
//       every_cell: {...}           # optional: the same keys, for every cell
//       cells:                      # optional: one cell each, over every_cell
//         - {frontier_type: corridor, angle_deg: 0, distance_m: 2, max_fp_rate: 1/8}
//
// A rate over an empty denominator is 0; a line recall or latency that was
// not measured (null) is not checked. Cells named here that the results do
// not hold (a shard, --runs) are not checked; a method they do not hold is
// an error. Every error in the file is located like the world files':
//   "ci_bounds.yaml:4:20: methods.crf.pooled.max_fp_rate: must be a fraction
//    K/N or a number in [0, 1], got '9/0'".

#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "scoring/run_score.h"

namespace monofrontier::scoring {

struct RateLimit {
  double value = 1.0;  // in [0, 1]
  std::string text;    // as written ("9/75", "0.12")
};

struct BoundSet {
  std::optional<RateLimit> max_fp_rate, max_fn_rate;
  std::optional<double> min_line_recall, max_latency_m, max_latency_frames;
  bool empty() const;
};

struct CellBounds {
  std::string frontier_type;
  double angle_deg = 0, distance_m = 0;
  BoundSet bounds;
};

struct MethodBounds {
  std::string name;
  std::string mode = "filtering";  // "filtering" or "smoothing" (map methods: "map")
  std::optional<BoundSet> pooled, every_cell;
  std::vector<CellBounds> cells;
  std::string where;  // "<path>:<line>:<col>" of its key, for errors
};

struct Bounds {
  std::string path;
  std::vector<MethodBounds> methods;
};

Result<Bounds> LoadBounds(const std::string& path);

// One bound checked against one figure.
struct BoundCheck {
  std::string method;
  bool pooled = false;          // else a cell:
  std::string frontier_type;
  double angle_deg = 0, distance_m = 0;
  std::string what;             // "FP rate", "FN rate", "line recall", "median latency"
  std::string value_text;       // "2/8 = 25.0 %", "0.41 m"
  std::string limit_text;       // "<= 1/8 = 12.5 %"
  std::string by;               // how far outside: "12.5 points", "0.09 m" ("" when held)
  bool ok = true;
  // "crf, cell corridor 0° 2 m: FP rate 2/8 = 25.0 % violates <= 1/8 = 12.5 % (by 12.5 points)"
  std::string Message() const;
  // "pooled" or "corridor 0° 2 m"
  std::string Where() const;
};

// `bounds` for one method against that method's entry of the results (the
// one whose mode the bounds name); `pooled` false skips the pooled bounds
// (a shard or a subset of the runs).
std::vector<BoundCheck> CheckMethodBounds(const MethodBounds& bounds, const ResultsMethod& method,
                                          bool pooled);
// Every method of `bounds` against `results`. Error: a method (and mode)
// the results do not hold, located at its key.
Result<std::vector<BoundCheck>> CheckBounds(const Bounds& bounds, const Results& results,
                                            bool pooled);

}  // namespace monofrontier::scoring
