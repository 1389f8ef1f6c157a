#pragma once

// Adaptive floor segmentation from images and odometry (DESIGN §2.3), after
// the paper's reference [5]: Kumar, Dewan, Krishna, "A Bayes Filter based
// Adaptive Floor Segmentation with Homography and Appearance Cues",
// ICVGIP 2012.
//
// Algorithm, per Update() (all image work at `working_scale`, e.g. 320×240
// for 640×480; probabilities are upsampled to full size at the end):
//  0. Motion gate. Steps 1-6 run only once the camera has moved by
//     min_update_translation / min_update_rotation since the last updated
//     frame, which is the "previous" frame of steps 1-3 (a slow robot thus
//     accumulates parallax); otherwise P(floor) is held.
//  1. Geometry. From the odometry poses of the previous and current frame
//     the ground-plane homography H (previous -> current image) is computed
//     (detector/ground_homography.h; floor = world z = 0), and so is the
//     homography of the plane at infinity H∞ = K R K⁻¹. The horizon of each
//     frame (image of the floor's vanishing line) splits the image: pixels
//     whose ray never meets the floor are non-floor with certainty.
//  2. Prediction. The per-pixel floor log-odds L of the previous frame is
//     warped into the current frame by H (floor pixels move exactly so).
//     Precisely, the deviation from the prior, L − L0, is warped and scaled
//     by `retention` (forgetting, so the belief adapts) where it is floor
//     evidence (L > L0) and by `nonfloor_retention` (default 0) where it is
//     non-floor evidence: H moves only floor pixels right, and a pixel of a
//     wall or a leg warped by it lands on the floor that the object hid from
//     the previous view. Pixels entering the view get the prior L0
//     (P = prior_below_horizon / prior_above_horizon).
//  1b. Shading normalisation (shading_normalisation_sigma > 0, default on).
//     The images that steps 3 and 3b compare across the baseline are the
//     grey image divided by its local mean. Vignetting, light falling off
//     with distance and a glossy floor's highlight are smooth multiplicative
//     fields fixed to the image or to the view, not to the floor, so a floor
//     point changes brightness as it moves across the image; Lucas–Kanade
//     and the dense residual assume it does not.
//  3. Seeds. Shi–Tomasi corners below the horizon of a baseline frame are
//     tracked into the current frame with pyramidal Lucas–Kanade (with a
//     forward-backward check). The baseline frame is the newest of the last
//     `seed_history` updated frames that lies at least `seed_baseline` away
//     (or the oldest of them): one frame of a robot's motion (~1.7 cm at
//     0.5 m/s) moves floor points beyond ~1 m by less than min_parallax_px,
//     so consecutive frames give seeds only at the image bottom. A point is
//     informative when its floor prediction H·p and its at-infinity prediction H∞·p differ by at least
//     `min_parallax_px`. An informative point whose track agrees with H
//     within `seed_residual_px` is a floor seed; one that disagrees by more
//     than `nonfloor_residual_px` is non-floor evidence.
//  3b. Dense ground consistency (ground_consistency_log_odds > 0, default
//     on): the baseline frame warped by the ground homography must register
//     with the current frame on the floor; per textured pixel the residual
//     over the texture gives floor or non-floor evidence, added to L like the
//     seeds' (see the options).
//  4. Segments. The current frame is segmented with Felzenszwalb &
//     Huttenlocher's graph segmentation (own implementation of the algorithm
//     of cv::ximgproc::segmentation::createGraphSegmentation, 4-connected,
//     with a counting sort: ~0.8 ms at 160×120 against ~6 ms for OpenCV's).
//  5. Appearance (the "appearance cue" of [5]). Two colour histograms are
//     learned online with exponential forgetting and uniform Dirichlet
//     priors: floor from the pixels around floor seeds, non-floor from the
//     pixels above the horizon (certain non-floor) and around non-floor
//     points (only pixels of the point's own segment). Each segment gets the
//     mean colour log-likelihood ratio of its pixels below the horizon as
//     evidence: appearance_log_odds ·
//     clamp(mean LLR / appearance_llr_scale, −1, 1). This is what rejects a
//     wall below the horizon where motion parallax is too small to tell
//     (e.g. a wall straight ahead near its floor contact). Off by default
//     since the realistic worlds (appearance_log_odds 0, DESIGN §2.3); when on,
//     (appearance_lab, footprint_reference, appearance_per_pixel) the
//     histograms are of CIE Lab colours, the floor model also learns from
//     the strip of floor just ahead of the robot, and the evidence is the
//     LLR per pixel (3×3 mean) rather than per segment: a plain wall and a
//     grey tiled floor of one brightness differ only in hue, and
//     Felzenszwalb segments of the two leak into each other.
//  7. Column boundary (column_log_odds > 0, default on; published belief only): per
//     column the floor is one run from the image bottom up to a boundary
//     row chosen by dynamic programming over the columns (see the options).
//  6. Update (recursive Bayes in log-odds). Every pixel of a segment with
//     n_f floor and n_n non-floor seeds inside it (a point on a segment
//     boundary votes for no segment) gets
//        segment_support_log_odds · (n_f − n_n) / (n_f + n_n + 1);
//     pixels within `seed_radius` of a floor (non-floor) seed additionally
//     get +seed_hit_log_odds (−seed_miss_log_odds); the appearance evidence
//     of step 5 is added per segment to the published belief only. A
//     segment without seeds and without a colour preference keeps its predicted belief. L is clamped to
//     ±max_log_odds so that it never saturates and can change its mind;
//     above the horizon L = L0.
//  Low-texture floors give few seeds: the prior below the horizon, the
//  support of the (large) floor segment and the colour cue carry them.
//  A stationary camera holds P(floor) (step 0); a pure rotation gives no
//  parallax, hence no seeds: only the appearance cue updates it.
//
// The ground homography assumes undistorted pixels (undistort first when the
// lens distorts; Create() warns).
//
// Oracle mode (options.oracle_mode, ablations only, never the default): the
// segmenter ignores the images and reports the mask given by SetOracleMask()
// as P(floor) = 0.98 (mask >= 128) or 0.02. The homography is still computed.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"

