#include "detector/detector.h"

#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "detector/crf.h"

namespace monofrontier::detector {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

template <typename T>
std::unique_ptr<T> Own(T value) {
  return std::make_unique<T>(std::move(value));
}

}  // namespace

// Per-track state the facade keeps while the track lives.
struct Detector::Live {
  int id = 0;          // the id reported (the tracker's id of its first line)
  int tracker_id = 0;  // the tracker's id of its current line
  int lost_at = -1;    // frame it was lost (kept for re-identification), -1 = alive
  Eigen::Vector3d base_in_world{NAN, NAN, NAN};  // floor point under its line
  CrfFilter filter;
  TrackHistory history;
  explicit Live(const CrfModel& model) : filter(model) {}
};

namespace {

// The floor point (world z = 0) on the ray through pixel `p`, or NaN when the
// ray points above the horizon or meets the floor beyond 30 m.
Eigen::Vector3d FloorPointUnder(const Eigen::Vector2d& p, const CameraIntrinsics& K,
                                const Eigen::Isometry3d& world_from_camera) {
  const Eigen::Vector3d ray =
      world_from_camera.linear() * Eigen::Vector3d((p.x() - K.cx) / K.fx, (p.y() - K.cy) / K.fy, 1.0);
  const Eigen::Vector3d c = world_from_camera.translation();
  if (!(ray.z() < -1e-9)) return Eigen::Vector3d::Constant(NAN);
  const double t = -c.z() / ray.z();
  if (!(t > 0.0) || t * ray.norm() > 30.0) return Eigen::Vector3d::Constant(NAN);
  return c + t * ray;
}

}  // namespace

Status DetectorOptions::Check() const {
  MF_RETURN_IF_ERROR(lines.Check());
  MF_RETURN_IF_ERROR(flow.Check());
  MF_RETURN_IF_ERROR(tracker.Check());
  MF_RETURN_IF_ERROR(floor.Check());
  MF_RETURN_IF_ERROR(observations.Check());
  MF_RETURN_IF_ERROR(base.Check());
  return OptionCheck("detector")
      .In("frontier_threshold", frontier_threshold, 0, 1, OptionCheck::kOpen)
      .AtLeast("min_track_frames", min_track_frames, 1)
      .AtLeast("revive_frames", revive_frames, 0)
      .Gt("revive_distance_m", revive_distance_m, 0, "metres")
      .Gt("revive_px", revive_px, 0, "pixels");
}

Result<std::unique_ptr<Detector>> Detector::Create(const DetectorOptions& options,
                                                   const CrfModel& model,
                                                   const CameraIntrinsics& intrinsics,
                                                   const CameraMount& mount) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_RETURN_IF_ERROR(model.Check());
  MF_RETURN_IF_ERROR(intrinsics.Check());
  MF_RETURN_IF_ERROR(mount.Check());
  std::unique_ptr<Detector> d(new Detector());
  d->options_ = options;
  d->model_ = model;
  d->intrinsics_ = intrinsics;
  d->mount_ = mount;
  MF_ASSIGN_OR_RETURN(auto lines, VerticalLineDetector::Create(options.lines));
  d->lines_ = Own(std::move(lines));
  MF_ASSIGN_OR_RETURN(auto flow, FlowEstimator::Create(options.flow));
  d->flow_ = Own(std::move(flow));
  if (options.observations.parallax_baseline_frames > 1) {
    MF_ASSIGN_OR_RETURN(auto baseline_flow, FlowEstimator::Create(options.flow));
    d->baseline_flow_ = Own(std::move(baseline_flow));
    d->past_ = FrameHistory(static_cast<size_t>(options.observations.parallax_baseline_frames));
  }
  d->tracker_ = std::make_unique<LineTracker>(options.tracker);
  // Only when enabled: off, the tracker's lines are used as they are, with
  // no copy per frame.
  if (options.base.enabled) d->base_ = std::make_unique<BaseTriangulator>(options.base, intrinsics);
  MF_ASSIGN_OR_RETURN(auto floor, FloorSegmenter::Create(options.floor, intrinsics, mount));
  d->floor_ = Own(std::move(floor));
  MF_ASSIGN_OR_RETURN(auto extractor, ObservationExtractor::Create(options.observations));
  d->observations_ = std::make_unique<ObservationSequence>(extractor);
  return d;
}

Detector::~Detector() = default;

Status Detector::SetOracleFloorMask(const cv::Mat& mask) { return floor_->SetOracleMask(mask); }

const cv::Mat& Detector::FloorProbability() const { return floor_->FloorProbability(); }

Status Detector::SetExternalFlow(const cv::Mat& flow) { return flow_->SetExternalFlow(flow); }

