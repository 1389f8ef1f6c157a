#include "detector/floor_segmentation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "detector/ground_homography.h"

namespace monofrontier::detector {
namespace {

// OpenCV 4.6 builds its BGR -> Lab lookup tables on the first
// cvtColor(COLOR_BGR2Lab) behind an unguarded `static bool initialized`
// (initLabTabs in imgproc's color_lab.cpp): detectors on two worker threads
// converting their first frames at once both built them, one thread's
// tables were lost (the 4.7 MB in 9 blocks LeakSanitizer reported from
// cv::hal::cvtBGRtoLab in ExternalGl.FailuresAreRecordedPerRunAndMethodAndTheRestGoesOn)
// and a thread could read tables the other was still writing. Built once,
// before any detector converts a frame.
void BuildOpenCvLabTablesOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    const cv::Mat pixel(1, 1, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::Mat lab;
    cv::cvtColor(pixel, lab, cv::COLOR_BGR2Lab);
  });
}

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

float Logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

cv::Matx33d ToCv(const Eigen::Matrix3d& m) {
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m(r, c);
  return out;
}

// Box-filtered downsampling. Halving with INTER_LINEAR to exactly half the
// size averages 2×2 blocks, so repeated halvings equal INTER_AREA (to 1 grey
// level) at a third of its cost; any remaining factor goes through
// INTER_AREA.
void Downsample(const cv::Mat& src, cv::Size size, cv::Mat* dst) {
  cv::Mat current = src;
  while (current.cols >= 2 * size.width && current.rows >= 2 * size.height &&
         current.cols % 2 == 0 && current.rows % 2 == 0) {
    cv::Mat half;
    cv::resize(current, half, cv::Size(current.cols / 2, current.rows / 2), 0, 0,
               cv::INTER_LINEAR);
    current = half;
  }
  if (current.size() == size) {
    *dst = current.data == src.data ? current.clone() : current;
  } else {
    cv::resize(current, *dst, size, 0, 0, cv::INTER_AREA);
  }
}

}  // namespace

Status FloorSegmentationOptions::Check() const {
  constexpr auto kOpen = OptionCheck::kOpen;
  constexpr auto kOpenClosed = OptionCheck::kOpenClosed;
  return OptionCheck("floor_segmentation")
      .In("working_scale", working_scale, 0, 1, kOpenClosed)
      .AtLeast("max_seeds", max_seeds, 1)
      .In("seed_quality", seed_quality, 0, 1, kOpen)
      .Ge("seed_min_distance", seed_min_distance, 1, "pixel")
      .That(lk_window >= 3 && lk_window % 2 == 1, "lk_window", "an odd number >= 3", lk_window)
      .InRange("lk_levels", lk_levels, 0, 5)
      .Gt("forward_backward_px", forward_backward_px, 0, "pixels")
      .Gt("seed_residual_px", seed_residual_px, 0, "pixels")
      .That(nonfloor_residual_px >= seed_residual_px, "nonfloor_residual_px", ">= seed_residual_px",
            nonfloor_residual_px)
      .Ge("min_parallax_px", min_parallax_px, 0, "pixels")
      .Ge("seed_baseline", seed_baseline, 0, "metres")
      .InRange("seed_history", seed_history, 1, 64)
      .Ge("horizon_margin_px", horizon_margin_px, 0, "pixels")
      .In("felzenszwalb_sigma", felzenszwalb_sigma, 0, 10, OptionCheck::kClosed, "pixels")
      .Gt("felzenszwalb_k", felzenszwalb_k, 0)
      .AtLeast("felzenszwalb_min_size", felzenszwalb_min_size, 1, "pixel")
      .Ge("seed_hit_log_odds", seed_hit_log_odds, 0)
      .Ge("seed_miss_log_odds", seed_miss_log_odds, 0)
      .InRange("seed_radius", seed_radius, 0, 10, "pixels")
      .Ge("segment_support_log_odds", segment_support_log_odds, 0)
      .InRange("appearance_bins", appearance_bins, 2, 32)
      .In("appearance_forgetting", appearance_forgetting, 0, 1, kOpenClosed)
      .Ge("appearance_log_odds", appearance_log_odds, 0)
      .Gt("appearance_llr_scale", appearance_llr_scale, 0)
      .Gt("appearance_prior_samples", appearance_prior_samples, 0)
      .In("footprint_rows", footprint_rows, 0.5, 1, kOpen)
      .In("footprint_cols", footprint_cols, 0, 1, kOpenClosed)
      .Ge("min_update_translation", min_update_translation, 0, "metres")
      .Ge("min_update_rotation", min_update_rotation, 0, "radians")
      .In("retention", retention, 0, 1, kOpenClosed)
      .In("nonfloor_retention", nonfloor_retention, 0, 1, OptionCheck::kClosed)
      .That(max_log_odds > 0.0 && std::isfinite(max_log_odds), "max_log_odds", "> 0 and finite",
            max_log_odds)
      .In("appearance_floor_cap", appearance_floor_cap, 0, 1, OptionCheck::kClosed)
      .In("shading_normalisation_sigma", shading_normalisation_sigma, 0, 50, OptionCheck::kClosed,
          "pixels")
      .Ge("ground_consistency_log_odds", ground_consistency_log_odds, 0)
      .Ge("ground_consistency_baseline", ground_consistency_baseline, 0, "metres")
      .Gt("ground_consistency_min_gradient", ground_consistency_min_gradient, 0)
      .Gt("ground_consistency_agree", ground_consistency_agree, 0)
      .That(ground_consistency_disagree >= ground_consistency_agree &&
                std::isfinite(ground_consistency_disagree),
            "ground_consistency_disagree", ">= ground_consistency_agree and finite",
            ground_consistency_disagree)
      .Ge("column_log_odds", column_log_odds, 0)
      .Ge("column_edge_weight", column_edge_weight, 0)
      .Ge("column_smoothness", column_smoothness, 0)
      .AtLeast("column_jump_px", column_jump_px, 1, "pixel")
      .In("prior_below_horizon", prior_below_horizon, 0, 1, kOpen)
      .In("prior_above_horizon", prior_above_horizon, 0, 1, kOpen);
}

FloorSegmenter::FloorSegmenter(const FloorSegmentationOptions& options,
                               const CameraIntrinsics& intrinsics, const CameraMount& mount)
    : options_(options), intrinsics_(intrinsics), mount_(mount) {
  if (options.appearance_lab) BuildOpenCvLabTablesOnce();
  small_size_.width = std::max(1, static_cast<int>(std::lround(intrinsics.width * options.working_scale)));
  small_size_.height =
      std::max(1, static_cast<int>(std::lround(intrinsics.height * options.working_scale)));
  scale_x_ = static_cast<double>(small_size_.width) / intrinsics.width;
  scale_y_ = static_cast<double>(small_size_.height) / intrinsics.height;
  scale_ = 0.5 * (scale_x_ + scale_y_);
  ComputePrior(WorldFromCamera(Pose2{}, mount), &prior_, &below_, &horizon_);
  log_odds_ = prior_.clone();
  appearance_ = cv::Mat::zeros(small_size_, CV_32FC1);
  PublishProbability(cv::Mat());
  prob_prev_ = prob_cur_.clone();
}

