#include "baseline/sparse_map.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <sstream>
#include <utility>

namespace monofrontier::baseline {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

std::string Number(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

double RotationAngle(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// One kept observation of a feature.
struct Observation {
  Vector2d normalized{0, 0};  // undistorted normalised image point
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
};

struct Feature {
  cv::Point2f pixel;
  std::vector<Observation> kept;  // kept[0] is the first observation
  int map_point = -1;             // index into Impl::points, or -1
};

struct MapPoint {
  Vector3d position{0, 0, 0};
  bool integrated = false;  // part of some scan already
};

}  // namespace

struct SparseMap::Impl {
  CameraIntrinsics intrinsics;
  CameraMount mount;
  std::vector<Feature> features;
  std::vector<MapPoint> points;
  std::vector<cv::Mat> previous_pyramid;
  cv::Mat gray;
  Eigen::Isometry3d previous_pose = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d keyframe_pose = Eigen::Isometry3d::Identity();
  double last_timestamp = 0.0;
  int points_in_band = 0;
  MapStats stats;
  // Scans waiting for the next keyframe: map points whose track ended
  // before they were integrated, with the camera that last saw them.
  std::vector<std::pair<Vector3d, std::vector<Vector3d>>> pending;

  bool Normalize(const cv::Point2f& pixel, Vector2d* out) const {
    const Vector2d d((pixel.x - intrinsics.cx) / intrinsics.fx,
                     (pixel.y - intrinsics.cy) / intrinsics.fy);
    if (intrinsics.distortion.IsZero()) {
      *out = d;
      return true;
    }
    return intrinsics.distortion.Undistort(d, out);
  }
};

Status SparseMapOptions::Check() const {
  OptionCheck check("sparse_map");
  const auto positive = [&check](const char* name, double v) {
    check.That(v > 0.0 && std::isfinite(v), name, "> 0", v);
  };
  check.AtLeast("max_features", max_features, 1)
      .AtLeast("bucket_cols", bucket_cols, 1)
      .AtLeast("bucket_rows", bucket_rows, 1)
      .InRange("fast_threshold", fast_threshold, 1, 255)
      .AtLeast("min_feature_distance_px", min_feature_distance_px, 1)
      .AtLeast("border_px", border_px, 0)
      .That(klt_window_px >= 5 && klt_window_px % 2 == 1, "klt_window_px", "odd and >= 5",
            klt_window_px)
      .InRange("klt_levels", klt_levels, 0, 6);
  positive("klt_max_fb_error_px", klt_max_fb_error_px);
  positive("min_parallax_deg", min_parallax_deg);
  positive("max_reprojection_px", max_reprojection_px);
  positive("min_depth_m", min_depth_m);
  check.That(max_depth_m > min_depth_m && std::isfinite(max_depth_m), "max_depth_m",
             "> min_depth_m (" + FormatOptionValue(min_depth_m) + ")", max_depth_m);
  positive("observation_spacing_m", observation_spacing_m);
  check.AtLeast("max_observations", max_observations, 2);
  positive("keyframe_distance_m", keyframe_distance_m);
  positive("keyframe_angle_deg", keyframe_angle_deg);
  MF_RETURN_IF_ERROR(check.status());
  Status grid_status = grid.Check();
  if (!grid_status.ok()) return Error{"sparse_map." + grid_status.error().message};
  return Status::Ok();
}

Result<std::unique_ptr<SparseMap>> SparseMap::Create(const SparseMapOptions& options,
                                                     const CameraIntrinsics& intrinsics,
                                                     const CameraMount& mount) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_RETURN_IF_ERROR(intrinsics.Check());
  MF_RETURN_IF_ERROR(mount.Check());
  MF_ASSIGN_OR_RETURN(auto grid, OccupancyGrid::Create(options.grid));
  std::unique_ptr<SparseMap> map(new SparseMap());
  map->options_ = options;
  map->grid_ = std::make_unique<OccupancyGrid>(std::move(grid));
  map->impl_ = std::make_unique<Impl>();
  map->impl_->intrinsics = intrinsics;
  map->impl_->mount = mount;
  return map;
}

SparseMap::~SparseMap() = default;

namespace {

// Least-squares intersection of the rays of `views` (the midpoint method);
// checks the parallax between the first and the last view at the point,
// then depth and reprojection in every view. Returns false with
// *parallax_ok telling whether the parallax test passed.
bool Triangulate(const std::vector<const Observation*>& views, const SparseMapOptions& options,
                 const CameraIntrinsics& intrinsics, Vector3d* point, bool* parallax_ok) {
  *parallax_ok = false;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Vector3d b = Vector3d::Zero();
  for (const Observation* o : views) {
    const Vector3d d = (o->world_from_camera.linear() * o->normalized.homogeneous()).normalized();
    const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += m;
    b += m * o->world_from_camera.translation();
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(a);
  if (ldlt.info() != Eigen::Success || !(std::abs(a.determinant()) > 1e-12)) return false;
  const Vector3d x = ldlt.solve(b);
  if (!x.allFinite()) return false;
  const Vector3d to_first = x - views.front()->world_from_camera.translation();
  const Vector3d to_last = x - views.back()->world_from_camera.translation();
  const double cos_parallax = to_first.normalized().dot(to_last.normalized());
  if (!(cos_parallax <= std::cos(options.min_parallax_deg * M_PI / 180.0))) return false;
  *parallax_ok = true;
  for (const Observation* o : views) {
    const Vector3d p = o->world_from_camera.inverse() * x;
    if (!(p.z() >= options.min_depth_m && p.z() <= options.max_depth_m)) return false;
    const Vector2d e = p.head<2>() / p.z() - o->normalized;
    if (Vector2d(e.x() * intrinsics.fx, e.y() * intrinsics.fy).norm() >
        options.max_reprojection_px) {
      return false;
    }
  }
  *point = x;
  return true;
}

}  // namespace

Status SparseMap::Process(const cv::Mat& image, const Eigen::Isometry3d& world_from_camera,
                          double timestamp) {
  const auto start = std::chrono::steady_clock::now();
  Impl& s = *impl_;
  const CameraIntrinsics& k = s.intrinsics;
  if (image.cols != k.width || image.rows != k.height) {
    return Error{"sparse_map: image is " + std::to_string(image.cols) + "x" +
                 std::to_string(image.rows) + " but the camera is " + std::to_string(k.width) +
                 "x" + std::to_string(k.height)};
  }
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    return Error{"sparse_map: images must be 8-bit BGR or grey"};
  }
  if (s.stats.frames > 0 && !(timestamp > s.last_timestamp)) {
    return Error{"sparse_map: timestamp " + Number(timestamp) +
                 " is not after the previous frame's " + Number(s.last_timestamp)};
  }
  if (!world_from_camera.matrix().allFinite() || !std::isfinite(timestamp)) {
    return Error{"sparse_map: odometry pose is not finite"};
  }

  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, s.gray, cv::COLOR_BGR2GRAY);
  } else {
    image.copyTo(s.gray);
  }
  const cv::Size window(options_.klt_window_px, options_.klt_window_px);
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(s.gray, pyramid, window, options_.klt_levels);

  MapStats& stats = s.stats;
  stats.detected_this_frame = stats.lost_this_frame = 0;
  stats.triangulated_this_frame = stats.rejected_this_frame = 0;

  // 1. Track with the forward-backward check.
  std::vector<Feature> alive;
  alive.reserve(s.features.size());
  if (!s.features.empty() && !s.previous_pyramid.empty()) {
    std::vector<cv::Point2f> previous, forward, backward;
    previous.reserve(s.features.size());
    for (const Feature& f : s.features) previous.push_back(f.pixel);
    std::vector<uint8_t> ok_forward, ok_backward;
    std::vector<float> error;
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.03);
    cv::calcOpticalFlowPyrLK(s.previous_pyramid, pyramid, previous, forward, ok_forward, error,
                             window, options_.klt_levels, criteria);
    backward = previous;
    cv::calcOpticalFlowPyrLK(pyramid, s.previous_pyramid, forward, backward, ok_backward, error,
                             window, options_.klt_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    const double fb2 = options_.klt_max_fb_error_px * options_.klt_max_fb_error_px;
    std::vector<Vector3d> ended;
    for (size_t i = 0; i < s.features.size(); ++i) {
      const cv::Point2f& p = forward[i];
      const cv::Point2f d = backward[i] - previous[i];
      const bool inside = p.x >= 0 && p.y >= 0 && p.x <= k.width - 1 && p.y <= k.height - 1;
      if (ok_forward[i] && ok_backward[i] && inside && d.dot(d) <= fb2) {
        alive.push_back(std::move(s.features[i]));
        alive.back().pixel = p;
        continue;
      }
      ++stats.lost_this_frame;
      const int mp = s.features[i].map_point;
      if (mp >= 0 && !s.points[mp].integrated) {
        s.points[mp].integrated = true;
        ended.push_back(s.points[mp].position);
      }
    }
    if (!ended.empty()) s.pending.emplace_back(s.previous_pose.translation(), std::move(ended));
  }

  // 2. Observations, triangulation and refinement.
  const Vector3d centre = world_from_camera.translation();
  std::vector<Feature> tracked;
  tracked.reserve(alive.size() + options_.max_features);
  std::vector<const Observation*> views;
  for (Feature& f : alive) {
    Observation current;
    current.world_from_camera = world_from_camera;
    if (!s.Normalize(f.pixel, &current.normalized)) {
      ++stats.lost_this_frame;
      continue;
    }
    const bool keep = (centre - f.kept.back().world_from_camera.translation()).norm() >=
                      options_.observation_spacing_m;
    if (f.map_point < 0 || keep) {
      views.clear();
      for (const Observation& o : f.kept) views.push_back(&o);
      views.push_back(&current);
      Vector3d x;
      bool parallax_ok = false;
      if (Triangulate(views, options_, k, &x, &parallax_ok)) {
        if (f.map_point < 0) {
          f.map_point = static_cast<int>(s.points.size());
          s.points.push_back(MapPoint{x, false});
          ++stats.triangulated_this_frame;
        } else {
          s.points[f.map_point].position = x;
        }
      } else if (parallax_ok && f.map_point < 0) {
        ++stats.rejected_this_frame;
      }
    }
    if (keep) {
      if (static_cast<int>(f.kept.size()) >= options_.max_observations) {
        f.kept.erase(f.kept.begin() + 1);
      }
      f.kept.push_back(current);
    }
    tracked.push_back(std::move(f));
  }

  // 3. Detect new features into the buckets that have room.
  const int buckets = options_.bucket_cols * options_.bucket_rows;
  const int per_bucket = std::max(1, options_.max_features / buckets);
  if (static_cast<int>(tracked.size()) < options_.max_features) {
    const auto bucket_of = [&](const cv::Point2f& p) {
      const int bx = std::min(static_cast<int>(p.x * options_.bucket_cols / k.width),
                              options_.bucket_cols - 1);
      const int by = std::min(static_cast<int>(p.y * options_.bucket_rows / k.height),
                              options_.bucket_rows - 1);
      return by * options_.bucket_cols + bx;
    };
    std::vector<int> count(buckets, 0);
    // Spacing lookup: cells of min_feature_distance_px holding feature indices.
    const int spacing = options_.min_feature_distance_px;
    const int grid_cols = k.width / spacing + 1, grid_rows = k.height / spacing + 1;
    std::vector<std::vector<cv::Point2f>> near(static_cast<size_t>(grid_cols) * grid_rows);
    const auto add_near = [&](const cv::Point2f& p) {
      near[static_cast<int>(p.y) / spacing * grid_cols + static_cast<int>(p.x) / spacing].push_back(
          p);
    };
    for (const Feature& f : tracked) {
      ++count[bucket_of(f.pixel)];
      add_near(f.pixel);
    }
    const auto too_close = [&](const cv::Point2f& p) {
      const int gx = static_cast<int>(p.x) / spacing, gy = static_cast<int>(p.y) / spacing;
      for (int y = std::max(gy - 1, 0); y <= std::min(gy + 1, grid_rows - 1); ++y) {
        for (int x = std::max(gx - 1, 0); x <= std::min(gx + 1, grid_cols - 1); ++x) {
          for (const cv::Point2f& q : near[y * grid_cols + x]) {
            const cv::Point2f d = p - q;
            if (d.dot(d) < spacing * spacing) return true;
          }
        }
      }
      return false;
    };
    // FAST only in the buckets that have room (plus the 3-pixel circle
    // around them); corners are kept by the bucket that holds them.
    std::vector<cv::KeyPoint> corners, found;
    for (int b = 0; b < buckets; ++b) {
      if (count[b] >= per_bucket) continue;
      const int bx = b % options_.bucket_cols, by = b / options_.bucket_cols;
      const cv::Rect cell(
          bx * k.width / options_.bucket_cols, by * k.height / options_.bucket_rows,
          (bx + 1) * k.width / options_.bucket_cols - bx * k.width / options_.bucket_cols,
          (by + 1) * k.height / options_.bucket_rows - by * k.height / options_.bucket_rows);
      const cv::Rect padded =
          (cell - cv::Point(3, 3) + cv::Size(6, 6)) & cv::Rect(0, 0, k.width, k.height);
      cv::FAST(s.gray(padded), found, options_.fast_threshold, true);
      for (cv::KeyPoint& c : found) {
        c.pt += cv::Point2f(padded.tl());
        if (bucket_of(c.pt) == b) corners.push_back(c);
      }
    }
    std::stable_sort(corners.begin(), corners.end(),
                     [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
                       if (a.response != b.response) return a.response > b.response;
                       if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
                       return a.pt.x < b.pt.x;
                     });
    const int border = options_.border_px;
    for (const cv::KeyPoint& c : corners) {
      if (static_cast<int>(tracked.size()) >= options_.max_features) break;
      const cv::Point2f& p = c.pt;
      if (p.x < border || p.y < border || p.x > k.width - 1 - border ||
          p.y > k.height - 1 - border) {
        continue;
      }
      const int b = bucket_of(p);
      if (count[b] >= per_bucket || too_close(p)) continue;
      Feature f;
      f.pixel = p;
      Observation first;
      first.world_from_camera = world_from_camera;
      if (!s.Normalize(p, &first.normalized)) continue;
      f.kept.push_back(first);
      ++count[b];
      add_near(p);
      tracked.push_back(std::move(f));
      ++stats.detected_this_frame;
    }
  }
  s.features = std::move(tracked);

  // 4. Keyframe: integrate the map points tracked in it, and pending ones.
  const bool keyframe =
      stats.frames == 0 ||
      (centre - s.keyframe_pose.translation()).norm() >= options_.keyframe_distance_m ||
      RotationAngle(s.keyframe_pose, world_from_camera) >=
          options_.keyframe_angle_deg * M_PI / 180.0;
  if (keyframe) {
    std::vector<Vector3d> seen;
    for (const Feature& f : s.features) {
      if (f.map_point < 0) continue;
      s.points[f.map_point].integrated = true;
      seen.push_back(s.points[f.map_point].position);
    }
    grid_->Allocate(centre.head<2>());
    for (const auto& [camera, points] : s.pending) grid_->IntegrateScan(camera, points);
    s.pending.clear();
    grid_->IntegrateScan(centre, seen);
    grid_->UpdateFrontiers();
    s.keyframe_pose = world_from_camera;
    ++stats.keyframes;
  }

  s.previous_pyramid = std::move(pyramid);
  s.previous_pose = world_from_camera;
  s.last_timestamp = timestamp;
  ++stats.frames;
  stats.process_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return Status::Ok();
}

