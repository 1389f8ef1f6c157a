#pragma once

// Per-track observations z1 (floor spread) and z2 (flow spread) of the
// paper's §2.7 (DESIGN §2.4, §2.5).
//
// z1, floor spread. Square patches are laid beside the previous frame's line:
// `patches_per_side` of `patch_size`² pixels stacked upwards along the line
// from near its bottom end (the floor contact), `patch_gap` pixels to its
// left and/or right. Each patch R is mapped into the current image by the
// ground homography H (previous -> current, from odometry) giving the
// quadrilateral Q = H(R). Over the pixels p of Q
//   predicted = Σ P_prev(H⁻¹ p)  (the previous floor area carried by the
//               ground motion, = Σ_R P_prev |det ∂H|),
//   observed  = Σ P_cur(p),
// and the patch's value is (observed − predicted) / |Q| (|Q| = number of
// pixels of Q; sums over every `sample_step`-th row and column), a fraction
// in [−1, 1]. z1 = their mean over the usable
// patches of the chosen side(s). With `floor_window_frames` = k > 1
// (ObservationSequence), "previous" is k frames back (or the track's birth
// if younger): the line then, the floor map then and the ground homography
// chained from then to now. At 30 fps the per-frame change is a fraction of
// a pixel of floor, below the floor map's noise; over k frames the floor
// disoccluded behind an edge adds up. Floor disoccluded behind an open edge gives
// z1 > 0; a closed door (only floor already seen moves in) gives z1 ≈ 0.
// A patch is usable when R lies inside the previous image and Q inside the
// current one.
//
// z2, flow spread. From Track::patch_flow (previous -> current, inside
// Track::patch of the current image), two strips follow the current line,
// `strip_width` pixels wide at `strip_gap` pixels left and right of it, over
// the line's rows inside the patch. The flow discontinuity is
//   D = ‖median(flow in left strip) − median(flow in right strip)‖
// (component-wise medians; pixels/frame). With `normalise_by_ground_flow`,
// D is divided by the odometry-predicted ground flow at the previous line's
// bottom end, ‖H·b − b‖ (floored at `min_ground_flow`), making it a
// dimensionless parallax ratio. z2 = D_t − D_{t−k} (k =
// `flow_window_frames`, 1 by default), or D_t itself with `flow_change`
// false. The paper's z2 = D_t − D_{t−1}: the change of the spread
// of the flow vectors across the line. An occluding edge with far space
// behind shows a growing discontinuity; a line painted on a plane none.
//
// Geometric cues (ObservationSequence::Update with a CameraMotion). The base
// of a vertical edge lies on the floor: the ray through the line's lower end
// b meets the floor plane (world z = 0, from the odometry pose) at the
// edge's depth Z_e in the previous camera frame (NaN above the horizon).
// With the previous -> current camera motion (R, t) from odometry, a point
// seen at previous pixel p and depth Z moves to π(R Z K⁻¹p̃ + t); so the
// flow of a point at the edge's depth is f_e(p) and that of a point at
// infinity f_∞(p) = π(R K⁻¹p̃) − p. For each side of the line, from the
// median flow f_obs of that side's strip (the z2 strips, at the previous
// line, `parallax_strip_gap` and `parallax_strip_width`) at the strip's
// median pixel p, the parallax fraction
//   α = Σ (f_obs − f_e)·(f_∞ − f_e) / Σ |f_∞ − f_e|²
// summed over the last `parallax_window_frames` frames of the track: 0 for
// a surface at the edge's depth (a concave corner, a paint seam, a closed
// door's leaf a few cm behind its frame), 1 − Z_e/Z_b for a background at
// depth Z_b (the far side of an occluding edge). Observation::parallax is
// the larger side's α (the far side), parallax_contrast that minus the
// other side's. Undefined (NaN) until Σ|f_∞ − f_e|² reaches
// `min_parallax_px2` (no translation, no parallax).
// With `parallax_baseline_frames` k > 1 the "previous" frame of the parallax
// is the one k frames back: the flow is computed from that frame's grey
// image to the current one (CameraMotion::baseline_gray, current_gray and
// baseline_flow, a roi around the track's line then), the line and the
// edge's depth are the track's k frames back, and the motion is
// world_from_baseline -> world_from_cur. The parallax grows with the
// baseline while the flow's error does not: on sensor-noisy frames the
// one-frame parallax is at chance.
// With `parallax_sweep` (k > 1) no flow is computed: each side's α is found
// by matching the strip between the two grey images along the epipolar
// direction. A strip pixel p of the baseline frame at depth Z lands at
// q_e(p) + α (q_∞(p) − q_e(p)) in the current one (the same linear
// interpolation between the edge's depth and infinity that α reads from a
// flow), with q_e and q_∞ from the odometry for every pixel. For α on a grid
// over [−1, 1.5], `parallax_sweep_step_px` apart along q_∞ − q_e at the
// strip's middle (at most 96 values), the current image is sampled
// bilinearly there, and α is the value whose samples correlate best with
// the strip's baseline values (zero-mean normalised cross-correlation: an
// exposure's gain and offset do not matter), refined by a parabola. One
// unknown per strip instead of a 2-D flow per pixel: a plain wall has no
// aperture to fill in from the edge beside it, and sensor noise averages
// out over the strip's pixels instead of biasing a median of per-pixel
// flows. A strip with no texture (variance below
// `parallax_sweep_min_variance`) or no match (best correlation below
// `parallax_sweep_min_ncc`) has no α that frame; the frame's
// Σ|f_∞ − f_e|² weight is that of the strip's middle pixel, as with flow.
// floor_beyond / floor_side_max: mean P(floor) of the current floor map in
// a `floor_beyond_width` × `floor_beyond_height` box on each side of the
// current line, `patch_gap` from it, whose bottom is `floor_beyond_lift`
// pixels above the line's lower end: floor seen there lies beyond the
// edge's base (the floor goes on behind an occluding edge; a wall or a
// closed door stands there otherwise). floor_beyond takes the far side (the
// larger α; the side with more floor while α is undefined).
//
// top_height: the height above the floor of the line's upper end, the
// largest over the track's frames so far. The line stands on the floor
// point B under its current lower end (the lower end's ray meets the floor
// plane); the upper end's ray c + s·r meets the vertical through B where its
// horizontal distance from the camera centre c is B's (s from the ray's
// horizontal direction), at height c_z + s·r_z. For a level camera at
// height H that is H (v_b − v_t) / (v_b − c_y). A line whose upper end
// stays below the horizon all its life stands lower than the camera: the
// short lines on lower walls, skirting and the floor's grout; an edge that
// hides floor from the camera for more than a few of its own widths stands
// higher (walls, jambs, desks). NaN until measured (the lower end on or
// above the horizon); at most `top_height_max`.
//
// With `clip_at_neighbours`, a side's parallax strip and floor box stop
// `neighbour_margin_px` short of the nearest other tracked line on that
// side (at the same frame: the baseline frame's lines for the strips, the
// current lines for the boxes) when that line spans at least half of the
// window's rows and lies more than `neighbour_margin_px` away (nearer, it
// is the same edge seen twice). A
// line's cues then describe the surface between it and its neighbour, not
// whatever lies past the neighbour: the outer edge of an architrave 13 px
// beside an open door's jamb otherwise sees the doorway's floor in its box
// and the doorway's depth in its strip, and reads as an occluding edge. A
// strip clipped to nothing (or to fewer than `min_strip_pixels` samples), or
// a box to fewer than 2 columns, leaves that side undefined.
//
// Observation::valid is true only when both cues were measured: enough
// usable patches, both strips with `min_strip_pixels` finite flow vectors,
// and a finite previous discontinuity (so the first two frames of a track
// are invalid: no flow at birth, no change of it at the second frame; with
// `flow_change` false only the first).

