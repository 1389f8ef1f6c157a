#pragma once

// The sparse-map baseline of the paper's Section 4 (DESIGN §5.6): a PTAM-like
// sparse monocular map on the given odometry, its 2-D occupancy grid and
// Yamauchi frontiers. Inputs are those of the CRF detector
// (detector/detector.h): images, odometry poses (world_from_camera, world z
// up, floor z = 0, camera optical frame x right, y down, z forward), the
// camera intrinsics and mount. No OpenGL, no ground truth.
//
// Per Process() call:
//  1. Tracking: pyramidal Lucas–Kanade from the previous frame, kept when
//     the backward track returns within klt_max_fb_error_px (forward–backward
//     check) and the point stays inside the image.
//  2. Detection: FAST corners (strongest first) fill a bucket grid of
//     bucket_cols x bucket_rows up to max_features in total, at least
//     min_feature_distance_px from every tracked feature.
//  3. Observations: each feature keeps its first observation and, whenever
//     the camera has moved observation_spacing_m since the last one kept, a
//     new one (at most max_observations; the oldest after the first are
//     dropped): the undistorted normalised image point and the odometry pose.
//  4. Triangulation: a feature becomes a map point when the least-squares
//     intersection of its kept rays and the current ray (the midpoint method
//     over all of them) has a parallax angle >= min_parallax_deg between the
//     first and the current ray at the point, depth in [min_depth_m,
//     max_depth_m] and reprojection error <= max_reprojection_px in every
//     view used. A map point is re-triangulated from its rays whenever its
//     feature keeps a new observation (accepted when it passes the same
//     checks). Poses are the odometry's, never refined: there is no bundle
//     adjustment and no loop closure, so the map carries the odometry drift.
//  5. Keyframes: the first frame, then whenever the camera has moved
//     keyframe_distance_m or turned keyframe_angle_deg since the last one.
//     At a keyframe the map points tracked in it are integrated into the
//     occupancy grid as one scan from its camera centre (baseline/
//     occupancy_grid.h); a map point whose track ends before it was ever
//     integrated is integrated once from the camera of its last observation.
//     The frontiers are recomputed after each keyframe.
//
// Deterministic: the same inputs give the same map, grid and frontiers,
// byte for byte (single-threaded OpenCV calls are not required).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "baseline/occupancy_grid.h"
#include "core/camera.h"
#include "core/status.h"

namespace monofrontier::baseline {

struct SparseMapOptions {
  int max_features = 300;               // features tracked at most, >= 1; default 300
  int bucket_cols = 8;                  // detection buckets across the image, >= 1;
                                        // default 8 (each holds max_features /
                                        // (bucket_cols x bucket_rows), at least 1)
  int bucket_rows = 6;                  // detection buckets down the image, >= 1; default 6
  int fast_threshold = 10;              // FAST intensity threshold, 1..255; default 10
  int min_feature_distance_px = 8;      // pixels between features, >= 1; default 8
  int border_px = 8;                    // no detection this close to the image border,
                                        // >= 0; default 8
  int klt_window_px = 21;               // Lucas–Kanade window side, odd, >= 5; default 21
  int klt_levels = 3;                   // pyramid levels above the image, 0..6; default 3
  double klt_max_fb_error_px = 1.0;     // pixels, forward–backward check, > 0; default 1
  double min_parallax_deg = 2.5;        // degrees, triangulation angle needed for a map
                                        // point, > 0; default 2.5
  double max_reprojection_px = 2.0;     // pixels, in every view used, > 0; default 2
  double min_depth_m = 0.2;             // metres, along the optical axis, > 0; default 0.2
  double max_depth_m = 10.0;            // metres, > min_depth_m; default 10
  double observation_spacing_m = 0.05;  // metres of camera motion between kept
                                        // observations, > 0; default 0.05
  int max_observations = 8;             // kept observations per feature, >= 2; default 8
  double keyframe_distance_m = 0.10;    // metres of camera motion between keyframes,
                                        // > 0; default 0.1
  double keyframe_angle_deg = 5.0;      // degrees of camera rotation between keyframes,
                                        // > 0; default 5
  OccupancyGridOptions grid;            // grid spec, height band, log-odds, frontier
                                        // size; defaults in baseline/occupancy_grid.h