Result<FloorSegmenter> FloorSegmenter::Create(const FloorSegmentationOptions& options,
                                              const CameraIntrinsics& intrinsics,
                                              const CameraMount& mount) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_RETURN_IF_ERROR(intrinsics.Check());
  MF_RETURN_IF_ERROR(mount.Check());
  if (!intrinsics.distortion.IsZero()) {
    std::fprintf(stderr,
                 "warning: FloorSegmenter: the camera has lens distortion; the ground "
                 "homography assumes undistorted images (undistort the frames first)\n");
  }
  return FloorSegmenter(options, intrinsics, mount);
}

void FloorSegmenter::ComputePrior(const Eigen::Isometry3d& world_from_camera, cv::Mat* prior,
                                  cv::Mat* below, Eigen::Vector3d* horizon) const {
  // nᵀ K⁻¹ (u, v, 1) > 0 <=> the pixel's ray meets the floor; normalised so
  // that a u + b v + c is the signed distance to the horizon in full pixels.
  const PlaneInCamera plane = FloorPlaneInCamera(world_from_camera);
  const Eigen::Vector3d n = plane.normal;
  const CameraIntrinsics& k = intrinsics_;
  Eigen::Vector3d h(n.x() / k.fx, n.y() / k.fy,
                    n.z() - n.x() * k.cx / k.fx - n.y() * k.cy / k.fy);
  const double norm = h.head<2>().norm();
  if (norm > 1e-12) {
    h /= norm;
  } else {
    h = Eigen::Vector3d(0.0, 0.0, h.z() > 0.0 ? 1e6 : -1e6);
  }
  *horizon = h;
  prior->create(small_size_, CV_32FC1);
  below->create(small_size_, CV_8UC1);
  const float l_below = Logit(options_.prior_below_horizon);
  const float l_above = Logit(options_.prior_above_horizon);
  for (int y = 0; y < small_size_.height; ++y) {
    float* p = prior->ptr<float>(y);
    uchar* b = below->ptr<uchar>(y);
    const double v = (y + 0.5) / scale_y_ - 0.5;
    for (int x = 0; x < small_size_.width; ++x) {
      const double u = (x + 0.5) / scale_x_ - 0.5;
      const bool is_below = h.x() * u + h.y() * v + h.z() > 0.0;
      p[x] = is_below ? l_below : l_above;
      b[x] = is_below ? 255 : 0;
    }
  }
}

Status FloorSegmenter::SetOracleMask(const cv::Mat& mask) {
  if (!options_.oracle_mode) {
    return Error{
        "FloorSegmenter::SetOracleMask: only allowed with "
        "FloorSegmentationOptions::oracle_mode = true (an ablation mode); the detector must "
        "segment the floor from images and odometry"};
  }
  if (mask.type() != CV_8UC1 || mask.cols != intrinsics_.width ||
      mask.rows != intrinsics_.height) {
    std::ostringstream s;
    s << "FloorSegmenter::SetOracleMask: the mask must be CV_8UC1 of " << intrinsics_.width
      << "x" << intrinsics_.height << " pixels, got type " << mask.type() << " of " << mask.cols
      << "x" << mask.rows;
    return Error{s.str()};
  }
  oracle_mask_ = mask.clone();
  return Status::Ok();
}

