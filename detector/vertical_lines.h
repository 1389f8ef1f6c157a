#pragma once

// Stage 1 of the detector (DESIGN §2.1): images of world-vertical lines whose
// lower end touches the floor.
//
// A world-vertical line images to a segment through the vertical vanishing
// point p = K·v, v = world up expressed in the camera optical frame. For a
// level camera v = (0, -1, 0) and p is at infinity (vertical image lines);
// for a pitched camera p is finite (below the image for a camera looking
// down). Both cases use one test: the angle between the segment and the
// direction from its midpoint m towards p, which is p.xy - p.z·m in
// homogeneous terms (for p.z = 0 it is the image direction (fx·v.x, fy·v.y)).
//
// Lens distortion is not modelled: detection runs on the given image and
// uses only K. Callers with noticeable distortion undistort first (straight
// world lines are curved otherwise); for the Kinect (|k1| < 0.3 at 640×480)
// the effect on a 3° angle test is small.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"
#include "detector/types.h"

namespace monofrontier::detector {

struct VerticalLineOptions {
  enum class Method {
    kLsd,      // cv::createLineSegmentDetector (the paper's LSD)
    kFld,      // cv::ximgproc::createFastLineDetector
    kEdLines,  // cv::ximgproc::EdgeDrawing::detectLines (EDLines)
    kVedge,    // own: per-row gradient maxima linked down the rows (below) — default
  };
  // kVedge, for images of world-vertical lines only: at the detection scale
  // (use scale 1, vertical_scale 0.25: 640x120, every column kept and rows
  // averaged by 4, which lowers the noise by 2 and keeps a vertical edge's
  // contrast), each row's horizontal gradient I(u+1) - I(u-1) is thinned to
  // its local maxima of at least vedge_min_gradient grey levels and 3.5
  // times the image's gradient noise (1.4826 × the median |gradient|), sub-
  // pixel by a parabola through the three magnitudes; maxima of one sign are
  // linked from row to row when they lie within vedge_link_px of the chain's
  // least-squares line (of its last point while it has fewer than 3), with
  // gaps of up to merge_gap_px (full-resolution rows). Each chain of at
  // least 3 points, its ends cut where a gap isolates them, is one raw
  // segment: its fitted line between its first and last rows. Cost is linear
  // in the pixels plus the maxima (chains are searched by column), and the
  // threshold counts grey levels: at 4 a corner between two walls of one
  // paint that differ by 4 levels is found where LSD gives up (test), and so
  // is a concave corner under baked light, a dark valley of ~5 levels.
  // Default 4, chosen on the train suite (DESIGN §2.1): line recall 0.93
  // against 0.90 at 8 and LSD's 0.80 (at 320×120) on seven train runs, the
  // validation FN of the refitted models equal within their intervals. > 0.
  double vedge_min_gradient = 4.0;
  // Largest distance across the line, detection-scale pixels, of a maximum
  // that continues a chain; default 1. > 0.
  double vedge_link_px = 1.0;
  // kVedge's faint-edge pass, on the grey image only: the detection image's
  // rows averaged again by vedge_faint_rows (in float: 640x30 for the
  // default 640x120), the horizontal gradient a box derivative (the mean of
  // the vedge_faint_half_width pixels right of a column minus the mean of as
  // many left of it), its local maxima of at least vedge_faint_min_gradient
  // grey levels and 3.5 times its own noise (1.4826 × the median |box
  // derivative|) linked as above. Its chains join the fine pass's fragments
  // before merging. The noise of a box derivative over k columns and 4·R
  // rows is sqrt(1 / (k·R)) of the fine pass's: a corner between two walls
  // of one paint on a noisy sensor, 3–7 grey levels spread over 3 px under
  // a per-pixel gradient noise of 3–4 levels (kinect_v1 corridors), clears
  // it where the fine pass's 3.5 sigma does not. Its chains are at least 3
  // of its rows long (48 px), bridge a gap of one of its rows (or of
  // merge_gap_px, if longer), and their ends are known to a row (16 px).
  // 0 or 1 = off. Default 0 (off): on the train suite's 4-fold cross-
  // validation, the model refitted, it found the kinect_v1 corridors' corners
  // (line recall of 8 such runs 0.207 -> 0.569; their frontier corners 422
  // -> 686 of 747 edge-frames) but the decisions did not gain: FP 476/4707 =
  // 10.1 % -> 639/5425 = 11.8 %, FN 154/981 = 15.7 % -> 143/969 = 14.8 %;
  // the kinect_v1 corridors' frontier corners, now tracked, are all still
  // missed (the floor segmenter calls the plain lower wall beside them floor,
  // DESIGN §2.1). `detect --faint-lines` and `train --faint-lines` set 4.
  int vedge_faint_rows = 0;
  // Columns on each side of the box derivative, >= 1. Default 3.
  int vedge_faint_half_width = 3;
  // Largest distance across the line, detection-scale pixels, of a maximum
  // that continues a faint chain, > 0. Default 2: the box derivative's peak
  // is 2k px wide and flat at its top, so noise moves its maximum by a pixel
  // where the fine pass's stays put.
  double vedge_faint_link_px = 2.0;
  // Smallest maximum, grey levels, > 0. Default 4, as the fine pass: the
  // pass then adds lines where the noise, not the contrast, stopped the
  // fine pass (on 8 ideal-sensor train runs at 2 it added 98 tracks to 147,
  // at 4 18, at the same line recall).
  double vedge_faint_min_gradient = 4.0;
  // FLD and EDLines: use scale = vertical_scale = 1 (~2 ms at 640×480); their
  // ends stop up to ~15 px short of corners, and at reduced scales they lose
  // up to ~20 px along and 3 px across the line (measured on box images).
  Method method = Method::kVedge;
  // Largest angle between a segment and the direction from its midpoint to
  // the vertical vanishing point, degrees; default 3. In (0, 45].
  double max_angle_deg = 3.0;
  // Shortest kept line after merging, pixels (full resolution); default 40. > 0.
  double min_length_px = 40.0;
  // Shortest raw fragment considered for merging, pixels; default 8. > 0.
  // Shorter raw segments have too uncertain a direction to test. Fragments
  // pass the angle test with max_angle_deg + atan(1 px / length); merged
  // lines with max_angle_deg.
  double min_fragment_px = 8.0;
  // Collinear fragments of one vertical line are merged when the gap along
  // the line is at most this, pixels; default 12. >= 0.
  double merge_gap_px = 12.0;
  // ... and the lateral offset of each fragment's ends from the other's line
  // is at most this, pixels; default 2.5. >= 0.
  double merge_offset_px = 2.5;
  // Floor test window: rows from 1 to floor_touch_px below the bottom end,
  // pixels; default 12. > 0. Used only when a floor_prob image is given.
  double floor_touch_px = 12.0;
  // Half width of the floor test window around the bottom end's column,
  // pixels; default 3. >= 0.
  double floor_window_half_width_px = 3.0;
  // A line touches the floor when the mean P(floor) in the window is at least
  // this, in [0, 1]. Default 0.3 since the floor segmenter's segment support
  // is off (DESIGN §2.3): the floor just below a base is then less certain
  // (0.73 against 0.88 in the boxes beside the edges), and at 0.5 the line
  // recall of 12 train runs fell from 0.873 to 0.662 (0.4: 0.693, 0.3:
  // 0.926, at the same per-track FP and FN with the model then shipped).
  double floor_min_prob = 0.3;
  // Image scale at which the segment detector runs (both axes), (0, 1];
  // coordinates are returned at full resolution. Default 1 (vedge keeps
  // every column). For LSD use 0.5: it takes ~3 ms at 320×240 against ~14 ms
  // at 640×480 with the same vertical lines to ~0.5 px in u.
  double scale = 1.0;
  // Extra factor on the vertical axis only, (0, 1]; default 0.25 (so 640×120
  // for a 640×480 frame, rows averaged by 4: ~0.5 ms for vedge; LSD at
  // 0.5 × 0.5 = 320×120 takes ~1.9 ms). Any axis scaling maps lines to
  // lines, so vertical lines survive; only the v of the end points gets
  // coarser (~2 px). 1 = isotropic.
  double vertical_scale = 0.25;
  // With colour input, also detect on a chroma image (2R - 2B + 128) and
  // merge: walls of one brightness but different paint. Default true.
  bool chroma = true;

