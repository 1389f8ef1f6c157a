#pragma once

// The base of a tracked vertical edge from its own motion (DESIGN §2.2).
//
// The lower end of a detected line is where its image contrast ends, which
// is not always the edge's floor contact. At an occluding corner the far
// side below the far surface's own floor contact is floor, and where that
// floor matches the near surface's paint the line stops there: its lower end
// then lies on the far floor, up to ~100 px above the true base, and every
// cue read at "the base" (the edge's depth from the ground plane, the floor
// boxes beside it) reads the far surface instead.
//
// A vertical world line and the camera centre span a plane: for the image
// line l = x_top × x_bottom (homogeneous pixels) its normal in the camera
// frame is Kᵀ l, in the world R·Kᵀ l. Two views of one edge, `baseline_frames`
// apart with the odometry poses, give two such planes; where they meet the
// floor (world z = 0) is the edge's base, from two 2×2 equations
//   n_xy · b = n_xy · c_xy + n_z · c_z   (c the camera centre, per view).
// The planes' angle is the change of bearing of the edge; below
// `min_bearing_change_deg` (little sideways motion relative to the edge)
// the estimate is dropped, and so is one that a view in between does not
// see within `max_residual_px` of the estimated edge (the tracker moved to
// another line inside the window: a jump of a few pixels is a large bearing
// change). Each frame of a track gives one estimate; the base is the
// component-wise median of the last `median_frames` of them.
//
// Update() moves a track's lower end down along its line to the row of
// that base in the current image, when that row lies between
// `min_extension_px` and `max_extension_px` below the detected end (the end
// goes to the last image row when the base is below the image). A base above
// the detected end is left alone: a line never extends past its contact
// but for a reflection in a glossy floor, and it keeps its end then.
// Only the lower end changes; tracking keeps the detected lines.

#include <deque>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/status.h"
#include "detector/types.h"

namespace monofrontier::detector {

// Off by default (DESIGN §2.2; figures in README "The lower end of a track
// from its own motion" and "what the true base waits for"): on the `train`
// suite the ends become right and the kinect_v1 corridors' frontier tracks
// are found, but as many false positives appear in the door worlds, where
// the floor map calls lower walls and skirting floor; the cross-validated
// balanced error is the same as with the detected ends.
struct BaseTriangulationOptions {
  // Off (the default): Update() returns the lines as detected and keeps no
  // state.
  bool enabled = false;
  // Frames between the two views, 1..60. Default 8.
  int baseline_frames = 8;
  // Smallest angle between the two back-projected planes, degrees, > 0.
  // Default 0.5 (about 5 px of bearing change at f = 525).
  double min_bearing_change_deg = 0.5;
  // Estimates in the running median, 1..60. Default 9.
  int median_frames = 9;
  // The lower end moves down by at least this and at most max_extension_px,
  // pixels; 0 <= min < max. Defaults 4 and 200.
  double min_extension_px = 4.0;
  double max_extension_px = 200.0;
  // The error of a line's column, pixels (> 0, default 0.5), and how many
  // of the base row's resulting standard deviations an extension must
  // clear (>= 0, default 2): sigma_row = |v - cy| · sqrt(2) · line_sigma_px /
  // (fx · sin(angle between the planes)), the medians over the estimates.
  double line_sigma_px = 0.5;
  double min_significance = 2.0;
  // Every view in between must see its line within this distance of the
  // estimated edge's image (the line's midpoint), pixels, > 0. Default 1.5.
  double max_residual_px = 1.5;

  // "base_triangulation.baseline_frames: must be in 1..60, got 0".
  Status Check() const;
};

class BaseTriangulator {
 public:
  // Requires options.Check() to pass.
  explicit BaseTriangulator(const BaseTriangulationOptions& options,
                            const CameraIntrinsics& intrinsics);

  // Records this frame's tracks (their detected lines) with the camera pose
  // (camera in world, world z up, floor at z = 0) and returns the tracks
  // with their lower ends corrected (same order). Tracks absent this frame
  // are forgotten.
  std::vector<Track> Update(const std::vector<Track>& tracks,
                            const Eigen::Isometry3d& world_from_camera);

  // The floor point (x, y) where the back-projected planes of `a` (seen
  // from `world_from_a`) and `b` meet, or false when the planes are closer
  // than `min_bearing_change_deg` or the point lies behind either camera.
  bool Triangulate(const LineSegment& a, const Eigen::Isometry3d& world_from_a,
                   const LineSegment& b, const Eigen::Isometry3d& world_from_b,
                   Eigen::Vector2d* base, double* relative_sigma = nullptr) const;

  void Reset() { state_.clear(); }

 private:
  struct View {
    LineSegment line;
    Eigen::Isometry3d pose;
  };
  struct State {
    std::deque<View, Eigen::aligned_allocator<View>> views;  // oldest first
    std::deque<Eigen::Vector2d, Eigen::aligned_allocator<Eigen::Vector2d>> bases;
    std::deque<double> sigmas;  // relative depth error of each base
  };
  bool Consistent(const Eigen::Vector2d& base, const State& st) const;
  BaseTriangulationOptions options_;
  CameraIntrinsics intrinsics_;
  std::unordered_map<int, State> state_;
};

}  // namespace monofrontier::detector
