#pragma once

// Stage 2 of the detector (DESIGN §2.2): vertical lines associated into tracks
// with stable ids, predicted frame to frame by dense flow computed only in
// patches around the lines.
//
// Per Update():
//  1. Each alive track's patch is the bounding box of its previous line,
//     widened by patch_half_width_px on both sides and by patch_margin_px
//     above and below, clipped to the image. Patches whose crops overlap are
//     computed together as one flow roi when that is cheaper (fewer pixels)
//     than apart; each track then gets its own slice.
//  2. The prediction is the previous line translated by the median flow
//     (u and v separately) sampled at the line's pixels (1 px steps).
//  3. Predictions and detections are associated one-to-one, greedily by cost
//     = mean horizontal distance of the detection's end points from the
//     predicted (infinite) line, gated by max_match_px, max_angle_change_deg
//     and a vertical overlap >= min_overlap_fraction of the shorter line
//     (a detection may be a fragment of the track's line).
//  4. Unassigned detections collinear with a line assigned this frame
//     (offset <= fragment_offset_px, and a vertical gap <= fragment_gap_px
//     or lying within the track's predicted extent by min_overlap_fraction
//     of their length) are fragments of it: the track's line becomes the fit
//     through all of them. Births are collected longest first, so shorter
//     collinear detections of one frame join them too.
//  5. Matched tracks take the detection (missed = 0, last_seen = frame);
//     unmatched ones coast on the prediction (missed + 1) and die when
//     missed > max_missed_frames, or when the line's midpoint leaves the
//     image; the remaining detections are born as tracks with new ids,
//     monotonic from 1, given in the order of `detections`.
// Without a previous image (first frame) there is no flow: tracks keep their
// lines as the prediction and patch_flow stays empty.
//
// Track::patch is the patch rectangle of step 1 (around the line of the
// previous frame, image pixels; for tracks born this frame, around the new
// line) and Track::patch_flow (CV_32FC2, patch-sized) its flow previous ->
// current frame: patch_flow(y, x) is the displacement of previous-image pixel
// (patch.x + x, patch.y + y). The line of the previous frame lies at the
// patch's centre column ± the flow.

#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/status.h"
#include "detector/flow.h"
#include "detector/types.h"

namespace monofrontier::detector {

struct TrackerOptions {
  // Half width of the flow patch around a line, pixels; default 24. > 0.
  double patch_half_width_px = 24.0;
  // Patch extension above and below the line, pixels; default 16. >= 0.
  double patch_margin_px = 16.0;
  // Largest association cost (mean horizontal end-point distance), pixels;
  // default 8. > 0.
  double max_match_px = 8.0;
  // Largest angle between a prediction and its detection, degrees; default 5.
  // In (0, 90].
  double max_angle_change_deg = 5.0;
  // Smallest vertical overlap of prediction and detection, as a fraction of
  // the shorter of the two; default 0.5. In [0, 1].
  double min_overlap_fraction = 0.5;
  // Frames a track may coast without detection; it dies at the next miss.
  // Default 5. >= 0.
  int max_missed_frames = 5;
  // Fragment test (step 4): largest lateral offset of a fragment's end points
  // from the assigned line, pixels; default 3. >= 0.
  double fragment_offset_px = 3.0;
  // ... and largest vertical gap between them, pixels; default 60. >= 0.
  double fragment_gap_px = 60.0;

  // The message names the field, e.g.
  // "tracker.max_match_px: must be > 0, got 0".
  Status Check() const;
};

// Timing and counts of the last Update(), for benchmarks and logs.
struct TrackerStats {
  int flow_rois = 0;        // flow computations (after merging patches)
  long flow_pixels = 0;     // pixels in those rois
  double flow_ms = 0.0;     // wall time in the flow estimator
  double total_ms = 0.0;    // wall time of Update()
  int matched = 0;
  int coasting = 0;
  int born = 0;
  int died = 0;
};

class LineTracker {
 public:
  explicit LineTracker(const TrackerOptions& options);

  // Processes frame `frame` (any increasing index). `prev_gray` is the
  // previous frame or empty (then no flow: births and coasting only);
  // `gray` the current one; both CV_8UC1 of one size. `detections` are
  // this frame's lines (VerticalLineDetector::Detect). `flow` may be null
  // only when prev_gray is empty. Errors (bad options or images) leave the
  // tracks unchanged.
  Status Update(int frame, const cv::Mat& prev_gray, const cv::Mat& gray,
                const std::vector<LineSegment>& detections, FlowEstimator* flow);

  // Caller-supplied tracking (another tracker, or ground truth in an
  // evaluation): `lines` are this frame's lines with the caller's ids
  // (>= 1, unique). A known id continues its track (its patch flow computed
  // around its previous line, as in Update()), a new id is born and a track
  // whose id is absent dies: no association, no coasting. Do not mix with
  // Update() on one tracker. Errors: bad images, an id < 1 or repeated.
  Status UpdateWithIds(int frame, const cv::Mat& prev_gray, const cv::Mat& gray,
                       const std::vector<std::pair<int, LineSegment>>& lines, FlowEstimator* flow);

  // Alive tracks, ordered by id.
  const std::vector<Track>& tracks() const { return tracks_; }
  // Tracks that died in the last Update() (their last state), ordered by id;
  // moved out, so a second call returns nothing.
  std::vector<Track> TakeDead();

  const TrackerStats& stats() const { return stats_; }
  const TrackerOptions& options() const { return options_; }

 private:
  // The checks both updates start with: options, image types and sizes,
  // a flow estimator when there is a previous image and tracks to move.
  Status CheckInputs(const cv::Mat& prev_gray, const cv::Mat& gray,
                     const FlowEstimator* flow) const;
  // Step 1 of both updates: the patch around each track's line, the dense
  // flow inside it (grouped into shared rois) and its median motion.
  Status PatchFlows(const cv::Mat& prev_gray, const cv::Mat& gray, FlowEstimator* flow,
                    std::vector<cv::Rect>* patches, std::vector<cv::Mat>* flows,
                    std::vector<Eigen::Vector2d>* motion);

  TrackerOptions options_;
  std::vector<Track> tracks_;
  std::vector<Track> dead_;
  int next_id_ = 1;
  TrackerStats stats_;
};

// Building blocks, exposed for tests and the observation stage.
// Patch rectangle around `line` (see TrackerOptions), clipped to `image`;
// empty when the line is outside.
cv::Rect PatchAroundLine(const LineSegment& line, double half_width_px, double margin_px,
                         const cv::Size& image);
// Mean horizontal distance of `segment`'s end points from the infinite line
// through `line` (perpendicular distance for a horizontal `line`), pixels.
double MeanHorizontalDistance(const LineSegment& segment, const LineSegment& line);

}  // namespace monofrontier::detector