namespace monofrontier::detector {

struct FloorSegmentationOptions {
  // Fraction of the full image size at which the segmenter works, (0, 1].
  // Default 0.5: 640×480 -> 320×240 (chosen on the train suite's validation
  // runs: per-track FP 8.8 % -> 7.9 %, FN 54.5 % -> 46.4 % against 0.25; the
  // options below in working-scale pixels were kept as they were).
  double working_scale = 0.5;

  // --- Seeds (sparse points tracked previous -> current) ---
  // Maximum number of Shi–Tomasi corners below the horizon, >= 1. Default 150.
  int max_seeds = 150;
  // goodFeaturesToTrack quality level, (0, 1). Default 0.005.
  double seed_quality = 0.005;
  // Minimum distance between corners, working-scale pixels, >= 1. Default 3.
  double seed_min_distance = 3.0;
  // Lucas–Kanade window side, working-scale pixels, odd, >= 3. Default 9.
  int lk_window = 9;
  // Lucas–Kanade pyramid levels above the base, 0..5. Default 1 (tracks start at the
  // ground-homography prediction, so little search range is needed).
  int lk_levels = 1;
  // Forward-backward consistency limit, full-resolution pixels, > 0. Default 2.
  double forward_backward_px = 2.0;
  // A track within this distance of the ground-homography prediction is a
  // floor seed; full-resolution pixels, > 0. Default 2.
  double seed_residual_px = 2.0;
  // A track farther than this from the prediction is non-floor evidence;
  // full-resolution pixels, >= seed_residual_px. Default 4.
  double nonfloor_residual_px = 4.0;
  // Points whose floor and at-infinity predictions differ by less than this
  // give no evidence (motion too small to tell); full-resolution pixels,
  // >= 0. Default 4.
  double min_parallax_px = 4.0;
  // Seeds are tracked from the newest earlier updated frame at least this far
  // from the current camera (see header comment); metres, >= 0 (0 = the
  // previous updated frame). Default 0.05.
  double seed_baseline = 0.05;
  // Updated frames kept as baseline candidates, 1..64. Default 8.
  int seed_history = 8;
  // Seeds must lie at least this far below the horizon, full-resolution
  // pixels, >= 0. Default 4.
  double horizon_margin_px = 4.0;