Status Detector::SetExternalBaselineFlow(const cv::Mat& flow) {
  if (baseline_flow_ == nullptr) {
    return Error{"detector: an external baseline flow needs observations.parallax_baseline_frames > 1"};
  }
  if (options_.observations.parallax_sweep) {
    return Error{"detector: an external baseline flow is not read with observations.parallax_sweep "
                 "(the sweep matches the images; set it false)"};
  }
  return baseline_flow_->SetExternalFlow(flow);
}

Result<FrameResult> Detector::Process(const cv::Mat& image, const Eigen::Isometry3d& world_from_camera,
                                      double timestamp) {
  return Run(image, world_from_camera, timestamp, nullptr);
}

Result<FrameResult> Detector::ProcessWithLines(
    const cv::Mat& image, const Eigen::Isometry3d& world_from_camera, double timestamp,
    const std::vector<std::pair<int, LineSegment>>& lines) {
  return Run(image, world_from_camera, timestamp, &lines);
}

Result<FrameResult> Detector::Run(const cv::Mat& image, const Eigen::Isometry3d& world_from_camera,
                                  double timestamp,
                                  const std::vector<std::pair<int, LineSegment>>* given) {
  const auto t_start = std::chrono::steady_clock::now();
  if (image.empty() || image.cols != intrinsics_.width || image.rows != intrinsics_.height) {
    return Error{"detector: image is " + std::to_string(image.cols) + "x" +
                 std::to_string(image.rows) + ", the calibration says " +
                 std::to_string(intrinsics_.width) + "x" + std::to_string(intrinsics_.height)};
  }
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    return Error{"detector: images must be 8-bit BGR or grey"};
  }
  if (frame_ > 0 && !(timestamp > last_timestamp_)) {
    return Error{"detector: timestamp " + std::to_string(timestamp) +
                 " is not after the previous frame's " + std::to_string(last_timestamp_)};
  }
  if (!world_from_camera.matrix().allFinite()) return Error{"detector: odometry pose is not finite"};
  cv::Mat bgr = image;
  if (image.type() == CV_8UC1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    image.copyTo(gray_);
  } else {
    cv::cvtColor(image, gray_, cv::COLOR_BGR2GRAY);
  }

  FrameResult result;
  result.frame = frame_;
  result.timestamp = timestamp;

  auto t0 = std::chrono::steady_clock::now();
  MF_RETURN_IF_ERROR(floor_->Update(bgr, gray_, world_from_camera));
  result.times.floor = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  // World up in the camera frame: the vertical vanishing direction.
  const Eigen::Vector3d vertical = world_from_camera.linear().transpose() * Eigen::Vector3d::UnitZ();
  std::vector<LineSegment> detections;
  if (given == nullptr) {
    detections = lines_->Detect(bgr, vertical, intrinsics_, floor_->FloorProbability());
  }
  result.times.lines = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  if (given == nullptr) {
    MF_RETURN_IF_ERROR(tracker_->Update(frame_, prev_gray_, gray_, detections, flow_.get()));
  } else {
    MF_RETURN_IF_ERROR(tracker_->UpdateWithIds(frame_, prev_gray_, gray_, *given, flow_.get()));
  }
  result.times.tracking = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  // Lines the caller gave (oracle edges) keep their ends.
  const std::vector<Track>* reported = &tracker_->tracks();
  if (given == nullptr && base_ != nullptr) {
    corrected_ = base_->Update(*reported, world_from_camera);
    reported = &corrected_;
  }
  const std::vector<Track>& tracks = *reported;
  // The parallax sweep matches smoothed images (ObservationOptions::
  // parallax_sweep_blur_sigma); the history then keeps them. Without a
  // baseline (parallax_baseline_frames 1) there is no sweep.
  const ObservationOptions& oo = options_.observations;
  if (oo.parallax_sweep && oo.parallax_baseline_frames > 1 && oo.parallax_sweep_blur_sigma > 0) {
    cv::GaussianBlur(gray_, sweep_gray_, cv::Size(0, 0), oo.parallax_sweep_blur_sigma);
  } else {
    sweep_gray_.release();
  }
  ObservationSequence::CameraMotion motion;
  motion.world_from_prev = frame_ > 0 ? prev_pose_ : world_from_camera;
  motion.world_from_cur = world_from_camera;
  motion.fx = intrinsics_.fx;
  motion.fy = intrinsics_.fy;
  motion.cx = intrinsics_.cx;
  motion.cy = intrinsics_.cy;
  if (past_.full()) {
    motion.world_from_baseline = past_.oldest_pose();
    motion.baseline_gray = &past_.oldest_image();
    motion.current_gray = sweep_gray_.empty() ? &gray_ : &sweep_gray_;
    motion.baseline_flow = baseline_flow_.get();
  }
  const std::vector<Observation> zs =
      observations_->Update(tracks, floor_->PreviousFloorProbability(), floor_->FloorProbability(),
                            floor_->LastHomography(), motion);
  result.times.observations = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  // Tracks that died this frame end (smoothed), or are kept for
  // re-identification; alive ones step their filter.
  const bool revive = options_.revive_frames > 0 && given == nullptr;
  auto emit = [&](Live* live) {
    TrackHistory h = End(live);
    if (static_cast<int>(h.frames.size()) >= options_.min_track_frames) {
      result.ended.push_back(std::move(h));
    }
  };
  for (const Track& dead : tracker_->TakeDead()) {
    for (auto it = live_.begin(); it != live_.end(); ++it) {
      if ((*it)->lost_at >= 0 || (*it)->tracker_id != dead.id) continue;
      if (revive && (*it)->base_in_world.allFinite()) {
        (*it)->lost_at = frame_;
      } else {
        emit(it->get());
        live_.erase(it);
      }
      break;
    }
  }
  for (auto it = live_.begin(); it != live_.end();) {
    if ((*it)->lost_at >= 0 && frame_ - (*it)->lost_at > options_.revive_frames) {
      emit(it->get());
      it = live_.erase(it);
    } else {
      ++it;
    }
  }
  const Eigen::Isometry3d cam_from_world = world_from_camera.inverse();
  for (size_t i = 0; i < tracks.size(); ++i) {
    const Track& t = tracks[i];
    Live* live = nullptr;
    for (auto& l : live_) {
      if (l->lost_at < 0 && l->tracker_id == t.id) live = l.get();
    }
    // The detected lower end, as the lines born later are: a lost track's
    // point must be found again from a new line's (uncorrected) end.
    const Eigen::Vector2d& detected_end = tracker_->tracks()[i].line.bottom;
    const Eigen::Vector3d base = revive ? FloorPointUnder(detected_end, intrinsics_, world_from_camera)
                                        : Eigen::Vector3d::Constant(NAN);
    if (live == nullptr && revive && base.allFinite()) {
      // A new line: does it continue a lost track?
      double best = options_.revive_distance_m;
      for (auto& l : live_) {
        if (l->lost_at < 0) continue;
        const double d = (l->base_in_world.head<2>() - base.head<2>()).norm();
        const Eigen::Vector3d c = cam_from_world * l->base_in_world;
        if (!(c.z() > 0.05)) continue;
        const double u = intrinsics_.fx * c.x() / c.z() + intrinsics_.cx;
        if (std::abs(u - t.line.bottom.x()) > options_.revive_px || !(d <= best)) continue;
        best = d;
        live = l.get();
      }
      if (live != nullptr) {
        live->lost_at = -1;
        live->tracker_id = t.id;
      }
    }
    if (live == nullptr) {
      live_.push_back(std::make_unique<Live>(model_));
      live = live_.back().get();
      live->id = t.id;
      live->tracker_id = t.id;
      live->history.id = t.id;
    }
    if (base.allFinite()) live->base_in_world = base;
    const double p = live->filter.Step(zs[i]);
    live->history.frames.push_back(frame_);
    live->history.lines.push_back(t.line);
    live->history.observations.push_back(zs[i]);
    live->history.p_filtered.push_back(p);
    TrackState state;
    state.id = live->id;
    state.line = t.line;
    state.observation = zs[i];
    state.p_frontier = p;
    state.frontier = p >= options_.frontier_threshold;
    state.age = t.age;
    state.detected = t.missed == 0;
    result.tracks.push_back(state);
  }
  result.times.crf = MsSince(t0);

  past_.Push(sweep_gray_.empty() ? gray_ : sweep_gray_, world_from_camera);  // nothing kept without a baseline
  std::swap(prev_gray_, gray_);
  prev_pose_ = world_from_camera;
  last_timestamp_ = timestamp;
  ++frame_;
  result.times.total = MsSince(t_start);
  return result;
}

TrackHistory Detector::End(Live* live) {
  TrackHistory h = std::move(live->history);
  h.p_smoothed = SmoothMarginals(model_, h.observations);
  return h;
}

std::vector<TrackHistory> Detector::Finish() {
  std::vector<TrackHistory> out;
  for (auto& l : live_) {
    TrackHistory h = End(l.get());
    if (static_cast<int>(h.frames.size()) >= options_.min_track_frames) out.push_back(std::move(h));
  }
  live_.clear();
  return out;
}

}  // namespace monofrontier::detector