Status FloorSegmenter::Update(const cv::Mat& bgr, const cv::Mat& gray,
                              const Eigen::Isometry3d& world_from_camera) {
  const auto start = std::chrono::steady_clock::now();
  const int w = intrinsics_.width, h = intrinsics_.height;
  if ((bgr.type() != CV_8UC3 && bgr.type() != CV_8UC1) || bgr.cols != w || bgr.rows != h) {
    std::ostringstream s;
    s << "FloorSegmenter::Update: the image must be CV_8UC3 or CV_8UC1 of " << w << "x" << h
      << " pixels (the calibration's size), got type " << bgr.type() << " of " << bgr.cols << "x"
      << bgr.rows;
    return Error{s.str()};
  }
  if (!gray.empty() && (gray.type() != CV_8UC1 || gray.cols != w || gray.rows != h)) {
    std::ostringstream s;
    s << "FloorSegmenter::Update: the gray image must be empty or CV_8UC1 of " << w << "x" << h
      << " pixels, got type " << gray.type() << " of " << gray.cols << "x" << gray.rows;
    return Error{s.str()};
  }
  const PlaneInCamera plane = FloorPlaneInCamera(world_from_camera);
  if (!(plane.distance > 0.0) || !world_from_camera.matrix().allFinite()) {
    std::ostringstream s;
    s << "FloorSegmenter::Update: the odometry puts the camera at z = " << plane.distance
      << " m, on or below the floor; world_from_camera must have world z up and the floor at "
         "z = 0";
    return Error{s.str()};
  }
  if (!warned_height_ && std::abs(plane.distance - mount_.height) > 0.05) {
    warned_height_ = true;
    std::fprintf(stderr,
                 "warning: FloorSegmenter::Update: the camera is %.3f m above the floor but "
                 "the mount says %.3f m; pass world_from_camera (not the base pose)\n",
                 plane.distance, mount_.height);
  }

  const Eigen::Matrix3d H =
      has_previous_ ? GroundHomographyFromPoses(intrinsics_, previous_pose_, world_from_camera)
                    : Eigen::Matrix3d::Identity();

  if (options_.oracle_mode) {
    if (oracle_mask_.empty()) {
      return Error{
          "FloorSegmenter::Update: oracle mode needs a mask: call SetOracleMask() first"};
    }
    homography_ = H;
    std::swap(prob_prev_, prob_cur_);
    prob_cur_.create(h, w, CV_32FC1);
    prob_cur_.setTo(0.02f);
    prob_cur_.setTo(0.98f, oracle_mask_ >= 128);
    previous_pose_ = world_from_camera;
    has_previous_ = true;
    stats_ = Stats{};
    return Status::Ok();
  }

  cv::Mat small_color, small_gray;
  Downsample(bgr, small_size_, &small_color);
  if (small_color.channels() == 3) {
    // Converting the reduced image is ~20x cheaper than reducing `gray`.
    cv::cvtColor(small_color, small_gray, cv::COLOR_BGR2GRAY);
  } else {
    small_gray = small_color;
  }
  // Step 1b: what the seeds and the dense cue compare across the baseline.
  cv::Mat matching_gray;  // a buffer of its own: convertTo would write into small_gray
  if (options_.shading_normalisation_sigma > 0.0) {
    small_gray.convertTo(norm_f_, CV_32F);
    cv::GaussianBlur(norm_f_, norm_mean_, cv::Size(0, 0), options_.shading_normalisation_sigma);
    norm_f_ += 4.0f;
    norm_mean_ += 4.0f;
    cv::divide(norm_f_, norm_mean_, norm_f_, 128.0);
    norm_f_.convertTo(matching_gray, CV_8U);
  } else {
    matching_gray = small_gray;
  }

  cv::Mat prior_cur, below_cur;
  Eigen::Vector3d horizon_cur;
  ComputePrior(world_from_camera, &prior_cur, &below_cur, &horizon_cur);
  stats_ = Stats{};

  // Update against the reference frame (the last frame that was updated) only
  // once the camera has moved: a stationary camera brings no new evidence,
  // and repeating a frame must not count its appearance twice.
  const Eigen::Isometry3d cur_from_ref = world_from_camera.inverse() * reference_pose_;
  const bool moved =
      cur_from_ref.translation().norm() >= options_.min_update_translation ||
      Eigen::AngleAxisd(cur_from_ref.linear()).angle() >= options_.min_update_rotation;
  if (!has_reference_) {
    log_odds_ = prior_cur.clone();
    appearance_.setTo(0.0f);
  } else if (moved) {
    stats_.updated = true;
    has_evidence_ = true;
    const Eigen::Matrix3d H_ref =
        GroundHomographyFromPoses(intrinsics_, reference_pose_, world_from_camera);
    const Eigen::Matrix3d Hs = ScaleHomography(H_ref, scale_x_, scale_y_);

    // Prediction: warp the deviation from the prior (entering pixels: prior);
    // floor evidence is kept at `retention`, non-floor evidence at
    // `nonfloor_retention` (H carries a non-floor pixel onto the floor that
    // its object hid: see the option).
    cv::Mat deviation = log_odds_ - prior_;
    cv::Mat warped;
    cv::warpPerspective(deviation, warped, ToCv(Hs), small_size_, cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(0));
    const float keep_floor = static_cast<float>(options_.retention);
    const float keep_nonfloor = static_cast<float>(options_.nonfloor_retention);
    log_odds_.create(small_size_, CV_32FC1);
    for (int y = 0; y < small_size_.height; ++y) {
      const float* d = warped.ptr<float>(y);
      const float* l0 = prior_cur.ptr<float>(y);
      float* L = log_odds_.ptr<float>(y);
      for (int x = 0; x < small_size_.width; ++x) {
        L[x] = l0[x] + (d[x] > 0.0f ? keep_floor : keep_nonfloor) * d[x];
      }
    }

    // Seeds: corners below the baseline frame's horizon, tracked into this
    // frame (history_ holds the reference frame last).
    const auto seeds_start = std::chrono::steady_clock::now();
    const Keyframe* base = BaselineKeyframe(world_from_camera, options_.seed_baseline);
    const Eigen::Isometry3d cur_from_base = world_from_camera.inverse() * base->world_from_camera;
    const Eigen::Matrix3d Hb = ScaleHomography(
        GroundHomographyFromPoses(intrinsics_, base->world_from_camera, world_from_camera),
        scale_x_, scale_y_);
    const Eigen::Matrix3d Hb_inf =
        ScaleHomography(InfiniteHomography(intrinsics_, cur_from_base), scale_x_, scale_y_);
    const cv::Mat& base_gray = base->gray_small;
    const cv::Mat& base_match = base->matching_small;
    const Eigen::Vector3d& base_horizon = base->horizon;
    cv::Mat seed_mask(small_size_, CV_8UC1);
    const double margin = options_.horizon_margin_px;
    BelowHorizonMask(base_horizon, margin, &seed_mask);
    std::vector<cv::Point2f> corners, tracked, back;
    {
      // Only the rows the mask can select, with 4 rows of context: the
      // corner score (3×3 Sobel, 3×3 box sum) and its 3×3 dilation reach 3
      // rows, the quality threshold is the maximum under the mask, and
      // equal scores are ordered by position: the corners of the whole image.
      int first = small_size_.height, last = -1;
      for (int y = 0; y < small_size_.height; ++y) {
        if (cv::countNonZero(seed_mask.row(y)) > 0) {
          first = std::min(first, y);
          last = y;
        }
      }
      if (last >= 0) {
        const int y0 = std::max(0, first - 4), y1 = std::min(small_size_.height, last + 5);
        const cv::Range rows(y0, y1);
        cv::goodFeaturesToTrack(base_gray.rowRange(rows), corners, options_.max_seeds,
                                options_.seed_quality, options_.seed_min_distance,
                                seed_mask.rowRange(rows), 3);
        for (cv::Point2f& c : corners) c.y += static_cast<float>(y0);
      }
    }
    std::vector<cv::Point2f> floor_seeds, nonfloor_points;
    if (!corners.empty()) {
      std::vector<uchar> status, status_back;
      std::vector<float> error;
      const cv::Size window(options_.lk_window, options_.lk_window);
      const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.03);
      // Initialise the tracks at the ground prediction (most seeds are floor).
      tracked.resize(corners.size());
      for (size_t i = 0; i < corners.size(); ++i) {
        Eigen::Vector2d q;
        const Eigen::Vector2d p(corners[i].x, corners[i].y);
        tracked[i] = ApplyHomography(Hb, p, &q) ? cv::Point2f(q.x(), q.y()) : corners[i];
      }
      cv::calcOpticalFlowPyrLK(base_match, matching_gray, corners, tracked, status, error,
                               window, options_.lk_levels, criteria,
                               cv::OPTFLOW_USE_INITIAL_FLOW);
      back = corners;
      cv::calcOpticalFlowPyrLK(matching_gray, base_match, tracked, back, status_back,
                               error, window, options_.lk_levels, criteria,
                               cv::OPTFLOW_USE_INITIAL_FLOW);
      const double fb_limit = options_.forward_backward_px * scale_;
      const double min_parallax = options_.min_parallax_px * scale_;
      const double seed_limit = options_.seed_residual_px * scale_;
      const double nonfloor_limit = options_.nonfloor_residual_px * scale_;
      for (size_t i = 0; i < corners.size(); ++i) {
        if (!status[i] || !status_back[i]) continue;
        const cv::Point2f t = tracked[i];
        if (!(t.x >= 0 && t.y >= 0 && t.x <= small_size_.width - 1 &&
              t.y <= small_size_.height - 1))
          continue;
        if (cv::norm(back[i] - corners[i]) > fb_limit) continue;
        ++stats_.tracked_points;
        const Eigen::Vector2d p(corners[i].x, corners[i].y);
        Eigen::Vector2d on_floor, at_infinity;
        if (!ApplyHomography(Hb, p, &on_floor) || !ApplyHomography(Hb_inf, p, &at_infinity)) continue;
        if ((on_floor - at_infinity).norm() < min_parallax) continue;
        const double residual = (Eigen::Vector2d(t.x, t.y) - on_floor).norm();
        if (residual <= seed_limit) {
          if (below_cur.at<uchar>(cvRound(t.y), cvRound(t.x))) floor_seeds.push_back(t);
        } else if (residual > nonfloor_limit) {
          nonfloor_points.push_back(t);
        }
      }
    }
    stats_.floor_seeds = static_cast<int>(floor_seeds.size());
    stats_.nonfloor_points = static_cast<int>(nonfloor_points.size());
    stats_.seeds_ms = MsSince(seeds_start);

    // Dense ground consistency: the baseline frame warped by the ground
    // homography matches the current frame on the floor, not elsewhere.
    if (options_.ground_consistency_log_odds > 0.0) {
      // Its own, longer baseline: the parallax between the floor and what
      // stands on it grows with the distance travelled.
      const Keyframe* gc_base =
          BaselineKeyframe(world_from_camera, options_.ground_consistency_baseline);
      if (gc_base == base) {
        GroundConsistencyEvidence(base_gray, base_match, seed_mask, small_gray, matching_gray,
                                  below_cur, Hb, Hb_inf);
      } else {
        const Eigen::Isometry3d cur_from_gc =
            world_from_camera.inverse() * gc_base->world_from_camera;
        const Eigen::Matrix3d Hg = ScaleHomography(
            GroundHomographyFromPoses(intrinsics_, gc_base->world_from_camera, world_from_camera),
            scale_x_, scale_y_);
        const Eigen::Matrix3d Hg_inf =
            ScaleHomography(InfiniteHomography(intrinsics_, cur_from_gc), scale_x_, scale_y_);
        cv::Mat gc_mask(small_size_, CV_8UC1);
        BelowHorizonMask(gc_base->horizon, margin, &gc_mask);
        GroundConsistencyEvidence(gc_base->gray_small, gc_base->matching_small, gc_mask,
                                  small_gray, matching_gray, below_cur, Hg, Hg_inf);
      }
    }

    // Appearance: segments carry the seeds' evidence. Without segment
    // support and without the colour model nothing reads the segments, and
    // they are not computed.
    interior_floor_seeds_.clear();
    interior_nonfloor_points_.clear();
    int segments = 0;
    stats_.segmentation_ms = 0.0;
    if (options_.segment_support_log_odds > 0.0 || options_.appearance_log_odds > 0.0) {
      const auto segmentation_start = std::chrono::steady_clock::now();
      segments = Segment(&small_color);
      stats_.segmentation_ms = MsSince(segmentation_start);
      std::vector<int> n_floor(segments, 0), n_non(segments, 0);
      // Only points inside a segment (their 3×3 neighbourhood in one segment)
      // vote for it: a corner on a floor/wall boundary belongs to neither.
      for (const auto& s : floor_seeds) {
        const int label = InteriorLabel(s);
        if (label >= 0) ++n_floor[label], interior_floor_seeds_.push_back(s);
      }
      for (const auto& s : nonfloor_points) {
        const int label = InteriorLabel(s);
        if (label >= 0) ++n_non[label], interior_nonfloor_points_.push_back(s);
      }
      if (options_.segment_support_log_odds > 0.0) {
        std::vector<float> delta(segments, 0.0f);
        for (int i = 0; i < segments; ++i) {
          delta[i] = static_cast<float>(options_.segment_support_log_odds *
                                        (n_floor[i] - n_non[i]) / (n_floor[i] + n_non[i] + 1.0));
        }
        for (int y = 0; y < small_size_.height; ++y) {
          const int* l = labels_.ptr<int>(y);
          float* L = log_odds_.ptr<float>(y);
          for (int x = 0; x < small_size_.width; ++x) L[x] += delta[l[x]];
        }
      }
    }
    stats_.segments = segments;
    // The appearance evidence is not accumulated: the same colours are seen
    // again in every frame, so they are no new evidence (accumulated, a weak
    // colour preference would saturate the belief at the retention's
    // 1 / (1 - retention) gain). It is added to the published belief only.
    appearance_.setTo(0.0f);
    if (options_.appearance_log_odds > 0.0) {
      std::vector<float> appearance(segments, 0.0f);
      cv::Mat colour = small_color;
      if (options_.appearance_lab && small_color.channels() == 3) {
        cv::cvtColor(small_color, colour, cv::COLOR_BGR2Lab);
      }
      AppearanceEvidence(colour, below_cur, interior_floor_seeds_, interior_nonfloor_points_,
                         segments, &appearance);
      if (options_.appearance_per_pixel) {
        cv::Mat llr(small_size_, CV_32FC1);
        for (int y = 0; y < small_size_.height; ++y) {
          const uint16_t* b = bin_image_.ptr<uint16_t>(y);
          float* o = llr.ptr<float>(y);
          for (int x = 0; x < small_size_.width; ++x) o[x] = llr_[b[x]];
        }
        cv::blur(llr, llr, cv::Size(3, 3));
        const float gain = static_cast<float>(options_.appearance_log_odds);
        const float inv_scale = static_cast<float>(1.0 / options_.appearance_llr_scale);
        const float cap = static_cast<float>(options_.appearance_floor_cap);
        for (int y = 0; y < small_size_.height; ++y) {
          const uchar* b = below_cur.ptr<uchar>(y);
          const float* l = llr.ptr<float>(y);
          float* A = appearance_.ptr<float>(y);
          for (int x = 0; x < small_size_.width; ++x) {
            A[x] = b[x] ? gain * std::clamp(l[x] * inv_scale, -1.0f, cap) : 0.0f;
          }
        }
      } else {
      for (int y = 0; y < small_size_.height; ++y) {
        const int* l = labels_.ptr<int>(y);
        const uchar* b = below_cur.ptr<uchar>(y);
        float* A = appearance_.ptr<float>(y);
        for (int x = 0; x < small_size_.width; ++x) A[x] = b[x] ? appearance[l[x]] : 0.0f;
      }
      }
    }
    const int r = options_.seed_radius;
    auto splat = [&](const std::vector<cv::Point2f>& points, float gain) {
      for (const auto& s : points) {
        const int cx = cvRound(s.x), cy = cvRound(s.y);
        for (int y = std::max(0, cy - r); y <= std::min(small_size_.height - 1, cy + r); ++y) {
          float* L = log_odds_.ptr<float>(y);
          for (int x = std::max(0, cx - r); x <= std::min(small_size_.width - 1, cx + r); ++x) {
            if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) L[x] += gain;
          }
        }
      }
    };
    splat(floor_seeds, static_cast<float>(options_.seed_hit_log_odds));
    splat(nonfloor_points, static_cast<float>(-options_.seed_miss_log_odds));

    // Above the horizon the floor cannot be seen; clamp elsewhere.
    const float limit = static_cast<float>(options_.max_log_odds);
    for (int y = 0; y < small_size_.height; ++y) {
      float* L = log_odds_.ptr<float>(y);
      const float* P = prior_cur.ptr<float>(y);
      const uchar* b = below_cur.ptr<uchar>(y);
      for (int x = 0; x < small_size_.width; ++x) {
        L[x] = b[x] ? std::clamp(L[x], -limit, limit) : P[x];
      }
    }
  }

  homography_ = H;
  previous_pose_ = world_from_camera;
  has_previous_ = true;
  if (!has_reference_ || moved) {
    prior_ = prior_cur;
    below_ = below_cur;
    horizon_ = horizon_cur;
    reference_pose_ = world_from_camera;
    if (static_cast<int>(history_.size()) >= options_.seed_history) {
      history_.erase(history_.begin());
    }
    const cv::Mat gray_copy = small_gray.clone();
    history_.push_back(Keyframe{gray_copy,
                                options_.shading_normalisation_sigma > 0.0 ? matching_gray.clone()
                                                                           : gray_copy,
                                world_from_camera, horizon_cur});
    has_reference_ = true;
  }
  std::swap(prob_prev_, prob_cur_);
  PublishProbability(small_gray);
  stats_.total_ms = MsSince(start);
  return Status::Ok();
}