  // --- Felzenszwalb graph segmentation (working scale) ---
  // Gaussian pre-smoothing, working-scale pixels, >= 0 (0 = none). Default 0.5.
  double felzenszwalb_sigma = 0.5;
  // Scale parameter k (larger = larger segments), > 0. Default 200.
  double felzenszwalb_k = 200.0;
  // Minimum segment size, working-scale pixels, >= 1. Default 20.
  int felzenszwalb_min_size = 20;

  // --- Recursive Bayes update (log-odds, natural log) ---
  // Added to pixels within seed_radius of a floor seed, >= 0. Default 0.8.
  double seed_hit_log_odds = 0.8;
  // Subtracted from pixels within seed_radius of a non-floor point, >= 0.
  // Default 0.8.
  double seed_miss_log_odds = 0.8;
  // Radius of a seed's own evidence, working-scale pixels, 0..10. Default 1.
  int seed_radius = 1;
  // Magnitude of the segment evidence (see header comment), >= 0. Default 0
  // since the realistic worlds: a lower wall of the floor's grey, plain and
  // lit alike, falls into one Felzenszwalb segment with the floor, whose
  // seeds then vote it floor; beside the edges, just above their floor
  // contact, where the floor cues look, the wall stood at P(floor) 0.60
  // against 0.88 for true floor (7 train runs, 4004 wall boxes). Measured
  // on the train suite (252 runs, the model refitted each time; validation
  // 65 runs): per-step AUC floor_beyond 0.664 -> 0.709, floor_side_max
  // 0.643 -> 0.706, parallax 0.668 -> 0.684; validation FP 95/1472 = 6.5 %
  // -> 57/1479 = 3.9 %, FN 147/269 = 54.6 % -> 148/283 = 52.3 %. Smaller
  // segments instead (felzenszwalb_k 100): AUC 0.686 / 0.667, FP 5.6 %, FN
  // 52.7 %. With this and appearance_log_odds both 0 the segmentation is
  // not computed at all (step 4 is skipped).
  double segment_support_log_odds = 0.0;

