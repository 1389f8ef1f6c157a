#pragma once

// Training the CRF model from rendered dataset runs: what `monofrontier
// train` runs (DESIGN §2.6, §6.4). Stages 1-4 of the detector run with
// detector::DefaultUntrainedModel() on every run (images and odometry only);
// each ended track is matched to the oracle's edges of edges.jsonl
// (scoring::TrackTruth) for its per-step labels; the runs are split
// deterministically by name into train and validation
// (detector::IsValidationRun); detector::FitCrf fits on train only; both
// sets' per-track decisions and every cue's per-step AUC on train are
// reported. No simulation or GL code: the runs are read from disk
// (tests/architecture_test.cc).

#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"
#include "detector/crf_training.h"
#include "detector/detector.h"

namespace monofrontier::training {

struct TrainingOptions {
  // Dataset run folders (rgb.txt, odometry, calibration.yaml, edges.jsonl).
  std::vector<std::string> runs;
  // Or (when non-empty, instead of `runs`): sequence files of
  // training/sequences_file.h, one per run, the run named by the file's
  // stem: what a rung of the oracle ladder observed (`monofrontier suite
  // --sequences-out`). The detector's stages are then not run.
  std::vector<std::string> sequence_files;
  // The detector the model is trained for (its flow method, its decision
  // threshold); stages 1-4 run with detector::DefaultUntrainedModel().
  detector::DetectorOptions detector;
  int max_frames = 0;  // > 0: the first N frames of each run; else all
  // The fit (features, bins, L2, ...); its decision_threshold is replaced
  // by the detector's frontier_threshold.
  detector::CrfFitOptions fit;
  // Fraction of the runs held out for validation, [0, 1): a run goes to
  // validation when detector::IsValidationRun(folder name, fraction).
  // Default 0.25.
  double validation_fraction = 0.25;
  // Or, when validation_folds > 0 (2..100): the runs of fold
  // validation_fold (1..validation_folds) of detector::IsValidationFold
  // are the validation set, for k-fold cross-validation; the fraction is
  // then not used. Fold 4 of 4 is the default split. Default 0 (off).
  int validation_fold = 0;
  int validation_folds = 0;
  // Runs whose stages 1-4 run at once, >= 1 (one detector per worker thread,
  // OpenCV itself on one thread, as in the harness: the observations are the
  // same bytes for any value and on any host). Default 1.
  int jobs = 1;
  // When non-empty (with `runs`): every run's labelled sequences are also
  // written, atomically, to <sequences_out>/<run folder name>.jsonl in the
  // format of training/sequences_file.h, so that later fits (other features,
  // --track-weighting, hyper-parameters) read them with `train --sequences`
  // instead of running the detector again.
  std::string sequences_out;

  // Ok, or "train: <what>" (the fit's own errors as "train: --features...").
  Status Check() const;
};

struct TrainingResult {
  detector::CrfFitReport report;  // report.model: the fitted model
  int train_runs = 0, validation_runs = 0;
  int train_tracks = 0, validation_tracks = 0;
  // Filtering decisions at each track's last step against its last label.
  detector::TrackDecisions train, validation;
  // Per-step AUC of every ObservationCues() cue on the training set, with
  // the number of steps where it was measured.
  struct Cue {
    std::string name;
    double auc = 0.5;
    long steps = 0;
  };
  std::vector<Cue> cue_auc;
  // The validation decisions per group of runs (RunGroup of the run's
  // name), in name order.
  std::vector<std::pair<std::string, detector::TrackDecisions>> validation_by_group;
};

// The group a run belongs to in the per-group figures: its world (the name
// up to "_a<digit>", the scenario's approach angle) and, when the name ends
// in "_sensor-<profile>", that profile in parentheses:
// "corridor_a10_d2.5_s10002_sensor-kinect_v1" -> "corridor (kinect_v1)",
// "door_a0_d2_s10000" -> "door"; a name without the angle is its own group.
std::string RunGroup(const std::string& run_name);

// Stages 1-4 over `runs` with labels from their edges.jsonl: one sequence
// per ended track, in the order of `runs` and, within a run, of the tracks'
// ends, whatever `jobs` (>= 1 runs at once, OpenCV on one thread). With a
// non-empty `sequences_out` each run's sequences are also written to
// <sequences_out>/<run folder name>.jsonl (track ids kept). Errors name the
// run or frame.
// `run_sizes` (optional) gets the number of sequences of each run, in run
// order (the result holds them run after run).
Result<std::vector<detector::TrainingSequence>> CollectTrainingSequences(
    const std::vector<std::string>& runs, const detector::DetectorOptions& detector,
    int max_frames, int jobs = 1, const std::string& sequences_out = "",
    std::vector<size_t>* run_sizes = nullptr);

// The whole training; `log` gets the progress, the AUCs and the fit's report.
Result<TrainingResult> TrainCrf(const TrainingOptions& options, std::ostream& log);

}  // namespace monofrontier::training