#include <array>
#include <deque>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/status.h"
#include "detector/types.h"

namespace monofrontier::detector {

class FlowEstimator;

// Which patches beside the line enter z1.
enum class PatchSides {
  kBoth,    // mean over the patches of both sides (the paper's "averaged over patches")
  kLeft,    // left side only (smaller u)
  kRight,   // right side only
  kLarger,  // the side whose mean has the larger magnitude (its signed mean)
  kMoreFloor,  // the side with more floor (mean of observed and predicted P(floor)):
               // the open side of an occluding edge (its signed mean)
};

struct ObservationOptions {
  // --- z1 patches (full-resolution pixels) ---
  // Patches per side, 1..16. Default 3.
  int patches_per_side = 3;
  // Side of each square patch, pixels, 4..256. Default 24.
  int patch_size = 24;
  // Distance from the line to the inner patch edge, pixels, >= 0. Default 2.
  double patch_gap = 2.0;
  // Offset along the line from its bottom end to the lower edge of the lowest
  // patch, pixels (positive = up the line, negative = below the end).
  // Default -6 (a little floor below the contact point is included).
  double patch_bottom_offset = -6.0;
  // Side(s) entering z1. Default kLarger (chosen on the train suite): the
  // disoccluded floor is on one side of the edge, averaging both halves it.
  PatchSides sides = PatchSides::kLarger;
  // Minimum fraction of the chosen patches that must be usable, (0, 1].
  // Default 0.5.
  double min_usable_patch_fraction = 0.5;
  // Baseline of z1 in frames, 1..60 (ObservationSequence only): z1 compares
  // the floor map of `floor_window_frames` frames ago (the track's line
  // then, the ground homography chained since) with the current one instead
  // of the previous frame's. 1 = the paper's per-frame difference. Default
  // 20 (2/3 s at 30 fps, 4/3 s at 15), chosen on the train suite: at
  // 30 fps the per-frame change is a fraction of a pixel of floor, below
  // the floor map's noise. Measured figures live in README.md.
  int floor_window_frames = 20;