  // --- Appearance cue (colour models learned online) ---
  // Histogram bins per colour channel, 2..32 (32 -> 32768 colour bins).
  // Default 32 (8 until the Lab per-pixel model; see appearance_lab).
  int appearance_bins = 32;
  // Per-frame decay of both colour histograms, (0, 1]. Default 0.9.
  double appearance_forgetting = 0.9;
  // Magnitude of the appearance evidence per frame, log-odds, >= 0
  // (0 disables the cue). Default 0 since the realistic worlds (baked light,
  // ambient occlusion): there the lower walls, darkened by occlusion, take
  // the lit grey tiles' Lab colour and the colour model called them floor
  // (train suite, pixel AUC of P(floor) below the horizon 0.61-0.75 on the
  // corridor and door runs). Chosen with the dense ground consistency and
  // the column boundary below on the train suite's validation runs (the
  // model refitted each time; DESIGN §2.3): colour off, floor_beyond AUC
  // 0.669, validation FN 170/290; colour only rejecting
  // (appearance_floor_cap 0, magnitude 1) 0.602, FN 210/299; the colour
  // model as it was, without the two, 0.537, FN 188/266. 2 before.
  double appearance_log_odds = 0.0;
  // Colour log-likelihood ratio giving the full magnitude, > 0. Default 1.
  double appearance_llr_scale = 1.0;
  // Strength of the uniform Dirichlet prior of each colour model, samples,
  // > 0. Default 50.
  double appearance_prior_samples = 50.0;
  // Colour space of the histograms: false = BGR, true = CIE Lab (OpenCV's
  // 8-bit Lab: lightness and the two colour axes apart, so that a slightly
  // warmer wall and a grey floor of one brightness fall in different bins).
  //
  // Default true, with footprint_reference, appearance_per_pixel and 32
  // bins, chosen on the train suite's validation runs (56-run subset,
  // `monofrontier train`, models refitted): floor_beyond AUC 0.613 -> 0.694,
  // floor_spread 0.580 -> 0.620; per track FP 15/269 -> 22/239, FN 31/71 ->
  // 25/70 (the BGR per-segment model with 8 bins before). Pixel AUC of
  // P(floor) below the horizon on train/corridor_a10_d2_s10000 0.63 -> 0.90.
  bool appearance_lab = true;
  // Also train the floor model on the strip of floor just ahead of the
  // robot: rows from footprint_rows (fraction of the image height) to the
  // bottom, columns within the middle footprint_cols of the width, below the
  // horizon (the floor the robot is about to drive onto, 0.66-0.75 m ahead for
  // the default camera; the assumption of appearance-based obstacle detection,
  // Ulrich & Nourbakhsh, AAAI 2000). False = seeds only.
  bool footprint_reference = true;
  // First row of the footprint strip, fraction of the height, (0.5, 1).
  double footprint_rows = 0.88;
  // Width of the footprint strip, fraction of the width, (0, 1].
  double footprint_cols = 0.4;
  // Appearance evidence per pixel (mean LLR of its 3×3 neighbourhood) instead
  // of per Felzenszwalb segment: segments of a floor and a wall of one
  // brightness leak into each other.
  bool appearance_per_pixel = true;
  // Upper clamp of the colour evidence in units of appearance_log_odds,
  // [0, 1]: 1 lets colour say "floor" as strongly as "non-floor"; 0 lets it
  // only reject (a colour never seen on the floor), never accept: a plain
  // wall of the floor's grey gains no floor belief from its colour.
  double appearance_floor_cap = 1.0;

  // --- Shading normalisation (step 1b) ---
  // The seeds (step 3) and the dense ground consistency (step 3b) work on
  //   N = 128 · (I + 4) / (G_σ * I + 4)
  // (I the working-scale grey image, G_σ a Gaussian of this σ, rounded to
  // 8 bits) instead of I: the texture relative to its neighbourhood, which
  // a smooth gain field (vignetting, light fall-off, a moving highlight)
  // and low-contrast shading leave alone. The corners are still found, and
  // the dense cue still gated by texture, in I: N has a ramp of width ~2σ on
  // either side of any edge, also on a plain wall's foot beside its floor
  // contact line, which moves with the floor. Working-scale pixels, [0, 50] (0 = off: I itself).
  // Default 3, chosen on train runs (floor pixel AUC below the horizon on a
  // rendered kinect_v1 desk run 0.37 -> 0.92, on six ideal-sensor runs
  // 0.88 -> 0.92; σ 2: 0.88, σ 4: 0.84, σ 8: 0.69 on the kinect run).
  double shading_normalisation_sigma = 3.0;