void FloorSegmenter::AppearanceEvidence(const cv::Mat& small_color, const cv::Mat& below,
                                        const std::vector<cv::Point2f>& floor_seeds,
                                        const std::vector<cv::Point2f>& nonfloor_points,
                                        int segments, std::vector<float>* delta) {
  const int bins = options_.appearance_bins;
  const int ch = small_color.channels();
  const int total_bins = ch == 3 ? bins * bins * bins : bins;
  if (static_cast<int>(hist_floor_.size()) != total_bins) {
    hist_floor_.assign(total_bins, 0.0f);
    hist_non_floor_.assign(total_bins, 0.0f);
    samples_floor_ = samples_non_floor_ = 0.0;
  }
  bin_image_.create(small_size_, CV_16UC1);
  cv::Mat& bin_image = bin_image_;
  for (int y = 0; y < small_size_.height; ++y) {
    const uchar* c = small_color.ptr<uchar>(y);
    uint16_t* b = bin_image.ptr<uint16_t>(y);
    for (int x = 0; x < small_size_.width; ++x) {
      if (ch == 3) {
        b[x] = static_cast<uint16_t>(((c[3 * x] * bins) >> 8) * bins * bins +
                                     ((c[3 * x + 1] * bins) >> 8) * bins + ((c[3 * x + 2] * bins) >> 8));
      } else {
        b[x] = static_cast<uint16_t>((c[x] * bins) >> 8);
      }
    }
  }
  const float decay = static_cast<float>(options_.appearance_forgetting);
  for (int i = 0; i < total_bins; ++i) {
    hist_floor_[i] *= decay;
    hist_non_floor_[i] *= decay;
  }
  samples_floor_ *= decay;
  samples_non_floor_ *= decay;
  // Training samples: certain non-floor above the horizon, and the pixels
  // around the motion evidence.
  for (int y = 0; y < small_size_.height; ++y) {
    const uchar* m = below.ptr<uchar>(y);
    const uint16_t* b = bin_image.ptr<uint16_t>(y);
    for (int x = 0; x < small_size_.width; ++x) {
      if (!m[x]) {
        hist_non_floor_[b[x]] += 1.0f;
        samples_non_floor_ += 1.0;
      }
    }
  }
  // Around each (interior) point, the pixels of its own segment.
  const int r = options_.seed_radius + 1;
  auto add = [&](const std::vector<cv::Point2f>& points, std::vector<float>* hist, double* count) {
    for (const auto& s : points) {
      const int cx = cvRound(s.x), cy = cvRound(s.y);
      const int label = labels_.at<int>(cy, cx);
      for (int y = std::max(0, cy - r); y <= std::min(small_size_.height - 1, cy + r); ++y) {
        const uint16_t* b = bin_image.ptr<uint16_t>(y);
        const int* l = labels_.ptr<int>(y);
        for (int x = std::max(0, cx - r); x <= std::min(small_size_.width - 1, cx + r); ++x) {
          if (l[x] != label) continue;
          (*hist)[b[x]] += 1.0f;
          *count += 1.0;
        }
      }
    }
  };
  add(floor_seeds, &hist_floor_, &samples_floor_);
  if (options_.footprint_reference) {
    const int y0 = static_cast<int>(options_.footprint_rows * small_size_.height);
    const int half = static_cast<int>(0.5 * options_.footprint_cols * small_size_.width);
    const int x0 = std::max(0, small_size_.width / 2 - half);
    const int x1 = std::min(small_size_.width, small_size_.width / 2 + half);
    for (int y = y0; y < small_size_.height; ++y) {
      const uchar* m = below.ptr<uchar>(y);
      const uint16_t* b = bin_image.ptr<uint16_t>(y);
      for (int x = x0; x < x1; ++x) {
        if (!m[x]) continue;
        hist_floor_[b[x]] += 1.0f;
        samples_floor_ += 1.0;
      }
    }
  }
  add(nonfloor_points, &hist_non_floor_, &samples_non_floor_);
  // Log-likelihood ratio per bin under uniform Dirichlet priors: a model
  // without samples is uniform (a floor never seen yet is "anything not
  // looking like what stands above the horizon").
  // Only the bins that occur in this frame are needed (a few thousand of
  // 32768 at 32 bins per channel; the logarithms dominated the cost).
  std::vector<float>& llr = llr_;
  llr.resize(total_bins);
  llr_stamp_.resize(total_bins, 0);
  if (++llr_generation_ == 0) {  // wrapped: forget every stamp
    std::fill(llr_stamp_.begin(), llr_stamp_.end(), 0u);
    llr_generation_ = 1;
  }
  const double prior = options_.appearance_prior_samples, per_bin = prior / total_bins;
  for (int y = 0; y < small_size_.height; ++y) {
    const uint16_t* b = bin_image.ptr<uint16_t>(y);
    for (int x = 0; x < small_size_.width; ++x) {
      const int i = b[x];
      if (llr_stamp_[i] == llr_generation_) continue;
      llr_stamp_[i] = llr_generation_;
      llr[i] = static_cast<float>(
          std::log((hist_floor_[i] + per_bin) / (samples_floor_ + prior)) -
          std::log((hist_non_floor_[i] + per_bin) / (samples_non_floor_ + prior)));
    }
  }
  // Per-pixel evidence reads llr_ directly; the segment means are not needed.
  if (options_.appearance_per_pixel) return;
  std::vector<double> sum(segments, 0.0);
  std::vector<int> count(segments, 0);
  for (int y = 0; y < small_size_.height; ++y) {
    const uchar* m = below.ptr<uchar>(y);
    const uint16_t* b = bin_image.ptr<uint16_t>(y);
    const int* l = labels_.ptr<int>(y);
    for (int x = 0; x < small_size_.width; ++x) {
      if (!m[x]) continue;
      sum[l[x]] += llr[b[x]];
      ++count[l[x]];
    }
  }
  for (int i = 0; i < segments; ++i) {
    if (count[i] == 0) continue;
    const double mean = sum[i] / count[i] / options_.appearance_llr_scale;
    (*delta)[i] += static_cast<float>(options_.appearance_log_odds * std::clamp(mean, -1.0, 1.0));
  }
}

