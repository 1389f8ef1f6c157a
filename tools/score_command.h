#pragma once

// `monofrontier score`: any tracks.jsonl (scoring/tracks_file.h) scored
// against an exported dataset's own ground truth (edges.jsonl,
// groundtruth.txt), exactly as the harness scores a track method, into the
// same results.json (DESIGN §5.9).

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace monofrontier::tools {

struct ScoreCommandOptions {
  std::string dataset;          // a run folder written by `monofrontier dataset`
  std::string tracks;           // tracks.jsonl
  std::string out;              // results.json and runs/<name>/run.json here; "" = none
  std::string name = "tracks";  // the method's name in the results

  Status Check() const;
};

// The results.json content. Errors: the dataset's (no edges.jsonl: "has no
// edges.jsonl (ground truth); export it with `monofrontier dataset`"), the
// tracks file's (file and line).
Result<nlohmann::json> RunScore(const ScoreCommandOptions& options, std::ostream& log);

}  // namespace monofrontier::tools