  // Checks grid too. "sparse_map max_features: must be >= 1, got 0", ...
  Status Check() const;
};

// PTAM-like map statistics.
struct MapStats {
  int frames = 0;                   // Process() calls that succeeded
  int keyframes = 0;                // frames integrated into the grid
  int map_points = 0;               // triangulated points in the map
  int tracked_features = 0;         // features alive after this frame
  int tracked_map_points = 0;       // of them, already map points
  int detected_this_frame = 0;      // new features this frame
  int lost_this_frame = 0;          // features whose tracking failed this frame
  int triangulated_this_frame = 0;  // new map points this frame
  int rejected_this_frame = 0;      // triangulations over the parallax threshold
                                    // that failed the depth or reprojection check
  int points_in_band = 0;           // map points with height in the obstacle band
  int free_cells = 0;               // grid cells free
  int occupied_cells = 0;           // grid cells occupied
  int frontier_cells = 0;           // cells of kept frontier regions
  int frontier_regions = 0;         // kept frontier regions
  double process_ms = 0.0;          // milliseconds, wall time of the last Process()
};

class SparseMap {
 public:
  // Errors: options.Check(), intrinsics.Check(), mount.Check().
  static Result<std::unique_ptr<SparseMap>> Create(const SparseMapOptions& options,
                                                   const CameraIntrinsics& intrinsics,
                                                   const CameraMount& mount);
  ~SparseMap();

  // `image`: CV_8UC3 BGR or CV_8UC1 of the calibrated size; timestamps must
  // increase; the pose must be finite. On error the map is unchanged.
  // Errors, word for word:
  //   "sparse_map: image is 320x240 but the camera is 640x480"
  //   "sparse_map: images must be 8-bit BGR or grey"
  //   "sparse_map: timestamp 0.5 is not after the previous frame's 0.5"
  //   "sparse_map: odometry pose is not finite"
  Status Process(const cv::Mat& image, const Eigen::Isometry3d& world_from_camera,
                 double timestamp);

  // Integrates given map points seen from a camera centre as one scan and
  // updates the frontiers, exactly as a keyframe does; for tests and for
  // map points from elsewhere. The points are not added to MapPoints().
  void IntegratePoints(const Eigen::Vector3d& camera_in_world,
                       const std::vector<Eigen::Vector3d>& points_in_world);

  // --- Occupancy grid and frontiers (baseline/occupancy_grid.h) ---
  // CV_8UC1: 0 unknown, 128 free, 255 occupied; empty before the first
  // frame with an automatic grid spec.
  const cv::Mat& Grid() const { return grid_->Grid(); }
  // CV_8UC1, 255 = cell of a kept frontier region.
  cv::Mat FrontierMask() const { return grid_->FrontierMask(); }
  std::vector<FrontierRegion> Frontiers() const { return grid_->Frontiers(); }
  // A kept frontier cell centre within radius_m (inclusive) of `xy` (world
  // metres): the oracle's labelling rule for candidate edges.
  bool HasFrontierNear(const Eigen::Vector2d& xy, double radius_m) const {
    return grid_->HasFrontierNear(xy, radius_m);
  }
  const GridSpec& grid_spec() const { return grid_->spec(); }
  const OccupancyGrid& occupancy_grid() const { return *grid_; }
  // CV_8UC3 top-down picture of the grid (world y up; unknown grey, free
  // white, occupied black, frontier cells magenta) with the map points as
  // dots (red: in the obstacle band, blue: other heights).
  cv::Mat GridImage(int pixels_per_cell = 2) const;

  // --- Map ---
  MapStats stats() const;
  std::vector<Eigen::Vector3d> MapPoints() const;  // metres, world, in creation order

  const SparseMapOptions& options() const { return options_; }

 private:
  SparseMap() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<OccupancyGrid> grid_;
  SparseMapOptions options_;
};

}  // namespace monofrontier::baseline