void SparseMap::IntegratePoints(const Eigen::Vector3d& camera_in_world,
                                const std::vector<Eigen::Vector3d>& points_in_world) {
  grid_->Integrate(camera_in_world, points_in_world);
}

MapStats SparseMap::stats() const {
  MapStats out = impl_->stats;
  out.map_points = static_cast<int>(impl_->points.size());
  out.tracked_features = static_cast<int>(impl_->features.size());
  out.tracked_map_points = 0;
  for (const Feature& f : impl_->features) out.tracked_map_points += f.map_point >= 0;
  out.points_in_band = 0;
  const OccupancyGridOptions& g = options_.grid;
  for (const MapPoint& p : impl_->points) {
    out.points_in_band += p.position.z() >= g.band_min_m && p.position.z() <= g.band_max_m;
  }
  out.free_cells = grid_->free_cells();
  out.occupied_cells = grid_->occupied_cells();
  out.frontier_cells = grid_->frontier_cells();
  out.frontier_regions = static_cast<int>(grid_->Frontiers().size());
  return out;
}

std::vector<Eigen::Vector3d> SparseMap::MapPoints() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(impl_->points.size());
  for (const MapPoint& p : impl_->points) out.push_back(p.position);
  return out;
}

cv::Mat SparseMap::GridImage(int pixels_per_cell) const {
  pixels_per_cell = std::max(pixels_per_cell, 1);
  cv::Mat image = grid_->Image(pixels_per_cell);
  if (image.empty()) return image;
  const GridSpec& spec = grid_->spec();
  const OccupancyGridOptions& g = options_.grid;
  for (const MapPoint& p : impl_->points) {
    const Eigen::Vector2i c = grid_->CellOf(p.position.head<2>());
    if (!grid_->InGrid(c.x(), c.y())) continue;
    const bool in_band = p.position.z() >= g.band_min_m && p.position.z() <= g.band_max_m;
    const cv::Point centre(c.x() * pixels_per_cell + pixels_per_cell / 2,
                           (spec.rows - 1 - c.y()) * pixels_per_cell + pixels_per_cell / 2);
    image.at<cv::Vec3b>(centre) = in_band ? cv::Vec3b(0, 0, 255) : cv::Vec3b(255, 128, 0);
  }
  return image;
}

}  // namespace monofrontier::baseline