  // --- z2 flow strips (full-resolution pixels) ---
  // Distance from the line to the inner strip edge, pixels, >= 0. Default 3
  // (dense flow is smoothed across the edge itself).
  double strip_gap = 3.0;
  // Width of each strip, pixels, >= 1. Default 8.
  double strip_width = 8.0;
  // Sampling step over patch pixels (both axes) and strip rows, pixels,
  // 1..8. Default 2 (a quarter of the patch pixels: z1 and the medians are
  // means/medians of smooth maps, so this costs no accuracy worth having).
  int sample_step = 2;
  // Minimum finite flow vectors per strip (after sampling), >= 1. Default 30.
  int min_strip_pixels = 30;
  // Baseline of z2 in frames, 1..60 (ObservationSequence only): z2 =
  // D_t − D_{t−k}, k = flow_window_frames (1 = the paper's per-frame change).
  int flow_window_frames = 1;
  // z2 = the change of D (true, the paper) or D itself (false: the level of
  // the discontinuity, best with normalise_by_ground_flow). Default true.
  bool flow_change = true;
  // Divide the discontinuity by the predicted ground flow (see header).
  // Default false (pixels/frame).
  bool normalise_by_ground_flow = false;
  // Floor of that normaliser, pixels/frame, > 0. Default 0.5.
  double min_ground_flow = 0.5;