  // --- Dense ground consistency (the homography cue of [5], per pixel) ---
  // The seed baseline frame is warped into the current one by the ground
  // homography Hb. Per working-scale pixel below both frames' horizons whose
  // floor and at-infinity predictions differ by at least min_parallax_px,
  // with texture t (the larger 3×3-mean Sobel gradient magnitude of the two
  // images, grey levels per pixel, the baseline gain-matched to the current
  // frame's mean) of at least ground_consistency_min_gradient, the ratio
  // rho = r / t of the 3×3-mean residual |I − warp(I_base)| to the texture
  // is about the misregistration in pixels: floor texture registers (rho
  // small), a wall's texture, edges or shading does not. Evidence, added to
  // the recursive state like the seeds:
  //   rho < agree:         +ground_consistency_log_odds · (1 − rho / agree)
  //   rho > disagree:      −ground_consistency_log_odds · min(1, (rho − disagree) / disagree)
  // Untextured pixels get none (the column boundary and the prior carry them).
  // Log-odds per update, >= 0 (0 = off).
  // Default 1 (chosen with appearance_log_odds, see there).
  double ground_consistency_log_odds = 1.0;
  // Baseline of the dense cue: the newest updated frame at least this far
  // from the current camera (or the oldest of the seed_history kept),
  // metres, >= 0. Default 0.05, the seeds' baseline (the same frame): 0.15
  // gives more parallax (at 5 cm a wall 2.5 m ahead and the floor behind it
  // move within a pixel of each other) but measured worse on the validation
  // runs (floor_beyond AUC 0.627, FN 188/290 against 0.669, 170/290).
  double ground_consistency_baseline = 0.05;
  // Texture needed for evidence, grey levels per working-scale pixel, > 0.
  double ground_consistency_min_gradient = 4.0;
  // rho below which a pixel is floor evidence, > 0.
  double ground_consistency_agree = 0.5;
  // rho above which it is non-floor evidence, >= ground_consistency_agree.
  double ground_consistency_disagree = 1.5;

  // --- Column boundary (the floor is one run from the image bottom up) ---
  // Indoors, each image column below the horizon shows floor from the bottom
  // up to the contact line of whatever stands on it, and no floor above it
  // (floor seen again beyond an occluding corner lies in other columns). Per
  // published frame a boundary row b(u) per working-scale column is chosen
  // by dynamic programming over the columns, maximising
  //   Σ_u [ Σ_{v >= b(u)} e(u, v) − Σ_{horizon <= v < b(u)} e(u, v)
  //         + column_edge_weight · g(u, b(u)) ]
  //   − column_smoothness · Σ_u min(|b(u) − b(u−1)|, column_jump_px)
  // where e is the belief's deviation from the prior (log-odds, the
  // appearance cue included) and g the vertical grey-level step at the row,
  // |I(v) − I(v−2)| / 16 clamped to 1 (a contact line is a horizontal edge).
  // The published log-odds then gain +column_log_odds below the boundary and
  // −column_log_odds between the horizon and the boundary. The state that is
  // warped from frame to frame is not changed. 0 disables it. Default 1.0,
  // edge weight 4, smoothness 0.2, since the realistic worlds: with the
  // colour cue off and the dense ground consistency on, it is what lowers a
  // plain wall of the floor's grey below the horizon (its top edge of
  // skirting, its contact line), where no other cue has evidence. On eight
  // train runs the pixel AUC below the horizon went 0.749 -> 0.832 and the
  // IoU 0.765 -> 0.838 (colour, no column boundary, before). On the vertex-
  // lit worlds with the colour cue it had cost floor_beyond AUC (0.671
  // against 0.694 without it: its smoothness erased the narrow strips of
  // floor beside occluding corners), hence 0 then.
  double column_log_odds = 1.0;
  // Weight of the grey-level step at the boundary, log-odds units, >= 0.
  double column_edge_weight = 4.0;
  // Cost per working-scale pixel of boundary change between neighbouring
  // columns, log-odds units, >= 0.
  double column_smoothness = 0.2;
  // Largest change that is charged (an occluding corner lets the boundary
  // jump), working-scale pixels, >= 1.
  int column_jump_px = 6;