  // Checks every field; the message names the field, e.g.
  // "vertical_lines.max_angle_deg: must be in (0, 45], got 0".
  Status Check() const;
};

// Parses "lsd", "fld", "edlines", "vedge".
Result<VerticalLineOptions::Method> ParseVerticalLineMethod(const std::string& name);
const char* VerticalLineMethodName(VerticalLineOptions::Method method);

// Not thread-safe (LSD keeps state): one detector per thread. Cheap to move,
// not copyable.
class VerticalLineDetector {
 public:
  // Checks `options` and makes the underlying OpenCV detector.
  static Result<VerticalLineDetector> Create(const VerticalLineOptions& options);

  VerticalLineDetector(VerticalLineDetector&&) noexcept;
  VerticalLineDetector& operator=(VerticalLineDetector&&) noexcept;
  ~VerticalLineDetector();

  // Checks the inputs of Detect(): `gray` non-empty CV_8UC1, CV_8UC3 (BGR) or
  // CV_8UC4 (BGRA) of the intrinsics' size; `floor_prob` empty or CV_32FC1 of
  // the same size; `vertical_in_camera` non-zero and finite.
  Status CheckInput(const cv::Mat& gray, const Eigen::Vector3d& vertical_in_camera,
                    const CameraIntrinsics& intrinsics, const cv::Mat& floor_prob) const;

