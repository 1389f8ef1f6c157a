#pragma once

// One method (scoring/methods.h) over one run: fed frame by frame with
// what a robot would have (the image and the noisy odometry) plus, for
// scoring only, the oracle's edges of the frame; scored at the end.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/status.h"
#include "dataset/dataset.h"
#include "detector/crf_model.h"
#include "detector/crf_training.h"
#include "detector/detector.h"
#include "harness/simulation.h"
#include "oracle/oracle.h"
#include "scenarios/scenario.h"
#include "scoring/run_score.h"
#include "worlds/world.h"

namespace monofrontier::harness {

class MethodRunner {
 public:
  virtual ~MethodRunner() = default;
  const std::string& name() const { return name_; }
  // Milliseconds spent inside the method (not the scoring) so far.
  double total_ms() const { return total_ms_; }

  virtual Status Frame(const SimulatedFrame& frame,
                       const std::vector<dataset::EdgeRecord>& edges) = 0;
  // Ends the run and returns its scores.
  virtual Result<scoring::MethodRecord> Finish(const oracle::Oracle& oracle) = 0;
  // The tracks alive after the last Frame() (track methods only).
  virtual const std::vector<detector::TrackState>* LastTracks() const { return nullptr; }
  // What the method's ended tracks observed, with the label carried to each
  // frame, and their ids (track methods built with keep_sequences only;
  // complete after Finish()); null otherwise.
  virtual const std::vector<detector::TrainingSequence>* Sequences() const { return nullptr; }
  virtual const std::vector<int>* SequenceIds() const { return nullptr; }
  // A picture of the method's own map for the report (map methods only).
  virtual std::optional<Result<cv::Mat>> Picture(const worlds::World& world,
                                                 const oracle::Oracle& oracle,
                                                 const std::vector<Pose2>& driven) const {
    (void)world, (void)oracle, (void)driven;
    return std::nullopt;
  }

 protected:
  explicit MethodRunner(std::string name) : name_(std::move(name)) {}
  std::string name_;
  double total_ms_ = 0.0;
};

// Dense optical flow from `prev_depth` (CV_32FC1 metres along the optical
// axis, 0 = no return, treated as infinitely far) and two camera poses, as
// detector::FlowEstimator defines it: flow(y, x) is where previous-image
// pixel (x, y) moves to, minus (x, y). Pixels that end behind the camera are
// NaN. The ideal-pinhole intrinsics are used (no distortion): the oracle
// flow rung of the ladder.
cv::Mat ExactFlow(const cv::Mat& prev_depth, const Eigen::Isometry3d& world_from_prev,
                  const Eigen::Isometry3d& world_from_cur, const CameraIntrinsics& intrinsics);

// The kind of every candidate edge of the oracle, by edge id.
std::map<int, EdgeKind> EdgeKinds(const oracle::Oracle& oracle);

// Builds the scoring::Methods() method `name`. `model` is the CRF model of
// the crf methods; `oracle` gives the grid the map methods use;
// `keep_sequences`: the track methods keep their ended tracks as training
// sequences (MethodRunner::Sequences(), for `--sequences-out`), which
// otherwise they do not hold.
Result<std::unique_ptr<MethodRunner>> CreateMethodRunner(const std::string& name,
                                                         const detector::CrfModel& model,
                                                         const scenarios::Scenario& scenario,
                                                         const oracle::Oracle& oracle,
                                                         bool keep_sequences);
// The names CreateMethodRunner can build (sorted): every scoring::Methods()
// name (tested).
std::vector<std::string> BuiltMethods();

}  // namespace monofrontier::harness
