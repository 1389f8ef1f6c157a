#pragma once

// Training the CRF model (detector/crf_training.h) on dataset runs with
// ground truth: what `monofrontier train` runs once a suite is rendered.
//  1. Data: stages 1-4 of the detector (untrained model) over every run;
//     each ended track becomes a TrainingSequence whose per-step labels are
//     the oracle edge labels carried to each frame (scoring::TrackTruth on
//     the run's edges.jsonl).
//  2. The cues' separability: AUC of frontier vs non-frontier per step.
//  3. The fit options from the data: histogram ranges covering 98 % of the
//     valid |z1| and |z2|, and the lambdas by exhaustive search on the
//     class-balanced per-track accuracy (the paper's decision).
//  4. detector::FitCrf, then the training-set FP/FN of the fitted model.
// Lives beside the detector but apart from it: it reads the dataset layer
// and the scoring's matching, which detector/ may not.

#include <ostream>
#include <string>
#include <vector>

#include "core/status.h"
#include "detector/crf_training.h"
#include "detector/detector.h"

namespace monofrontier::training {

struct TrainingOptions {
  // Dataset run folders (rgb.txt, odometry, calibration.yaml, edges.jsonl).
  std::vector<std::string> runs;
  // The detector the model is trained for (its flow method, its decision
  // threshold); stages 1-4 run with detector::DefaultUntrainedModel().
  detector::DetectorOptions detector;
  int max_frames = 0;  // > 0: the first N frames of each run; else all

  // Ok, or "train: <what>".
  Status Check() const;
};

// Filtering decisions at each sequence's last step against its last label.
struct TrainingSetScore {
  int fp = 0, fn = 0, positives = 0, negatives = 0;
};

struct TrainingResult {
  detector::CrfFitReport report;  // report.model: the fitted model
  int runs = 0;
  int tracks = 0;                 // training sequences
  TrainingSetScore training_set;
};

// Step 1. Progress on stderr. Errors name the run (and frame).
Result<std::vector<detector::TrainingSequence>> CollectTrainingSequences(
    const TrainingOptions& options);

// Step 2: the AUC of frontier vs non-frontier over the valid steps of
// `cue(observation)` (non-finite values left out; ties share ranks): 0.5 =
// no information, < 0.5 informative with the opposite sign; 0.5 when either
// class has no step.
double CueAuc(const std::vector<detector::TrainingSequence>& sequences,
              double (*cue)(const detector::Observation&));

// Step 3. `decision_threshold`: the detector's frontier threshold.
detector::CrfFitOptions FitOptionsFor(const std::vector<detector::TrainingSequence>& sequences,
                                      double decision_threshold);

// The training-set FP/FN of `model` (step 4).
TrainingSetScore ScoreTrainingSet(const detector::CrfModel& model,
                                  const std::vector<detector::TrainingSequence>& sequences,
                                  double decision_threshold);

// Steps 1-4; writes the cue AUC line ("train: cue AUC: z1 ..., |z1| ...,
// z2 ..., |z2| ...") to `log`.
Result<TrainingResult> TrainCrf(const TrainingOptions& options, std::ostream& log);

}  // namespace monofrontier::training