const FloorSegmenter::Keyframe* FloorSegmenter::BaselineKeyframe(
    const Eigen::Isometry3d& world_from_camera, double distance) const {
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if ((world_from_camera.translation() - it->world_from_camera.translation()).norm() >=
        distance) {
      return &*it;
    }
  }
  return &history_.front();
}

void FloorSegmenter::BelowHorizonMask(const Eigen::Vector3d& horizon, double margin,
                                      cv::Mat* mask) const {
  for (int y = 0; y < small_size_.height; ++y) {
    uchar* m = mask->ptr<uchar>(y);
    const double v = (y + 0.5) / scale_y_ - 0.5;
    for (int x = 0; x < small_size_.width; ++x) {
      const double u = (x + 0.5) / scale_x_ - 0.5;
      m[x] = horizon.x() * u + horizon.y() * v + horizon.z() > margin ? 255 : 0;
    }
  }
}

void FloorSegmenter::GroundConsistencyEvidence(const cv::Mat& base_gray, const cv::Mat& base_match,
                                               const cv::Mat& base_below, const cv::Mat& cur_gray,
                                               const cv::Mat& cur_match, const cv::Mat& below,
                                               const Eigen::Matrix3d& Hb,
                                               const Eigen::Matrix3d& Hb_inf) {
  // Texture: the larger Sobel gradient magnitude (grey levels per pixel) of
  // the two images, as a 3×3 mean; the residual |a − b| as a 3×3 mean.
  auto gradient = [&](const cv::Mat& img, cv::Mat* mag) {
    cv::Sobel(img, gc_gx_, CV_32F, 1, 0, 3, 0.125);
    cv::Sobel(img, gc_gy_, CV_32F, 0, 1, 3, 0.125);
    cv::magnitude(gc_gx_, gc_gy_, *mag);
  };
  // The baseline frame as the floor hypothesis predicts it here (blurred,
  // gain-matched to the current frame's mean, as float), and where that
  // prediction comes from below the baseline frame's horizon.
  cv::warpPerspective(base_below, gc_valid_, ToCv(Hb), small_size_, cv::INTER_NEAREST,
                      cv::BORDER_CONSTANT, cv::Scalar(0));
  // Evidence exists only where the prediction is valid: the filters run on
  // the rows holding valid pixels and 4 rows of context on either side (the
  // chain below reaches 3 rows: Gaussian, Sobel, 3×3 mean), in buffers of
  // that height, so every value they give at a valid pixel, and the masked
  // means (the same pixels summed in the same order), are those of the
  // whole image. On the rendered kinect_v1 corridor the horizon crosses the
  // image and about half the rows are left out.
  int first_valid = -1, last_valid = -1;
  for (int y = 0; y < small_size_.height; ++y) {
    if (cv::countNonZero(gc_valid_.row(y)) == 0) continue;
    if (first_valid < 0) first_valid = y;
    last_valid = y;
  }
  if (last_valid < 0) return;  // nothing to compare
  const int y_off = std::max(0, first_valid - 4);
  const cv::Range span(y_off, std::min(small_size_.height, last_valid + 5));
  const cv::Mat valid_rows = gc_valid_.rowRange(span);
  auto prepare = [&](const cv::Mat& base, const cv::Mat& cur, cv::Mat* a, cv::Mat* b) {
    cv::warpPerspective(base, gc_warped_, ToCv(Hb), small_size_, cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(0));
    cur.rowRange(span).convertTo(*a, CV_32F);
    gc_warped_.rowRange(span).convertTo(*b, CV_32F);
    cv::GaussianBlur(*a, *a, cv::Size(3, 3), 0.8);
    cv::GaussianBlur(*b, *b, cv::Size(3, 3), 0.8);
    // An exposure change between the two frames is a gain: match the means.
    const double mean_a = cv::mean(*a, valid_rows)[0], mean_b = cv::mean(*b, valid_rows)[0];
    if (mean_b > 1.0) *b *= mean_a / mean_b;
  };
  prepare(base_match, cur_match, &gc_a_, &gc_b_);
  gradient(gc_a_, &gc_ta_);
  gradient(gc_b_, &gc_tb_);
  cv::max(gc_ta_, gc_tb_, gc_ta_);
  cv::blur(gc_ta_, gc_ta_, cv::Size(3, 3));
  cv::absdiff(gc_a_, gc_b_, gc_r_);
  cv::blur(gc_r_, gc_r_, cv::Size(3, 3));
  // The gate: the grey images' own texture (step 1b's images have texture
  // on a plain surface beside any edge).
  const bool same = base_match.data == base_gray.data && cur_match.data == cur_gray.data;
  if (same) {
    gc_gate_ = gc_ta_;
  } else {
    prepare(base_gray, cur_gray, &gc_ga_, &gc_gb_);
    gradient(gc_ga_, &gc_gate_);
    gradient(gc_gb_, &gc_tb_);
    cv::max(gc_gate_, gc_tb_, gc_gate_);
    cv::blur(gc_gate_, gc_gate_, cv::Size(3, 3));
  }
  const Eigen::Matrix3d Hb_inv = Hb.inverse();
  const double min_parallax = options_.min_parallax_px * scale_;
  const double agree = options_.ground_consistency_agree;
  const double disagree = options_.ground_consistency_disagree;
  const float min_gradient = static_cast<float>(options_.ground_consistency_min_gradient);
  const float gain = static_cast<float>(options_.ground_consistency_log_odds);
  for (int y = span.start; y < span.end; ++y) {
    const uchar* valid = gc_valid_.ptr<uchar>(y);
    const uchar* b = below.ptr<uchar>(y);
    const float* r = gc_r_.ptr<float>(y - y_off);
    const float* t = gc_ta_.ptr<float>(y - y_off);
    const float* g = gc_gate_.ptr<float>(y - y_off);
    float* L = log_odds_.ptr<float>(y);
    for (int x = 0; x < small_size_.width; ++x) {
      if (!valid[x] || !b[x] || !(g[x] >= min_gradient) || !(t[x] > 0.0f)) continue;
      // Where the floor and the plane at infinity predict the same pixel,
      // the residual cannot tell floor from anything else.
      Eigen::Vector2d base_p, at_infinity;
      const Eigen::Vector2d p(x, y);
      if (!ApplyHomography(Hb_inv, p, &base_p) || !ApplyHomography(Hb_inf, base_p, &at_infinity))
        continue;
      if ((at_infinity - p).norm() < min_parallax) continue;
      const double rho = r[x] / t[x];  // misregistration, ~pixels
      double e = 0.0;
      if (rho < agree) {
        e = 1.0 - rho / agree;
      } else if (rho > disagree) {
        e = -std::min(1.0, (rho - disagree) / disagree);
      }
      L[x] += gain * static_cast<float>(e);
    }
  }
}

