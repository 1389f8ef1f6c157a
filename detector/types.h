#pragma once

// Shared types of the frontier detector (DESIGN §2). Pixels follow OpenCV:
// (u, v) = (0, 0) is the centre of the top-left pixel, v grows downwards.
// The detector sees only images, odometry, intrinsics and the mount: no
// OpenGL, renderer or oracle (it runs on real footage).

#include <limits>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace monofrontier::detector {

// A line segment in the image; `bottom` is the end with the larger v.
struct LineSegment {
  Eigen::Vector2d bottom{0, 0};  // pixels
  Eigen::Vector2d top{0, 0};     // pixels
  double Length() const { return (bottom - top).norm(); }
};

// Per-frame observations of one track (DESIGN §2.4, §2.5).
struct Observation {
  // z1: observed minus homography-predicted floor fraction in the patches
  // beside the edge, averaged over patches (dimensionless, [-1, 1]).
  double floor_spread = 0.0;
  // z2: change of the flow discontinuity across the line, pixels/frame.
  double flow_spread = 0.0;
  bool valid = false;  // false when the patches left the image or had no data

  // Geometric cues (ObservationSequence::Update with the camera motion;
  // detector/observations.h documents the geometry). NaN = not measured.
  // Parallax fraction of the far side: 0 = at the edge's depth, -> 1 = at
  // infinity, over the observation window.
  double parallax = std::numeric_limits<double>::quiet_NaN();
  // Far side's parallax fraction minus the near side's.
  double parallax_contrast = std::numeric_limits<double>::quiet_NaN();
  // Mean P(floor) above the base row on the far side (floor that goes on
  // behind the edge), [0, 1].
  double floor_beyond = std::numeric_limits<double>::quiet_NaN();
  // The larger of the two sides' mean P(floor) above the base row, [0, 1].
  double floor_side_max = std::numeric_limits<double>::quiet_NaN();
  // Height above the floor of the line's upper end, metres, the largest
  // over the track's frames so far: the line stands on the floor point
  // under its lower end, and its upper end's ray meets that vertical
  // (detector/observations.h). NaN until measured.
  double top_height = std::numeric_limits<double>::quiet_NaN();
};

// One tracked vertical line at the current frame.
struct Track {
  int id = 0;              // stable over the track's life, >= 1
  LineSegment line;        // current image line
  int first_frame = 0;     // frame index of the birth
  int last_seen = 0;       // last frame a detection was associated
  int age = 0;             // frames since birth
  int missed = 0;          // consecutive frames without a detection (coasting)
  // Dense flow (CV_32FC2, previous -> current frame, pixels) inside `patch`
  // (a rectangle of the current image around the line), computed this frame.
  cv::Rect patch;
  cv::Mat patch_flow;
};

}  // namespace monofrontier::detector