  // The belief is updated only once the camera has moved this far since the
  // last updated frame (the reference for tracking and prediction); until
  // then P(floor) is held. Metres, >= 0. Default 0.005.
  double min_update_translation = 0.005;
  // ... or turned this far, radians, >= 0. Default 0.005 (0.3°).
  double min_update_rotation = 0.005;
  // Fraction of the log-odds deviation from the prior kept per update where
  // it is floor evidence (L > L0), (0, 1]. Default 0.95 (1 = never forget).
  double retention = 0.95;
  // The same where it is non-floor evidence (L < L0), [0, 1]. The prediction
  // warps the belief by the ground homography, which moves floor pixels
  // exactly and anything else wrongly: a non-floor pixel (a wall, a desk leg,
  // a jamb) is carried to where the floor behind it would appear, and that is
  // where the floor that the object hid from the previous view appears as
  // the camera moves past it: the floor spreading out from behind an
  // occluding edge, which the floor cues read (DESIGN §2.4). Carried at
  // 0.95, an occluder's non-floor belief stayed on that floor for dozens of
  // frames. On ten train runs such floor (visible now, hidden from the
  // camera 8 frames back) stood at mean P(floor) 0.42, below the non-floor
  // pixels' 0.48; not carried (0), at 0.66, with the non-floor pixels at
  // 0.49, since their non-floor evidence is found again in every frame (the
  // dense ground consistency, the non-floor points, the column boundary).
  // The price is where that evidence is weak and only its sum over frames
  // rejects a wall: textured walls that look exactly like the floor (the
  // FloorSegmenter tests). Default 0, chosen on the train suite (DESIGN §2.3).
  double nonfloor_retention = 0.0;
  // |log-odds| clamp, > 0. Default 4 (P within [0.018, 0.982]).
  double max_log_odds = 4.0;
  // Prior P(floor) of pixels below the horizon, (0, 1). Default 0.6.
  double prior_below_horizon = 0.6;
  // Prior P(floor) of pixels above the horizon, (0, 1). Default 0.02.
  double prior_above_horizon = 0.02;

  // ABLATION ONLY: report the mask given by SetOracleMask() instead of
  // segmenting. Default false; never enable it in the detector proper.
  bool oracle_mode = false;

  // Returns an error naming the first bad field, e.g.
  // "floor_segmentation.working_scale: must be within (0, 1], got 0".
  Status Check() const;
};

class FloorSegmenter {
 public:
  // Checks the options, intrinsics and mount. Warns when the intrinsics carry
  // lens distortion.
  static Result<FloorSegmenter> Create(const FloorSegmentationOptions& options,
                                       const CameraIntrinsics& intrinsics,
                                       const CameraMount& mount);

  // Processes the next frame. `bgr`: CV_8UC3 (or CV_8UC1) of the intrinsics'
  // size; `gray`: CV_8UC1 of the same size or empty. The gray working image
  // is always derived from the reduced `bgr` (cheaper than reducing `gray`),
  // so `gray` is only checked; it is accepted for symmetry with the tracker.
  // `world_from_camera_odometry`: the camera pose from odometry (world z up,
  // floor at z = 0), e.g. WorldFromCamera(odometry_base_pose, mount).
  // Errors on bad image types/sizes, a camera on or below the floor, and in
  // oracle mode when no mask was set.
  Status Update(const cv::Mat& bgr, const cv::Mat& gray,
                const Eigen::Isometry3d& world_from_camera_odometry);

  // Oracle mode only (an error otherwise): the floor mask (CV_8UC1, full
  // image size, 255 = floor) that the next Update()s report. Kept until
  // replaced.
  Status SetOracleMask(const cv::Mat& mask);

  // P(floor), CV_32FC1, full image size, of the last / the previous Update().
  // Before any Update(): the prior of the camera at the mount on a robot at
  // the origin. The buffers are reused by later Update()s: clone() to keep.
  const cv::Mat& FloorProbability() const { return prob_cur_; }
  const cv::Mat& PreviousFloorProbability() const { return prob_prev_; }
  // Ground-plane homography previous image -> current image (the previous
  // Update()'s frame, whether or not it was a belief update; full-resolution
  // pixels) from odometry; identity after the first Update().
  Eigen::Matrix3d LastHomography() const { return homography_; }