int FloorSegmenter::InteriorLabel(const cv::Point2f& p) const {
  const int cx = cvRound(p.x), cy = cvRound(p.y);
  const int label = labels_.at<int>(cy, cx);
  for (int y = std::max(0, cy - 1); y <= std::min(labels_.rows - 1, cy + 1); ++y) {
    const int* l = labels_.ptr<int>(y);
    for (int x = std::max(0, cx - 1); x <= std::min(labels_.cols - 1, cx + 1); ++x) {
      if (l[x] != label) return -1;
    }
  }
  return label;
}

void FloorSegmenter::PublishProbability(const cv::Mat& small_gray) {
  cv::Mat small_prob = log_odds_ + appearance_;
  if (options_.column_log_odds > 0.0 && has_evidence_ && !small_gray.empty()) {
    AddColumnBoundary(small_gray, &small_prob);
  }
  const double limit = options_.max_log_odds;
  cv::min(cv::max(small_prob, -limit), limit, small_prob);
  cv::exp(-small_prob, small_prob);
  small_prob = 1.0 / (1.0 + small_prob);
  cv::resize(small_prob, prob_cur_, cv::Size(intrinsics_.width, intrinsics_.height), 0, 0,
             cv::INTER_LINEAR);
}

void FloorSegmenter::AddColumnBoundary(const cv::Mat& small_gray, cv::Mat* L) {
  const int w = small_size_.width, h = small_size_.height;
  // First row below the horizon per column (h = none).
  std::vector<int>& top = column_top_;
  top.assign(w, h);
  for (int y = h - 1; y >= 0; --y) {
    const uchar* b = below_.ptr<uchar>(y);
    for (int x = 0; x < w; ++x) {
      if (b[x] && top[x] == y + 1) top[x] = y;
    }
  }
  // Scores per column and candidate boundary row b in [0, h] (h = no floor
  // in the column); rows above top[x] are never floor. The sums run down
  // each column in row order, computed a row at a time for all columns
  // (the image's memory order).
  const int rows = h + 1;
  std::vector<float>& score = column_score_;
  score.assign(static_cast<size_t>(w) * rows, -1e30f);
  const float edge_w = static_cast<float>(options_.column_edge_weight);
  // below_sum(b) = Σ_{v >= b} e, above_sum(b) = Σ_{top <= v < b} e.
  std::vector<float>& total = column_total_;
  std::vector<float>& above = column_above_;
  total.assign(w, 0.0f);
  above.assign(w, 0.0f);
  for (int y = 0; y < h; ++y) {
    const float* l = L->ptr<float>(y);
    const float* p = prior_.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      if (y >= top[x]) total[x] += l[x] - p[x];
    }
  }
  for (int b = 0; b <= h; ++b) {
    const uchar* g_row = b >= 2 && b < h ? small_gray.ptr<uchar>(b) : nullptr;
    const uchar* g_up = g_row ? small_gray.ptr<uchar>(b - 2) : nullptr;
    const float* l = b < h ? L->ptr<float>(b) : nullptr;
    const float* p = b < h ? prior_.ptr<float>(b) : nullptr;
    for (int x = 0; x < w; ++x) {
      if (b < top[x]) continue;
      float g = 0.0f;
      if (g_row) {
        g = std::min(1.0f, std::abs(static_cast<float>(g_row[x]) - static_cast<float>(g_up[x])) /
                               16.0f);
      }
      score[static_cast<size_t>(x) * rows + b] = (total[x] - above[x]) - above[x] + edge_w * g;
      if (l) above[x] += l[x] - p[x];
    }
  }
  // Viterbi over the columns with a truncated-L1 transition cost. Rows above
  // the highest column top (g) score -1e30 in every column, and so does every
  // path through them (a finite sum is absorbed); they are never the maximum
  // of a transition nor the answer, so the rows from g down are all that is
  // computed. The updates are selects, not branches (the comparisons are
  // data-dependent).
  const float lambda = static_cast<float>(options_.column_smoothness);
  const int jump = options_.column_jump_px;
  const int g = *std::min_element(top.begin(), top.end());
  std::vector<float>& best = column_best_;
  std::vector<float>& next = column_next_;
  std::vector<float>& dt = column_dt_;
  best.assign(score.begin(), score.begin() + rows);
  next.assign(rows, 0.0f);
  dt.assign(rows, 0.0f);
  std::vector<int>& back = column_back_;
  back.assign(static_cast<size_t>(w) * rows, 0);
  for (int x = 1; x < w; ++x) {
    // dt(b) = max_b' best(b') − λ·min(|b − b'|, jump): the untruncated part by
    // a two-pass distance transform, then the truncation against the maximum.
    int* bk = back.data() + static_cast<size_t>(x) * rows;
    for (int b = g; b < rows; ++b) dt[b] = best[b], bk[b] = b;
    for (int b = g + 1; b < rows; ++b) {
      const float from = dt[b - 1] - lambda;
      const bool take = from > dt[b];
      dt[b] = take ? from : dt[b];
      bk[b] = take ? bk[b - 1] : bk[b];
    }
    for (int b = rows - 2; b >= g; --b) {
      const float from = dt[b + 1] - lambda;
      const bool take = from > dt[b];
      dt[b] = take ? from : dt[b];
      bk[b] = take ? bk[b + 1] : bk[b];
    }
    int arg = g;
    for (int b = g + 1; b < rows; ++b) arg = best[b] > best[arg] ? b : arg;
    const float far = best[arg] - lambda * static_cast<float>(jump);
    const float* sc = score.data() + static_cast<size_t>(x) * rows;
    for (int b = g; b < rows; ++b) {
      const bool take = far > dt[b];
      dt[b] = take ? far : dt[b];
      bk[b] = take ? arg : bk[b];
      next[b] = dt[b] + sc[b];
    }
    best.swap(next);
  }
  int b = g;
  for (int r = g + 1; r < rows; ++r) {
    if (best[r] > best[b]) b = r;
  }
  const float gain = static_cast<float>(options_.column_log_odds);
  std::vector<int>& boundary = column_boundary_;
  boundary.resize(w);
  for (int x = w - 1; x >= 0; --x) {
    boundary[x] = b;
    b = back[static_cast<size_t>(x) * rows + b];
  }
  for (int y = 0; y < h; ++y) {
    float* l = L->ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      if (y >= top[x]) l[x] += y >= boundary[x] ? gain : -gain;
    }
  }
}

