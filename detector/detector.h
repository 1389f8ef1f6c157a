#pragma once

// The frontier detector facade (DESIGN §2): feed frames one by one with the
// odometry pose of the camera; get the tracked vertical lines with their
// observations, filtered P(frontier) and label. Tracks that end are
// returned with their smoothed probabilities, so memory stays flat over an
// endless stream; Finish() ends the remaining tracks.
//
// Inputs only: images, odometry (world_from_camera, world z up), the camera
// intrinsics and mount. No OpenGL, no ground truth.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"
#include "detector/crf_model.h"
#include "detector/floor_segmentation.h"
#include "detector/frame_history.h"
#include "detector/flow.h"
#include "detector/base_triangulation.h"
#include "detector/observations.h"
#include "detector/tracker.h"
#include "detector/types.h"
#include "detector/vertical_lines.h"

namespace monofrontier::detector {

struct DetectorOptions {
  VerticalLineOptions lines;            // stage 1
  FlowOptions flow;                     // stage 2 flow (DIS by default)
  TrackerOptions tracker;               // stage 2 association
  FloorSegmentationOptions floor;       // stage 3
  ObservationOptions observations;      // stage 4
  BaseTriangulationOptions base;        // stage 2b: lower ends from the tracks' motion
  double frontier_threshold = 0.5;      // label = P(frontier) >= this; (0, 1)
  int min_track_frames = 3;             // tracks shorter than this are not reported as ended

  // Re-identification of lost tracks (DESIGN §2.2). The base of a vertical
  // edge lies on the floor, so the ray through a track's lower end meets the
  // floor plane (from odometry) at a point fixed in the world. A track the
  // tracker loses (no detection for its max_missed_frames) is kept for
  // `revive_frames` frames with that point and its CRF state; a line born
  // in that time whose base lies within `revive_distance_m` of it (on the
  // floor) and whose lower end is within `revive_px` of the point's
  // projection (image columns) continues the lost track: same id, its
  // history and filter carried on, so that the evidence gathered before a
  // line detection gap is not thrown away. Tracks given by the caller
  // (ProcessWithLines) keep the caller's ids and are never re-identified.
  // 0 = off. >= 0. Default 30 (2 s at 15 frames/s), chosen on the train
  // suite's validation runs (56-run subset, models refitted): per track FN
  // 25/70 -> 23/67 (training runs 81/188 -> 64/171), FP 22/239 -> 20/224;
  // 60 frames within 0.3 m gave 22/66 and 20/216.
  int revive_frames = 30;
  double revive_distance_m = 0.2;       // > 0
  double revive_px = 10.0;              // > 0

  Status Check() const;  // checks every nested options struct too
};

// One track at one frame.
struct TrackState {
  int id = 0;
  LineSegment line;
  Observation observation;
  double p_frontier = 0.5;    // filtered P(s_t = frontier | z_1..t)
  bool frontier = false;      // p_frontier >= threshold
  int age = 0;                // frames since birth
  bool detected = false;      // a line detection was associated this frame
};

// A whole track, reported when it ends (or at Finish()).
struct TrackHistory {
  int id = 0;
  std::vector<int> frames;
  std::vector<LineSegment> lines;
  std::vector<Observation> observations;
  std::vector<double> p_filtered;
  std::vector<double> p_smoothed;  // P(s_t = frontier | z_1..T), forward-backward
};

struct StageTimes {  // milliseconds, this frame
  double lines = 0, floor = 0, tracking = 0, observations = 0, crf = 0, total = 0;
};

struct FrameResult {
  int frame = 0;
  double timestamp = 0.0;
  std::vector<TrackState> tracks;      // alive tracks
  std::vector<TrackHistory> ended;     // tracks that ended at this frame
  StageTimes times;
};

class Detector {
 public:
  static Result<std::unique_ptr<Detector>> Create(const DetectorOptions& options,
                                                  const CrfModel& model,
                                                  const CameraIntrinsics& intrinsics,
                                                  const CameraMount& mount);
  // `image`: CV_8UC3 BGR (or CV_8UC1) of the calibrated size. Timestamps
  // must increase.
  Result<FrameResult> Process(const cv::Mat& image, const Eigen::Isometry3d& world_from_camera,
                              double timestamp);
  // The same with stages 1-2 (line detection and tracking) supplied by the
  // caller: `lines` are this frame's tracked lines with the caller's ids
  // (LineTracker::UpdateWithIds). Used to run the detector on another
  // tracker's lines, and by evaluations that feed ground-truth lines. Do not
  // mix with Process() on one detector.
  Result<FrameResult> ProcessWithLines(const cv::Mat& image,
                                       const Eigen::Isometry3d& world_from_camera,
                                       double timestamp,
                                       const std::vector<std::pair<int, LineSegment>>& lines);
  ~Detector();
  // Ends every remaining track and returns their smoothed histories.
  std::vector<TrackHistory> Finish();

  // Ablation only (FloorSegmentationOptions::oracle_mode): the floor mask of
  // the next Process() call.
  Status SetOracleFloorMask(const cv::Mat& mask);
  // Dense flow previous -> current for the next Process() call, used
  // wherever the detector uses flow (FlowEstimator::SetExternalFlow); an
  // empty Mat returns to the estimator.
  Status SetExternalFlow(const cv::Mat& flow);
  // The same for the parallax's own flow when
  // ObservationOptions::parallax_baseline_frames k > 1: dense flow from the
  // frame k frames before the next Process() call's to that frame.
  Status SetExternalBaselineFlow(const cv::Mat& flow);
  const cv::Mat& FloorProbability() const;
  const DetectorOptions& options() const { return options_; }

 private:
  Detector() = default;
  struct Live;
  TrackHistory End(Live* live);
  Result<FrameResult> Run(const cv::Mat& image, const Eigen::Isometry3d& world_from_camera,
                          double timestamp, const std::vector<std::pair<int, LineSegment>>* lines);

  DetectorOptions options_;
  CrfModel model_;
  CameraIntrinsics intrinsics_;
  CameraMount mount_;
  std::unique_ptr<VerticalLineDetector> lines_;
  std::unique_ptr<FlowEstimator> flow_;
  // The parallax's flow over its baseline (parallax_baseline_frames > 1).
  std::unique_ptr<FlowEstimator> baseline_flow_;
  std::unique_ptr<LineTracker> tracker_;
  std::unique_ptr<BaseTriangulator> base_;  // null unless options.base.enabled
  std::vector<Track> corrected_;  // this frame's tracks with the bases' lower ends
  std::unique_ptr<FloorSegmenter> floor_;
  std::unique_ptr<ObservationSequence> observations_;
  std::vector<std::unique_ptr<Live>> live_;
  cv::Mat prev_gray_, gray_;
  cv::Mat sweep_gray_;  // gray_ smoothed for the parallax sweep, or empty
  Eigen::Isometry3d prev_pose_ = Eigen::Isometry3d::Identity();
  // The last parallax_baseline_frames grey images and odometry poses (only
  // kept when that is > 1).
  FrameHistory past_;
  int frame_ = 0;
  double last_timestamp_ = 0.0;
};

}  // namespace monofrontier::detector