  // --- geometric cues (see the header comment) ---
  // Frames summed into the parallax fraction, 1..60. Default 10.
  int parallax_window_frames = 10;
  // The parallax strips beside the line, pixels: gap from the line >= 0 and
  // width >= 1. Defaults 5 and 12, chosen on the train suite with the sweep
  // (parallax_sweep): 4-fold cross-validation FP 185 -> 195 of 4707, FN 181
  // -> 165 of 981 at gap 10 -> 5; at 157 misses 229 -> 217 false positives
  // (per-step AUC parallax 0.808 -> 0.784, parallax_contrast 0.632 -> 0.658).
  // The flow reading wants 10: dense flow is smoothed across an occluding
  // edge (DIS's 8-px patches), so the far side's own motion shows only a
  // little away from it (a 5-px gap, 14 wide, measured worse on the train
  // suite with DIS). The strips stay inside the tracker's patch
  // (TrackerOptions::patch_half_width_px, 24 px).
  double parallax_strip_gap = 5.0;
  double parallax_strip_width = 12.0;
  // Baseline of the parallax, frames, 1..30: 1 = the tracker's flow between
  // consecutive frames; k > 1 = a flow of its own from the frame k back (the
  // header), an extra dense flow per track (see the stride). Default 8,
  // chosen on train runs: per-step AUC of parallax on 9 kinect_v1 / 9 ideal
  // runs, steps 17+ of each track, k = 1: 0.522 / 0.720, 5: 0.576 / –,
  // 8: 0.617 / 0.744, 16: 0.687 / 0.716; refitted on the whole train suite,
  // validation FP 178 -> 128 of 1471, FN 116 -> 100 of 265 (k 1 -> 8).
  int parallax_baseline_frames = 8;
  // With a baseline k > 1, measure it at every s-th frame of a track only
  // (its k-th, k+s-th, ...), 1..30: the flows of neighbouring frames span
  // nearly the same motion, and each costs a DIS per track (observations
  // 0.5 -> 9.3 ms/frame at s = 1 on rendered kinect_v1 frames). Default 4:
  // per-step AUC of parallax on 9 kinect_v1 / 9 ideal train runs at k = 8,
  // s = 1: 0.618 / 0.744; s = 2: 0.615 / 0.750; s = 4: 0.609 / 0.759;
  // s = 8: 0.609 / 0.756 (fewer steps defined).
  int parallax_baseline_stride = 4;
  // Minimum Σ|f_∞ − f_e|² for a defined parallax fraction, pixels², > 0.
  // Default 0.5.
  double min_parallax_px2 = 0.5;
  // The floor boxes beside the line, pixels: width >= 1 (default 16),
  // height >= 1 (default 24), lift >= 0 above the lower end (default 4).
  int floor_beyond_width = 16;
  int floor_beyond_height = 24;
  int floor_beyond_lift = 4;
  // The edge's depth Z_e of the parallax from the current line's lower end
  // (the floor point under it, in the frame the flow starts from) instead
  // of the lower end of the line then. With a base that moves during the
  // track (BaseTriangulationOptions) the track's early lines keep their
  // detected ends, tens of pixels above the base: a depth from them is
  // wrong, and a wrong depth gives a surface at the edge's depth a
  // parallax far from 0. Default false.
  bool parallax_depth_from_current = false;
  // Clip the parallax strips and the floor boxes at the neighbouring
  // tracked lines (see the header). Default false.
  bool clip_at_neighbours = false;
  // The clearance kept from a neighbouring line, pixels, >= 0. Default 3
  // (the flow is smoothed across an edge over a few pixels).
  double neighbour_margin_px = 3.0;
  // Measure the parallax (with parallax_baseline_frames > 1) by a sweep
  // along the epipolar direction instead of from a dense flow (see the
  // header). Default true, chosen on the train suite (DESIGN §2.5): per-step
  // AUC of parallax on its training runs 0.721 with DIS, 0.808 with the
  // sweep on images smoothed by σ 1 (0.790 unsmoothed; strips 10 px from
  // the line); parallax_contrast 0.466 -> 0.632; 4-fold
  // cross-validation, the model refitted, FP 290 -> 185 of 4707, FN 157 ->
  // 181 of 981 (within the intervals); at the same 157 misses 229 false
  // positives instead of 286 (strips 10 px from the line; at 5 px, the
  // default, 195 and 165, and 217 at 157 misses). No DIS per track for it.
  bool parallax_sweep = true;
  // Strips per side for the sweep, side by side from parallax_strip_gap,
  // each parallax_strip_width wide, 1..8; the side's α is the largest of
  // theirs (the background shows past a jamb's reveal). Default 1: with 2,
  // 4-fold cross-validation on the train suite FP 195 -> 216 of 4707, FN
  // 165 -> 169 of 981 (the open doors' misses 15 -> 18 of 67).
  int parallax_sweep_strips = 1;
  // The sweep's grid step along f_∞ − f_e at the strip's middle, pixels, > 0.
  // Default 0.5 (the best value is refined by a parabola).
  double parallax_sweep_step_px = 0.5;
  // The least correlation of the best α, -1..1; below it the strip has no
  // match (noise, an occlusion) and no parallax that frame. Default 0.3.
  double parallax_sweep_min_ncc = 0.3;
  // The least variance of a strip's baseline grey values, grey levels²,
  // >= 0; a plainer strip says nothing about its depth. Default 1.
  double parallax_sweep_min_variance = 1.0;
  // Gaussian σ of the images the sweep matches (the detector smooths each
  // frame once), pixels, >= 0; 0 = the raw grey images. Default 1 (per-step
  // AUC of parallax on the train suite's training runs 0.790 at 0, 0.808 at
  // 1, 0.805 at 2; 4-fold cross-validation FP 204, 185, 187 of 4707, FN 174,
  // 181, 180 of 981).
  double parallax_sweep_blur_sigma = 1.0;
  // top_height above this is reported as this, metres, > 0. Default 1: an
  // edge standing higher is a wall's, a door's or a desk's whatever its
  // height, and above it the height of a line cut off by the image's top
  // row grows with the line's distance (0.3 + 0.46 Z m for the TurtleBot
  // camera), a prior on distance that the cue should not carry. On the
  // train suite's 4-fold cross-validation (the model refitted): uncapped
  // FP 264/4707, FN 163/981; 1 m 290 and 157 (within those intervals);
  // 0.6 m 393 and 159.
  double top_height_max = 1.0;