  // Diagnostics of the last Update().
  struct Stats {
    bool updated = false;     // the belief was updated (the camera had moved)
    int tracked_points = 0;   // corners tracked successfully
    int floor_seeds = 0;      // agreeing with H
    int nonfloor_points = 0;  // disagreeing with H
    int segments = 0;         // Felzenszwalb segments
    double seeds_ms = 0.0;         // corner detection + tracking + classification
    double segmentation_ms = 0.0;  // Felzenszwalb
    double total_ms = 0.0;         // the whole Update()
  };
  const Stats& LastStats() const { return stats_; }
  // Felzenszwalb labels of the last Update() (CV_32SC1, working scale;
  // empty before the second frame, in oracle mode, and when neither the
  // segment support nor the colour model is on: then nothing segments).
  const cv::Mat& SegmentLabels() const { return labels_; }

 private:
  FloorSegmenter(const FloorSegmentationOptions& options, const CameraIntrinsics& intrinsics,
                 const CameraMount& mount);
  // Log-odds prior at working scale for the camera pose, and the horizon's
  // signed distance coefficients (a u + b v + c, full-res pixels, > 0 below).
  void ComputePrior(const Eigen::Isometry3d& world_from_camera, cv::Mat* prior,
                    cv::Mat* below, Eigen::Vector3d* horizon) const;
  // Felzenszwalb segmentation into labels_; returns the number of segments.
  // Smooths *small_color in place first (felzenszwalb_sigma): the appearance
  // cue after it learns and scores the smoothed colours, and for a grey
  // frame (whose working grey image is the same buffer) the keyframe kept
  // and the column boundary's edge term see the smoothed grey, as they
  // always have (the smoothing was in place before this was written down).
  // Not called when neither the segment support nor the colour model is on
  // (the defaults): a grey frame's keyframe and edge term then see the
  // unsmoothed grey.
  int Segment(cv::Mat* small_color);
  void PublishProbability(const cv::Mat& small_gray);
  // Adds the column-boundary evidence (see FloorSegmentationOptions) to `L`.
  void AddColumnBoundary(const cv::Mat& small_gray, cv::Mat* L);
  // The newest kept frame at least `distance` metres from the camera, or the
  // oldest kept (history_ must not be empty).
  struct Keyframe;
  const Keyframe* BaselineKeyframe(const Eigen::Isometry3d& world_from_camera,
                                   double distance) const;
  // 255 where a working-scale pixel lies more than `margin` full-resolution
  // pixels below `horizon` (coefficients as horizon_).
  void BelowHorizonMask(const Eigen::Vector3d& horizon, double margin, cv::Mat* mask) const;
  // Adds the dense ground-consistency evidence (see the options) to log_odds_.
  // base_gray / base_below: the baseline frame and its below-horizon mask,
  // Hb its ground homography to this frame, Hb_inf that of the plane at
  // infinity (working-scale pixels).
  // base_match / cur_match: step 1b's images (residual and texture);
  // base_gray / cur_gray: the grey images, whose texture gates the evidence
  // (step 1b turns a plain wall's foot into a ramp beside the contact line,
  // which moves with the floor).
  void GroundConsistencyEvidence(const cv::Mat& base_gray, const cv::Mat& base_match,
                                 const cv::Mat& base_below, const cv::Mat& cur_gray,
                                 const cv::Mat& cur_match, const cv::Mat& below,
                                 const Eigen::Matrix3d& Hb, const Eigen::Matrix3d& Hb_inf);
  // The segment holding p's whole 3×3 neighbourhood, or -1 (a boundary).
  int InteriorLabel(const cv::Point2f& p) const;
  // Learns the colour models from this frame and fills llr_ for the bins
  // present in it; unless appearance_per_pixel, also adds each segment's
  // appearance evidence to `delta` (log-odds per segment).
  void AppearanceEvidence(const cv::Mat& small_color, const cv::Mat& below,
                          const std::vector<cv::Point2f>& floor_seeds,
                          const std::vector<cv::Point2f>& nonfloor_points, int segments,
                          std::vector<float>* delta);

