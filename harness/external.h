#pragma once

// External methods (DESIGN §5.9): anyone's frontier detector, run as a
// program on each run and scored exactly like a built-in track method.
//
// For each run the harness writes the run's frames in the dataset layout
// with only what a robot has (dataset::DatasetContent::kRobot: images, the
// noisy odometry, calibration and mount) into
//   OUT/external/<run name>/<NAME>/dataset/
// runs COMMAND, split into words without a shell, with {dataset} and {out}
// replaced by that folder and by OUT/external/<run name>/<NAME>/out/, in
// OUT/external/<run name>/<NAME>/ as its working folder, with a time limit;
// keeps its stdout and stderr beside the run's results as
//   OUT/runs/<run name>/<NAME>.stdout.txt, <NAME>.stderr.txt
// and reads {out}/tracks.jsonl (scoring/tracks_file.h) once it has exited
// with status 0. A non-zero exit, a signal, the time limit, a missing or
// malformed tracks.jsonl or a frame index out of range fail the run for
// that method (scoring::MethodRecord::failure holds why); nothing else
// stops. The working folder is removed afterwards unless `keep` is set.

#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "harness/method_runner.h"

namespace monofrontier::harness {

struct ExternalMethod {
  std::string name;     // [A-Za-z0-9_.-]+, not a built-in method's name
  std::string command;  // words; {dataset} and {out} are substituted
};

// "NAME=COMMAND". Errors: `--external: expected NAME=COMMAND, got "..."`,
// `--external NAME: name must be letters, digits, '_', '-' or '.'`, the
// command's split error (`--external x: unterminated ' quote`).
Result<ExternalMethod> ParseExternalMethod(const std::string& flag);

struct ExternalRunOptions {
  double timeout_s = 600.0;  // per run, seconds, > 0
  bool keep = false;         // keep the working folder
  std::string work_dir;      // OUT/external/<run name>/<NAME>
  std::string results_dir;   // OUT/runs/<run name> (stdout and stderr files)
};

Result<std::unique_ptr<MethodRunner>> CreateExternalRunner(const ExternalMethod& method,
                                                           const ExternalRunOptions& options,
                                                           const scenarios::Scenario& scenario,
                                                           const oracle::Oracle& oracle);

}  // namespace monofrontier::harness