  // Returns an error naming the first bad field, e.g.
  // "observations.patch_size: must be within 4..256 pixels, got 2".
  Status Check() const;
};

// The observation's cues by name, for evaluation (per-step AUC) and tools:
// name, and a range that holds nearly all values (for fixed-bin histograms).
struct CueInfo {
  const char* name;
  double lo, hi;
};
inline constexpr int kCueCount = 9;  // ObservationCues().size()
const std::vector<CueInfo>& ObservationCues();
// The values of ObservationCues() for `z`, in that order (NaN when not
// measured). A fixed-size array: the CRF evaluates it at every step of
// every track, so it must not allocate.
using CueVector = std::array<double, kCueCount>;
CueVector CueValues(const Observation& z);

// Stateless: the caller keeps each track's previous line and discontinuity
// (or uses ObservationSequence below).
class ObservationExtractor {
 public:
  // Checks the options.
  static Result<ObservationExtractor> Create(const ObservationOptions& options);
  // Requires options.Check() to pass (aborts otherwise: use Create() for
  // user-supplied options).
  explicit ObservationExtractor(const ObservationOptions& options);

  // `track`: the current line and its patch flow; `previous_line`: the
  // track's line in the previous frame; floor maps: CV_32FC1 P(floor) of the
  // previous and current frame (same size, the full image);
  // `ground_homography_prev_to_cur`: full-resolution pixels;
  // `previous_flow_discontinuity`: D of the previous frame, NaN if unknown.
  // Writes this frame's D (NaN when not measurable) to
  // `flow_discontinuity_out` when non-null.
  Observation Compute(const Track& track, const LineSegment& previous_line,
                      const cv::Mat& floor_prob_prev, const cv::Mat& floor_prob_cur,
                      const Eigen::Matrix3d& ground_homography_prev_to_cur,
                      double previous_flow_discontinuity, double* flow_discontinuity_out) const;

  // The two cues separately (NaN when not measurable), for tests and tools.
  double FloorSpread(const LineSegment& previous_line, const cv::Mat& floor_prob_prev,
                     const cv::Mat& floor_prob_cur, const Eigen::Matrix3d& H) const;
  double FlowDiscontinuity(const Track& track, const LineSegment& previous_line,
                           const Eigen::Matrix3d& H) const;

  // The z1 patches beside `line` (previous frame), left ones first.
  std::vector<cv::Rect> Patches(const LineSegment& line, bool left) const;