  // Vertical lines of `gray`, full-resolution pixels, sorted by bottom.x.
  // `vertical_in_camera`: world up in the camera optical frame (any norm).
  // `floor_prob`: P(floor) per pixel (CV_32FC1) or empty for no floor test.
  // 3- and 4-channel 8-bit images are converted to grey. Inputs that fail
  // CheckInput() print "warning: vertical lines: <message>" to stderr and
  // give no lines (never a crash).
  std::vector<LineSegment> Detect(const cv::Mat& gray, const Eigen::Vector3d& vertical_in_camera,
                                  const CameraIntrinsics& intrinsics, const cv::Mat& floor_prob);

  // The raw segments of the last Detect() call (full resolution, before the
  // vertical, merge, length and floor filters), for overlays and debugging.
  const std::vector<LineSegment>& last_raw_segments() const;

  const VerticalLineOptions& options() const;

 private:
  struct Impl;
  explicit VerticalLineDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Building blocks of Detect(), exposed for tests and for callers that have
// their own segments. Homogeneous vertical vanishing point K·v.
Eigen::Vector3d VerticalVanishingPoint(const Eigen::Vector3d& vertical_in_camera,
                                       const CameraIntrinsics& intrinsics);
// Angle in degrees, [0, 90], between `segment` and the direction from its
// midpoint towards the homogeneous point `vp`; 90 when undefined (midpoint
// at the vanishing point or a degenerate segment).
double AngleToVanishingPointDeg(const LineSegment& segment, const Eigen::Vector3d& vp);
// The kVedge detector on one CV_8UC1 image at the detection scale: raw
// segments as (x0, y0, x1, y1) in that image's pixels, top end first.
std::vector<cv::Vec4f> DetectVerticalEdgeChains(const cv::Mat& image, double min_gradient,
                                                double link_px, int max_gap_rows);
// The faint-edge pass of kVedge on one CV_32FC1 image (VerticalLineOptions::
// vedge_faint_rows): box-derivative maxima of at least min_gradient and 3.5
// times their noise, linked as DetectVerticalEdgeChains() links them.
std::vector<cv::Vec4f> DetectFaintVerticalEdgeChains(const cv::Mat& image, int half_width,
                                                     double min_gradient, double link_px,
                                                     int max_gap_rows);
// Merges collinear fragments (gap <= gap_px, lateral offset <= offset_px);
// bottom/top ordering kept.
std::vector<LineSegment> MergeCollinearSegments(const std::vector<LineSegment>& segments,
                                                double gap_px, double offset_px);

}  // namespace monofrontier::detector