// Felzenszwalb & Huttenlocher (IJCV 2004) on the 4-connected pixel grid with
// Euclidean colour (or grey) edge weights. Weights are quantised to half grey
// levels and ordered by a counting sort instead of a comparison sort; with
// the 4-neighbourhood (half the edges of the 8-neighbourhood, same segments
// in practice at this scale) it runs ~7x faster than OpenCV's.
//
// Edge e = 2·i + d joins pixel i to its right (d = 0) or lower (d = 1)
// neighbour; the counting sort is stable, so edges of one weight are taken
// in that (raster) order. The parents are an array of their own (the finds
// touch nothing else; size and threshold sit together per root); the edge
// weights are computed a row at a time, four square roots at once; the
// min-size pass skips edges between two segments already large enough and
// stops once no segment is below the minimum. The segments are those of the
// plain per-edge loops it replaced (FloorSegmenter test
// SegmentLabelsAreThoseOfThePlainFelzenszwalbLoops; byte-identical detector
// outputs). At 320×240 on the rendered kinect_v1 corridor (manual timers,
// loaded machine) the edges took 0.54 -> 0.22 ms, the sort 0.43 -> 0.28 ms,
// the min-size pass 0.72 -> 0.50 ms; the merge (union-find, bound by
// data-dependent branches) about 2 ms, 10 % fewer cycles with the separate
// parent array.
int FloorSegmenter::Segment(cv::Mat* small_color) {
  if (options_.felzenszwalb_sigma > 0.0) {
    cv::GaussianBlur(*small_color, *small_color, cv::Size(0, 0), options_.felzenszwalb_sigma);
  }
  const cv::Mat& img = *small_color;
  const int w = img.cols, h = img.rows, n = w * h, ch = img.channels();
  constexpr float kQuantum = 2.0f;  // buckets per grey level
  constexpr int kBuckets = 1024;    // > sqrt(3)·255·kQuantum
  constexpr uint16_t kNoEdge = 0xFFFF;
  // 1. The bucket of every edge: floor(sqrt(Σ_c Δ²) · kQuantum).
  edge_bucket_.resize(2 * static_cast<size_t>(n));
  edge_sq_.resize(2 * static_cast<size_t>(w));
  for (int y = 0; y < h; ++y) {
    const uchar* row = img.ptr<uchar>(y);
    const uchar* down = y + 1 < h ? img.ptr<uchar>(y + 1) : nullptr;
    int* sq = edge_sq_.data();  // [2x]: right, [2x + 1]: down
    if (ch == 3) {
      for (int x = 0; x < w; ++x) {
        const uchar* p = row + 3 * x;
        int r = 0, d = 0;
        if (x + 1 < w) {
          const int d0 = p[0] - p[3], d1 = p[1] - p[4], d2 = p[2] - p[5];
          r = d0 * d0 + d1 * d1 + d2 * d2;
        }
        if (down) {
          const uchar* q = down + 3 * x;
          const int d0 = p[0] - q[0], d1 = p[1] - q[1], d2 = p[2] - q[2];
          d = d0 * d0 + d1 * d1 + d2 * d2;
        }
        sq[2 * x] = r;
        sq[2 * x + 1] = d;
      }
    } else {
      for (int x = 0; x < w; ++x) {
        int r = 0, d = 0;
        for (int c = 0; c < ch; ++c) {
          const int a = row[x * ch + c];
          if (x + 1 < w) r += (a - row[(x + 1) * ch + c]) * (a - row[(x + 1) * ch + c]);
          if (down) d += (a - down[x * ch + c]) * (a - down[x * ch + c]);
        }
        sq[2 * x] = r;
        sq[2 * x + 1] = d;
      }
    }
    uint16_t* bucket = edge_bucket_.data() + 2 * static_cast<size_t>(y) * w;
    int k = 0;
#if defined(__SSE2__)
    // sqrtps and sqrtss are both correctly rounded (IEEE 754): the same
    // buckets as std::sqrt(float) one at a time.
    const __m128 quantum = _mm_set1_ps(kQuantum);
    for (; k + 4 <= 2 * w; k += 4) {
      const __m128 v = _mm_cvtepi32_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(sq + k)));
      alignas(16) int32_t b[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(b), _mm_cvttps_epi32(_mm_mul_ps(_mm_sqrt_ps(v), quantum)));
      for (int j = 0; j < 4; ++j) bucket[k + j] = static_cast<uint16_t>(b[j]);
    }
