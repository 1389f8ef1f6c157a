#pragma once

// `monofrontier dataset` and `monofrontier oracle`: scenario runs rendered,
// sensed, labelled by the oracle and written in the dataset layout
// (dataset/dataset.h).

#include <optional>
#include <ostream>
#include <string>

#include "core/status.h"
#include "renderer/gl_context.h"

namespace monofrontier::tools {

struct DatasetCommandOptions {
  std::string input;                 // a scenario or a suite YAML file
  std::string out;                   // output folder; one sub-folder per run
  int jobs = 1;                      // parallel workers (one GL context each), 1..64
  bool resume = false;               // skip complete runs, redo partial ones
  renderer::GlBackend gl = renderer::GlBackend::kOsMesa;
  int max_frames = 0;                // > 0: stop each run after this many frames
  bool sensor_effects = true;        // false: force the "ideal" profile (benchmark)

  Status Check() const;
};
struct DatasetCommandResult {
  int runs = 0, skipped = 0, frames = 0;
  double seconds = 0.0;
  double frames_per_s = 0.0;
};
// Same input and seeds give byte-identical runs whatever `jobs`.
Result<DatasetCommandResult> RunDataset(const DatasetCommandOptions& options, std::ostream& log);

struct OracleCommandOptions {
  std::string scenario;              // a scenario YAML file
  std::optional<int> frame;          // frame to draw, >= 0; none: the last
  std::string out;                   // PNG file

  Status Check() const;
};
Status RunOracle(const OracleCommandOptions& options, std::ostream& log);

}  // namespace monofrontier::tools
