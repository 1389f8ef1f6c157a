#pragma once

// `monofrontier detect`, `train` and `bench detect`: the CRF frontier
// detector on datasets, videos or image folders; fitting its model on a
// training suite; its per-stage timing.

#include <ostream>
#include <string>

#include "core/status.h"
#include "detector/crf_training.h"
#include "detector/detector.h"

namespace monofrontier::tools {

struct DetectCommandOptions {
  // Exactly one input: a dataset folder (rgb.txt + odometry + calibration.yaml),
  // a video file, or an image glob (with --odometry and --calibration).
  std::string dataset;
  std::string video;
  std::string images;            // e.g. "frames/*.png", sorted by name
  std::string odometry;          // TUM pose file (video/images; dataset: overrides odometry.txt)
  std::string calibration;       // calibration.yaml (video/images)
  double fps = 0.0;              // video/images timestamps when names carry none; 0 = calibration's
  double max_odometry_gap_s = 0.1;
  std::string model;             // CRF model; default detector/models/default.yaml
  std::string out = "out/detect";
  std::string flow = "dis";      // dis | deepflow | dualtvl1 | farneback
  bool base_triangulation = false;  // DetectorOptions::base.enabled
  bool clip_windows = false;  // DetectorOptions::observations.clip_at_neighbours
  bool faint_lines = false;   // DetectorOptions::lines.vedge_faint_rows = 4
  bool overlays = true;          // overlay PNGs and overlay.avi
  bool show_floor = false;       // tint the overlays by the segmenter's P(floor)
  int max_frames = 0;            // > 0: stop after N frames
  // OpenCV threads: 1 (default) gives the same tracks on every host, as the
  // harness's crf (so `detect` as an external method matches it, DESIGN
  // §5.9); 0 = OpenCV's default.
  int opencv_threads = 1;

  Status Check() const;
};
struct DetectSummary {
  int frames = 0, tracks = 0, frontier_tracks = 0;
  double ms_per_frame_median = 0.0;
};
Result<DetectSummary> RunDetect(const DetectCommandOptions& options, std::ostream& log);

struct TrainCommandOptions {
  std::string input;             // a suite/scenario YAML (rendered into `data`) or dataset folder(s)
  std::string out;               // model YAML to write
  std::string data = "out/train_data";  // where a suite is rendered (reused with --resume)
  int jobs = 1;
  int max_frames = 0;
  std::string flow = "dis";
  bool base_triangulation = false;  // DetectorOptions::base.enabled
  bool clip_windows = false;  // DetectorOptions::observations.clip_at_neighbours
  bool faint_lines = false;   // DetectorOptions::lines.vedge_faint_rows = 4
  // The model's features, ObservationCues() names (--features a,b,c);
  // empty = every cue.
  std::vector<std::string> features;
  // Fraction of the runs held out for validation, [0, 1): a run goes to
  // validation when its name's FNV-1a hash falls in the last fraction
  // (detector::IsValidationRun). Default 0.25.
  double validation_fraction = 0.25;
  // "K/N": fold K of N (detector::IsValidationFold) is the validation set
  // instead (k-fold cross-validation); empty = the fraction.
  std::string validation_fold;
  // `input` is a folder of sequence files (*.jsonl, training/sequences_file.h,
  // one per run: `monofrontier suite --sequences-out`), fitted as they are.
  bool sequences = false;
  bool track_weighting = false;  // CrfFitOptions::track_weighting
  // CrfFitOptions::bins and l2_weight (checked by the fit: "train: --bins: ...").
  int bins = detector::CrfFitOptions{}.bins;
  double l2_weight = detector::CrfFitOptions{}.l2_weight;
  // CrfFitOptions::lambda_steps ("train: --lambda-steps[i]: ..."); empty: one
  // lambda per feature.
  std::vector<int> lambda_steps;
  // Also write every run's labelled sequences to DIR/<run>.jsonl
  // (TrainingOptions::sequences_out), the input of a later `--sequences` fit.
  std::string sequences_out;
  std::string command_line;      // recorded in the model header

  Status Check() const;
};
Status RunTrain(const TrainCommandOptions& options, std::ostream& log);
// Parses --validation-fold "K/N" (2 <= N <= 100, 1 <= K <= N); the error
// quotes the text.
Status ParseValidationFold(const std::string& text, int* fold, int* folds);

struct BenchDetectOptions {
  std::string dataset;
  std::string flow = "dis";
  int frames = 0;                // 0 = all frames of the dataset
  std::string model;
  int repeat = 1;                // play the frames this many times (a long stream;
                                 // resident memory is printed every 1000 frames)

  Status Check() const;
};
// Prints per-stage medians and, last, "ms_per_frame=<median total>".
Result<double> RunBenchDetect(const BenchDetectOptions& options, std::ostream& log);

// The soak benchmark (README "Soak"): `frames` frames through one detector,
// the dataset's frames played again and again; prints resident memory and
// open file descriptors at the start, every 5000 frames and at the end.
// Not a timed test: both must stay flat over the run.
struct BenchSoakOptions {
  std::string dataset;
  std::string flow = "dis";
  long long frames = 50000;  // >= 1
  std::string model;

  Status Check() const;
};
struct SoakReport {
  long long frames = 0;
  double resident_start_mb = 0.0;   // after the detector's first frame
  double resident_end_mb = 0.0;
  int open_fds_start = 0;
  int open_fds_end = 0;
};
Result<SoakReport> RunBenchSoak(const BenchSoakOptions& options, std::ostream& log);

// The shipped model's path (source tree, injected by CMake).
std::string DefaultModelPath();

}  // namespace monofrontier::tools