  // Per side ([0] right, [1] left): mean over the usable patches of
  // (observed − predicted)/|Q| and of (observed + predicted)/(2|Q|), and the
  // number of usable patches (means 0 when none).
  struct SideStats {
    double spread[2] = {0.0, 0.0};
    double floor[2] = {0.0, 0.0};
    int usable[2] = {0, 0};
  };
  SideStats FloorSides(const LineSegment& previous_line, const cv::Mat& floor_prob_prev,
                       const cv::Mat& floor_prob_cur, const Eigen::Matrix3d& H) const;

  const ObservationOptions& options() const { return options_; }

 private:
  ObservationOptions options_;
};

// Stateful convenience keyed by Track::id: remembers each track's previous
// line and discontinuity between calls and forgets ids that are absent from
// a call (memory stays flat over long streams).
class ObservationSequence {
 public:
  explicit ObservationSequence(const ObservationExtractor& extractor) : extractor_(extractor) {}
  // One observation per track, in order. Tracks seen for the first time get
  // valid = false.
  std::vector<Observation> Update(const std::vector<Track>& tracks, const cv::Mat& floor_prob_prev,
                                  const cv::Mat& floor_prob_cur,
                                  const Eigen::Matrix3d& ground_homography_prev_to_cur);

  // The camera motion the geometric cues need (odometry poses, world z up,
  // floor at z = 0; ideal pinhole intrinsics of the images).
  struct CameraMotion {
    Eigen::Isometry3d world_from_prev = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d world_from_cur = Eigen::Isometry3d::Identity();
    double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
    // For ObservationOptions::parallax_baseline_frames k > 1: the odometry
    // pose and grey image (CV_8UC1) of the frame k frames before the current
    // one, the current grey image, and the estimator of the flow between the
    // two; any null: no parallax this frame. Not owned; used during Update.
    Eigen::Isometry3d world_from_baseline = Eigen::Isometry3d::Identity();
    const cv::Mat* baseline_gray = nullptr;
    const cv::Mat* current_gray = nullptr;
    FlowEstimator* baseline_flow = nullptr;
  };
  // The same plus the geometric cues of Observation.
  std::vector<Observation> Update(const std::vector<Track>& tracks, const cv::Mat& floor_prob_prev,
                                  const cv::Mat& floor_prob_cur,
                                  const Eigen::Matrix3d& ground_homography_prev_to_cur,
                                  const CameraMotion& motion);
  void Reset() { state_.clear(); }

 private:
  struct State {
    std::deque<LineSegment> lines;   // oldest first; the newest is the previous frame's
    std::deque<double> discontinuities;  // D at the same frames
    // Per frame, per side ([0] right, [1] left): Σ numerator and denominator
    // of the parallax fraction (NaN when not measured that frame).
    std::deque<std::array<double, 4>> parallax;
    int frames = 0;  // GeometricCues calls so far (the track's age in frames)
    double top_height = std::numeric_limits<double>::quiet_NaN();  // the largest so far
  };
  // Adds the geometric cues to `obs` for `track` (state `st` before this
  // frame's line is appended).
  std::vector<Observation> UpdateImpl(const std::vector<Track>& tracks,
                                      const cv::Mat& floor_prob_prev, const cv::Mat& floor_prob_cur,
                                      const Eigen::Matrix3d& H, const CameraMotion* motion);
  // `neighbours_now`: every track's current line; `neighbours_then`: every
  // track's line `parallax_baseline_frames` back (those old enough), where
  // the parallax strips lie; both with the track's id, read only with
  // clip_at_neighbours.
  using IdLines = std::vector<std::pair<int, LineSegment>>;
  void GeometricCues(const Track& track, const LineSegment& previous_line,
                     const cv::Mat& floor_prob_cur, const CameraMotion& motion,
                     const IdLines& neighbours_now, const IdLines& neighbours_then, State* st,
                     Observation* obs) const;
  ObservationExtractor extractor_;
  std::unordered_map<int, State> state_;
  // Floor maps of the last frames (oldest first; the newest is the current
  // one after Update) and the ground homography from each to the current
  // frame; only kept when floor_window_frames > 1.
  std::deque<cv::Mat> floors_;
  std::deque<Eigen::Matrix3d> to_current_;
};

}  // namespace monofrontier::detector