#endif
    for (; k < 2 * w; ++k) {
      bucket[k] = static_cast<uint16_t>(
          static_cast<int>(std::sqrt(static_cast<float>(sq[k])) * kQuantum));
    }
    bucket[2 * (w - 1)] = kNoEdge;  // no right neighbour in the last column
    if (!down) {
      for (int x = 0; x < w; ++x) bucket[2 * x + 1] = kNoEdge;
    }
  }
  // 2. Counting sort of the edge codes by bucket (stable: raster order).
  bucket_.assign(kBuckets + 1, 0);
  const int codes = 2 * n;
  for (int e = 0; e < codes; ++e) {
    if (edge_bucket_[e] != kNoEdge) ++bucket_[edge_bucket_[e] + 1];
  }
  for (int b = 0; b < kBuckets; ++b) bucket_[b + 1] += bucket_[b];
  const int m = bucket_[kBuckets];
  sorted_codes_.resize(m);
  {
    std::vector<int>& next = bucket_next_;
    next.assign(bucket_.begin(), bucket_.end());
    for (int e = 0; e < codes; ++e) {
      const uint16_t b = edge_bucket_[e];
      if (b != kNoEdge) sorted_codes_[next[b]++] = static_cast<uint32_t>(e);
    }
  }

  // 3. Kruskal order merging with the adaptive threshold.
  const float k = static_cast<float>(options_.felzenszwalb_k);
  std::vector<int>& parent = segment_parent_;
  std::vector<SegmentNode>& node = segment_nodes_;
  parent.resize(n);
  node.resize(n);
  for (int i = 0; i < n; ++i) parent[i] = i, node[i] = SegmentNode{1, k};
  int* const par = parent.data();
  auto find = [par](int i) {
    while (par[i] != i) {
      par[i] = par[par[i]];
      i = par[i];
    }
    return i;
  };
  auto join = [&node, par](int a, int b) {
    if (node[a].size < node[b].size) std::swap(a, b);
    par[b] = a;
    node[a].size += node[b].size;
    return a;
  };
  auto other_end = [w](uint32_t code) {
    const int a = static_cast<int>(code >> 1);
    return a + ((code & 1u) ? w : 1);
  };
  for (int b = 0; b < kBuckets; ++b) {
    const float weight = static_cast<float>(b) / kQuantum;
    for (int e = bucket_[b]; e < bucket_[b + 1]; ++e) {
      const uint32_t code = sorted_codes_[e];
      const int a = find(static_cast<int>(code >> 1)), c = find(other_end(code));
      if (a == c) continue;
      if (weight <= node[a].threshold && weight <= node[c].threshold) {
        const int root = join(a, c);
        node[root].threshold = weight + k / static_cast<float>(node[root].size);
      }
    }
  }
  // 4. Segments below the minimum size join their neighbours, in edge order.
  // A segment of min_size or more keeps its root here (a join's root is the
  // larger side, and two such segments never join), so an edge between two
  // of them is skipped without a find.
  const int min_size = options_.felzenszwalb_min_size;
  int small_segments = 0;  // roots with size < min_size
  for (int i = 0; i < n; ++i) {
    par[i] = find(i);  // flatten
    if (par[i] == i && node[i].size < min_size) ++small_segments;
  }
  std::vector<uint8_t>& in_large = segment_in_large_;
  in_large.resize(n);
  for (int i = 0; i < n; ++i) in_large[i] = node[par[i]].size >= min_size;
  for (int e = 0; e < m && small_segments > 0; ++e) {
    const uint32_t code = sorted_codes_[e];
    const int a0 = static_cast<int>(code >> 1), c0 = other_end(code);
    if (in_large[a0] && in_large[c0]) continue;
    const int a = find(a0), c = find(c0);
    if (a == c || (node[a].size >= min_size && node[c].size >= min_size)) continue;
    small_segments -= (node[a].size < min_size) + (node[c].size < min_size);
    const int root = join(a, c);
    if (node[root].size < min_size) ++small_segments;
  }
  labels_.create(h, w, CV_32SC1);
  std::vector<int>& compact = compact_label_;
  compact.assign(n, -1);
  int next = 0;
  for (int y = 0; y < h; ++y) {
    int* l = labels_.ptr<int>(y);
    for (int x = 0; x < w; ++x) {
      const int root = find(y * w + x);
      if (compact[root] < 0) compact[root] = next++;
      l[x] = compact[root];
    }
  }
  return next;
}

}  // namespace monofrontier::detector