  FloorSegmentationOptions options_;
  CameraIntrinsics intrinsics_;
  CameraMount mount_;
  cv::Size small_size_;
  double scale_x_ = 0.25, scale_y_ = 0.25;  // actual working/full size ratios
  double scale_ = 0.25;                     // their mean, for pixel thresholds

  bool has_previous_ = false;
  bool has_reference_ = false;
  bool has_evidence_ = false;    // some update has run (the column step needs evidence)
  bool warned_height_ = false;
  Eigen::Isometry3d previous_pose_ = Eigen::Isometry3d::Identity();   // last frame
  Eigen::Isometry3d reference_pose_ = Eigen::Isometry3d::Identity();  // last updated frame
  Eigen::Matrix3d homography_ = Eigen::Matrix3d::Identity();
  cv::Mat norm_f_, norm_mean_;  // step 1b scratch (CV_32FC1)
  // The last seed_history updated frames (oldest first), for the seed
  // baseline: working-scale gray image, pose, horizon coefficients.
  struct Keyframe {
    cv::Mat gray_small;      // the grey image
    cv::Mat matching_small;  // step 1b's N (gray_small itself when off)
    Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
    Eigen::Vector3d horizon{0, 0, 0};
  };
  std::vector<Keyframe> history_;
  cv::Mat log_odds_;             // CV_32FC1 working scale
  cv::Mat appearance_;           // CV_32FC1 working scale, last appearance evidence
  std::vector<int> column_top_, column_back_, column_boundary_;  // AddColumnBoundary scratch
  std::vector<float> column_total_, column_above_, column_best_, column_next_, column_dt_;
  // GroundConsistencyEvidence scratch.
  cv::Mat gc_warped_, gc_valid_, gc_a_, gc_b_, gc_gx_, gc_gy_, gc_ta_, gc_tb_, gc_r_;
  cv::Mat gc_ga_, gc_gb_, gc_gate_;  // the gate of step 1b (grey images)
  std::vector<float> column_score_;
  cv::Mat bin_image_;            // CV_16UC1 working scale: colour bin per pixel
  cv::Mat prior_;                // CV_32FC1 working scale, current frame
  cv::Mat below_;                // CV_8UC1 working scale, 255 below the horizon
  Eigen::Vector3d horizon_{0, 0, 0};
  cv::Mat prob_cur_, prob_prev_;  // CV_32FC1 full size
  cv::Mat oracle_mask_;
  Stats stats_;

  // Segmentation scratch (kept to avoid per-frame allocation).
  cv::Mat labels_;  // CV_32SC1 working scale
  struct SegmentNode {  // union-find root data: size and threshold
    int size;
    float threshold;
  };
  std::vector<int> segment_parent_;  // union-find parents
  std::vector<int> edge_sq_;          // one row's squared colour differences
  std::vector<uint16_t> edge_bucket_;  // per edge code 2·pixel + (0 right, 1 down)
  std::vector<int> bucket_, bucket_next_;  // counting sort: bucket starts, write positions
  std::vector<uint32_t> sorted_codes_;     // edge codes by bucket
  std::vector<SegmentNode> segment_nodes_;
  std::vector<uint8_t> segment_in_large_;  // per pixel: in a segment >= min size (step 4)
  std::vector<int> compact_label_;  // root -> label

  // Appearance models (histograms over quantised BGR, decayed counts).
  std::vector<float> hist_floor_, hist_non_floor_;
  double samples_floor_ = 0.0, samples_non_floor_ = 0.0;
  std::vector<float> llr_;
  std::vector<uint32_t> llr_stamp_;  // llr_[i] is this frame's when llr_stamp_[i] == llr_generation_
  uint32_t llr_generation_ = 0;
  std::vector<cv::Point2f> interior_floor_seeds_, interior_nonfloor_points_;
};

}  // namespace monofrontier::detector
