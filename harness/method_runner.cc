#include "harness/method_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>

#include <opencv2/imgproc.hpp>

#include "detector/flow.h"
#include "detector/frame_history.h"
#include "baseline/sparse_map.h"
#include "scoring/sparse_map_metrics.h"
#include "worlds/plan_image.h"
#include "scoring/matching.h"
#include "scoring/track_scorer.h"
#include "scoring/methods.h"
#include "worlds/world.h"

namespace monofrontier::harness {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::map<int, EdgeKind> EdgeKinds(const oracle::Oracle& oracle) {
  std::map<int, EdgeKind> kinds;
  for (const worlds::VerticalEdge& e : oracle.candidate_edges()) kinds[e.id] = e.kind;
  return kinds;
}

cv::Mat ExactFlow(const cv::Mat& prev_depth, const Eigen::Isometry3d& world_from_prev,
                  const Eigen::Isometry3d& world_from_cur, const CameraIntrinsics& k) {
  cv::Mat flow(prev_depth.size(), CV_32FC2);
  const Eigen::Isometry3d cur_from_prev = world_from_cur.inverse() * world_from_prev;
  const Eigen::Matrix3d r = cur_from_prev.linear();
  const Eigen::Vector3d t = cur_from_prev.translation();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < prev_depth.rows; ++y) {
    const float* d = prev_depth.ptr<float>(y);
    cv::Vec2f* out = flow.ptr<cv::Vec2f>(y);
    for (int x = 0; x < prev_depth.cols; ++x) {
      const Eigen::Vector3d ray((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
      // No return: a point at infinity moves with the rotation alone.
      const Eigen::Vector3d p = d[x] > 0 ? Eigen::Vector3d(r * (ray * d[x]) + t) : Eigen::Vector3d(r * ray);
      if (!(p.z() > 1e-6)) {
        out[x] = cv::Vec2f(nan, nan);
        continue;
      }
      const Eigen::Vector2d q = k.Project(p);
      out[x] = cv::Vec2f(static_cast<float>(q.x() - x), static_cast<float>(q.y() - y));
    }
  }
  return flow;
}

namespace {

// What a ladder rung replaces by ground truth (DESIGN §5.7, the oracle ladder).
struct OracleStages {
  bool lines = false;     // stages 1-2: the oracle's visible edges, tracked by edge id
  bool flow = false;      // the exact flow from the rendered depth and the true poses
  bool floor = false;     // the true floor mask
  bool odometry = false;  // the true camera poses
};

// The CRF detector and its ablations.
class CrfRunner : public MethodRunner {
 public:
  // How the labels are made from the detector's tracks: the CRF's own, or
  // the scoring's sanity checks (every label frontier, random labels).
  enum class Labels { kCrf, kAlwaysFrontier, kRandom };

  // `keep_sequences`: keep every ended track as a training sequence
  // (Sequences()); off, Sequences() is null and nothing is kept.
  CrfRunner(std::string name, std::unique_ptr<detector::Detector> detector, OracleStages stages,
            Labels labels, uint64_t seed, const oracle::Oracle& oracle, bool keep_sequences)
      : MethodRunner(std::move(name)),
        detector_(std::move(detector)),
        oracle_floor_(stages.floor),
        stages_(stages),
        intrinsics_(oracle.intrinsics()),
        labels_(labels),
        keep_sequences_(keep_sequences),
        rng_(seed),
        scorer_(scoring::MatchOptionsForWidth(oracle.intrinsics().width), EdgeKinds(oracle),
                detector_->options().frontier_threshold) {
    const int k = detector_->options().observations.parallax_baseline_frames;
    if (stages_.flow && k > 1) past_truth_ = detector::FrameHistory(static_cast<size_t>(k));
  }

  Status Frame(const SimulatedFrame& frame,
               const std::vector<dataset::EdgeRecord>& edges) override {
    const cv::Mat floor_truth = frame.buffers->class_mask ==
                                static_cast<uint8_t>(worlds::ClassId::kFloor);
    if (oracle_floor_) MF_RETURN_IF_ERROR(detector_->SetOracleFloorMask(floor_truth));
    if (stages_.flow) {
      cv::Mat flow;
      if (!prev_depth_.empty()) {
        flow = ExactFlow(prev_depth_, prev_pose_truth_, frame.world_from_camera_truth, intrinsics_);
      }
      MF_RETURN_IF_ERROR(detector_->SetExternalFlow(flow));
      frame.buffers->depth.copyTo(prev_depth_);
      prev_pose_truth_ = frame.world_from_camera_truth;
      // The parallax's own flow over its baseline of k frames.
      if (detector_->options().observations.parallax_baseline_frames > 1) {
        cv::Mat baseline_flow;
        if (past_truth_.full()) {
          baseline_flow = ExactFlow(past_truth_.oldest_image(), past_truth_.oldest_pose(),
                                    frame.world_from_camera_truth, intrinsics_);
        }
        MF_RETURN_IF_ERROR(detector_->SetExternalBaselineFlow(baseline_flow));
        past_truth_.Push(frame.buffers->depth, frame.world_from_camera_truth);
      }
    }
    const Eigen::Isometry3d& pose =
        stages_.odometry ? frame.world_from_camera_truth : frame.world_from_camera_odometry;
    const auto t0 = std::chrono::steady_clock::now();
    Result<detector::FrameResult> result = Error{""};
    if (stages_.lines) {
      // The oracle's visible edges as lines, tracked by edge id (ids >= 1).
      std::vector<std::pair<int, detector::LineSegment>> lines;
      for (const dataset::EdgeRecord& e : edges) {
        detector::LineSegment l;
        l.bottom = e.image_bottom;
        l.top = e.image_top;
        if (l.Length() < 1.0) continue;
        lines.emplace_back(e.id + 1, l);
      }
      result = detector_->ProcessWithLines(frame.buffers->rgb, pose, frame.t, lines);
    } else {
      result = detector_->Process(frame.buffers->rgb, pose, frame.t);
    }
    total_ms_ += MsSince(t0);
    if (!result.ok()) return result.error();

    std::vector<scoring::FrameTrack> tracks;
    for (const detector::TrackState& t : result->tracks) tracks.push_back({t.id, t.line, t.detected});
    scorer_.AddFrame(frame.index, tracks, edges, frame.path_m);
    // Floor IoU at the segmenter's resolution.
    const cv::Mat& p = detector_->FloorProbability();
    if (!p.empty()) {
      cv::Mat truth_small;
      cv::resize(floor_truth, truth_small, p.size(), 0, 0, cv::INTER_NEAREST);
      const cv::Mat mine = p >= 0.5;
      scorer_.AddFloor(cv::countNonZero(mine & truth_small), cv::countNonZero(mine | truth_small));
    }
    Collect(result->ended);
    last_tracks_ = std::move(result->tracks);
    return Status::Ok();
  }

  Result<scoring::MethodRecord> Finish(const oracle::Oracle&) override {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<detector::TrackHistory> rest = detector_->Finish();
    total_ms_ += MsSince(t0);
    Collect(rest);
    return scorer_.Finish(name_);
  }

  const std::vector<detector::TrackState>* LastTracks() const override { return &last_tracks_; }
  const std::vector<detector::TrainingSequence>* Sequences() const override {
    return keep_sequences_ ? &sequences_ : nullptr;
  }
  const std::vector<int>* SequenceIds() const override {
    return keep_sequences_ ? &sequence_ids_ : nullptr;
  }

 private:
  void Collect(const std::vector<detector::TrackHistory>& ended) {
    for (detector::TrackHistory h : ended) {
      if (labels_ != Labels::kCrf) {
        for (size_t k = 0; k < h.p_filtered.size(); ++k) {
          const double p = labels_ == Labels::kAlwaysFrontier ? 1.0 : uniform_(rng_);
          h.p_filtered[k] = p;
          h.p_smoothed[k] = p;
        }
      }
      std::vector<detector::CueVector> cues;
      cues.reserve(h.observations.size());
      for (const detector::Observation& z : h.observations) cues.push_back(detector::CueValues(z));
      const scoring::TrackRecord& r = scorer_.AddEnded(h, cues);
      if (!keep_sequences_) continue;
      detector::TrainingSequence seq;
      seq.observations = h.observations;
      seq.labels = r.labels;
      seq.observations.resize(std::min(seq.observations.size(), seq.labels.size()));
      seq.labels.resize(seq.observations.size());
      sequences_.push_back(std::move(seq));
      sequence_ids_.push_back(h.id);
    }
  }

  std::unique_ptr<detector::Detector> detector_;
  bool oracle_floor_;
  OracleStages stages_;
  CameraIntrinsics intrinsics_;
  cv::Mat prev_depth_;  // the rendered depth of the previous frame (oracle flow)
  Eigen::Isometry3d prev_pose_truth_ = Eigen::Isometry3d::Identity();
  // The depths and true poses of the last parallax_baseline_frames frames
  // (oracle flow with a parallax baseline > 1).
  detector::FrameHistory past_truth_;
  Labels labels_;
  bool keep_sequences_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  scoring::TrackScorer scorer_;
  std::vector<detector::TrackState> last_tracks_;
  std::vector<detector::TrainingSequence> sequences_;
  std::vector<int> sequence_ids_;
};

// The sparse-map baseline (the paper's Section 4), scored detector-free on the oracle's
// edges: each edge's decision is the baseline's label (a kept frontier
// cell within r_f of its base) at the edge's last visible frame, against
// the oracle's label then.
class SparseMapRunner : public MethodRunner {
 public:
  SparseMapRunner(std::unique_ptr<baseline::SparseMap> map, const oracle::Oracle& oracle)
      : MethodRunner("sparse_map"), map_(std::move(map)), kinds_(EdgeKinds(oracle)) {
    radius_ = oracle.options().frontier_radius_m;
  }

  Status Frame(const SimulatedFrame& frame, const std::vector<dataset::EdgeRecord>&) override {
    const auto t0 = std::chrono::steady_clock::now();
    MF_RETURN_IF_ERROR(map_->Process(frame.buffers->rgb, frame.world_from_camera_odometry,
                                     frame.t));
    total_ms_ += MsSince(t0);
    for (const oracle::EdgeTruth& e : frame.truth->visible_edges) {
      scoring::EdgeDecision& d = decisions_[e.id];
      d.edge_id = e.id;
      d.edge_kind = kinds_.count(e.id) ? kinds_[e.id] : e.kind;
      d.truth = e.frontier;
      d.decision = map_->HasFrontierNear(e.base, radius_);
      d.last_frame = frame.index;
      unseen_[e.id] = !FreeCellNear(e.base);
    }
    robot_xy_ = {frame.truth_pose.x, frame.truth_pose.y};
    return Status::Ok();
  }

  Result<scoring::MethodRecord> Finish(const oracle::Oracle& oracle) override {
    scoring::MethodRecord record;
    record.name = name_;
    for (const auto& [id, d] : decisions_) {
      record.edges.push_back(d);
      if (d.truth) {
        ++record.true_frontier_edges;
        if (!d.decision && unseen_[id]) ++record.missed_unseen_floor;
      }
    }
    scoring::SparseMapGrids grids;
    grids.grid = map_->Grid();
    grids.frontier_mask = map_->FrontierMask();
    grids.origin = map_->grid_spec().origin;
    grids.cell_m = map_->grid_spec().cell_m;
    MF_ASSIGN_OR_RETURN(auto metrics,
                        scoring::ComputeSparseMapMetrics(grids, oracle, robot_xy_, {}));
    record.frontier_cells = metrics.frontier_cells;
    record.frontier_cells_into_walls = metrics.into_walls;
    record.map_points = map_->stats().map_points;
    // Where the map points lie (the paper: plain walls are not mapped).
    const cv::Mat& occupied = oracle.occupancy();
    const int reach = static_cast<int>(std::ceil(0.15 / oracle.cell_m()));
    for (const Eigen::Vector3d& p : map_->MapPoints()) {
      if (std::abs(p.z()) < 0.05) {
        ++record.map_points_floor;
        continue;
      }
      const Eigen::Vector2i c = oracle.CellOf(p.head<2>());
      bool near = false;
      for (int r = c.y() - reach; r <= c.y() + reach && !near; ++r) {
        for (int q = c.x() - reach; q <= c.x() + reach && !near; ++q) {
          near = oracle.InGrid(q, r) && occupied.at<uint8_t>(r, q) == 255 &&
                 (oracle.CellCenter(q, r) - p.head<2>()).norm() <= 0.15 + oracle.cell_m();
        }
      }
      record.map_points_walls += near ? 1 : 0;
    }
    return record;
  }

  // The plan with the baseline's grid drawn in it: free cells light, occupied
  // black, kept frontier cells magenta, the oracle's frontier cells as a
  // green outline, map points as dots, the trajectory in blue.
  std::optional<Result<cv::Mat>> Picture(const worlds::World& world, const oracle::Oracle& oracle,
                                         const std::vector<Pose2>& driven) const override {
    worlds::PlanImageOptions options;
    auto plan = worlds::RenderPlanImage(world, options);
    if (!plan.ok()) return Result<cv::Mat>(plan.error());
    auto layout = worlds::ComputePlanLayout(world, options);
    if (!layout.ok()) return Result<cv::Mat>(layout.error());
    cv::Mat image = *plan;
    const worlds::PlanTransform& tf = layout->transform;
    const cv::Mat& grid = map_->Grid();
    const cv::Mat frontier = map_->FrontierMask();
    const cv::Mat truth = oracle.FrontierMask();
    const baseline::GridSpec& spec = map_->grid_spec();
    cv::Mat paint = image.clone();
    for (int row = 0; row < grid.rows; ++row) {
      for (int col = 0; col < grid.cols; ++col) {
        const uint8_t g = grid.at<uint8_t>(row, col);
        const bool f = frontier.at<uint8_t>(row, col) != 0;
        if (g == 0 && !f) continue;
        const Eigen::Vector2d lo = spec.origin + Eigen::Vector2d(col, row) * spec.cell_m;
        const Eigen::Vector2d a = tf.PixelFromWorld(lo);
        const Eigen::Vector2d b = tf.PixelFromWorld(lo + Eigen::Vector2d::Constant(spec.cell_m));
        const cv::Scalar colour = f          ? cv::Scalar(255, 0, 255)
                                  : g == 255 ? cv::Scalar(20, 20, 20)
                                             : cv::Scalar(190, 235, 190);
        cv::rectangle(paint, cv::Point(static_cast<int>(a.x()), static_cast<int>(b.y())),
                      cv::Point(static_cast<int>(b.x()), static_cast<int>(a.y())), colour,
                      cv::FILLED);
      }
    }
    cv::addWeighted(paint, 0.75, image, 0.25, 0.0, image);
    if (truth.size() == grid.size()) {
      for (int row = 0; row < truth.rows; ++row) {
        for (int col = 0; col < truth.cols; ++col) {
          if (!truth.at<uint8_t>(row, col)) continue;
          const Eigen::Vector2d c = tf.PixelFromWorld(oracle.CellCenter(col, row));
          cv::circle(image, cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())), 1,
                     cv::Scalar(0, 160, 0), cv::FILLED);
        }
      }
    }
    for (const Eigen::Vector3d& p : map_->MapPoints()) {
      const Eigen::Vector2d c = tf.PixelFromWorld(p.head<2>());
      cv::circle(image, cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())), 1,
                 cv::Scalar(200, 80, 0), cv::FILLED);
    }
    for (size_t i = 1; i < driven.size(); ++i) {
      const Eigen::Vector2d a = tf.PixelFromWorld({driven[i - 1].x, driven[i - 1].y});
      const Eigen::Vector2d b = tf.PixelFromWorld({driven[i].x, driven[i].y});
      cv::line(image, cv::Point(static_cast<int>(a.x()), static_cast<int>(a.y())),
               cv::Point(static_cast<int>(b.x()), static_cast<int>(b.y())),
               cv::Scalar(160, 60, 0), 2, cv::LINE_AA);
    }
    int y = 24;
    for (const auto& [text, colour] :
         std::vector<std::pair<std::string, cv::Scalar>>{
             {"sparse map: free", cv::Scalar(60, 150, 60)},
             {"sparse map: occupied", cv::Scalar(20, 20, 20)},
             {"sparse map: frontier cells", cv::Scalar(255, 0, 255)},
             {"oracle frontier cells", cv::Scalar(0, 160, 0)},
             {"map points", cv::Scalar(200, 80, 0)}}) {
      cv::putText(image, text, cv::Point(image.cols - 260, image.rows - 140 + y),
                  cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
      y += 18;
    }
    return Result<cv::Mat>(image);
  }

 private:
  // A baseline free cell centre within r_f of `xy`.
  bool FreeCellNear(const Eigen::Vector2d& xy) const {
    const cv::Mat& grid = map_->Grid();
    const baseline::GridSpec& spec = map_->grid_spec();
    const int c0 = static_cast<int>(std::floor((xy.x() - radius_ - spec.origin.x()) / spec.cell_m));
    const int c1 = static_cast<int>(std::floor((xy.x() + radius_ - spec.origin.x()) / spec.cell_m));
    const int r0 = static_cast<int>(std::floor((xy.y() - radius_ - spec.origin.y()) / spec.cell_m));
    const int r1 = static_cast<int>(std::floor((xy.y() + radius_ - spec.origin.y()) / spec.cell_m));
    for (int r = std::max(0, r0); r <= std::min(grid.rows - 1, r1); ++r) {
      for (int c = std::max(0, c0); c <= std::min(grid.cols - 1, c1); ++c) {
        if (grid.at<uint8_t>(r, c) != 128) continue;
        const Eigen::Vector2d centre =
            spec.origin + (Eigen::Vector2d(c, r) + Eigen::Vector2d::Constant(0.5)) * spec.cell_m;
        if ((centre - xy).norm() <= radius_) return true;
      }
    }
    return false;
  }

  std::unique_ptr<baseline::SparseMap> map_;
  std::map<int, EdgeKind> kinds_;
  std::map<int, scoring::EdgeDecision> decisions_;
  std::map<int, bool> unseen_;
  Eigen::Vector2d robot_xy_{0, 0};
  double radius_ = 0.5;
};

// What a method is built from.
struct MethodContext {
  const detector::CrfModel& model;  // the crf methods' model
  const scenarios::Scenario& scenario;
  const oracle::Oracle& oracle;     // the map methods' grid layout
  bool keep_sequences;              // track methods keep their training sequences
};
using MethodBuilder = std::function<Result<std::unique_ptr<MethodRunner>>(
    const std::string& name, const MethodContext& context)>;

// A CRF detector method: the default detector options and the given model,
// changed by `change`.
struct CrfSetup {
  detector::DetectorOptions options;
  detector::CrfModel model;
  OracleStages stages;  // stages replaced by ground truth (the ladder, ablations only)
  CrfRunner::Labels labels = CrfRunner::Labels::kCrf;
};
MethodBuilder Crf(void (*change)(CrfSetup*)) {
  return [change](const std::string& name,
                  const MethodContext& c) -> Result<std::unique_ptr<MethodRunner>> {
    CrfSetup setup{detector::DetectorOptions{}, c.model, OracleStages{}, CrfRunner::Labels::kCrf};
    change(&setup);
    setup.options.floor.oracle_mode = setup.stages.floor;
    MF_ASSIGN_OR_RETURN(auto detector,
                        detector::Detector::Create(setup.options, setup.model, c.scenario.camera,
                                                   c.scenario.mount));
    return std::unique_ptr<MethodRunner>(
        new CrfRunner(name, std::move(detector), setup.stages, setup.labels,
                      scenarios::DeriveSeed(c.scenario.seed, "random_labels"), c.oracle,
                      c.keep_sequences));
  };
}

Result<std::unique_ptr<MethodRunner>> BuildSparseMap(const std::string&, const MethodContext& c) {
  const scenarios::Scenario& scenario = c.scenario;
  const oracle::Oracle& oracle = c.oracle;
  baseline::SparseMapOptions options;
  // The oracle's grid layout, so that scoring compares cell by cell (the
  // grid's extent is the world's bounding box; no labels are read).
  options.grid.grid.origin = oracle.grid_origin();
  options.grid.grid.cols = oracle.cols();
  options.grid.grid.rows = oracle.rows();
  options.grid.grid.cell_m = oracle.cell_m();
  // The robot's own height band and radius (the TurtleBot values by default).
  options.grid.band_max_m = scenario.robot_height;
  options.grid.inflation_radius_m = scenario.mount.robot_radius;
  MF_ASSIGN_OR_RETURN(auto map,
                      baseline::SparseMap::Create(options, scenario.camera, scenario.mount));
  return std::unique_ptr<MethodRunner>(new SparseMapRunner(std::move(map), oracle));
}

// The construction of every scoring::Methods() row.
const std::map<std::string, MethodBuilder>& Builders() {
  using Flow = detector::FlowOptions::Method;
  static const std::map<std::string, MethodBuilder> kBuilders = {
      {"crf", Crf([](CrfSetup*) {})},
      {"crf_deepflow", Crf([](CrfSetup* s) { s->options.flow.method = Flow::kDeepFlow; })},
      {"crf_farneback", Crf([](CrfSetup* s) { s->options.flow.method = Flow::kFarneback; })},
      {"crf_dualtvl1", Crf([](CrfSetup* s) { s->options.flow.method = Flow::kDualTvl1; })},
      {"crf_floor_only", Crf([](CrfSetup* s) {
         if (const int k = s->model.FeatureIndex("flow_spread"); k >= 0) s->model.features[k].SwitchOff();
       })},
      {"crf_flow_only", Crf([](CrfSetup* s) {
         if (const int k = s->model.FeatureIndex("floor_spread"); k >= 0) s->model.features[k].SwitchOff();
       })},
      {"crf_oracle_floor", Crf([](CrfSetup* s) { s->stages.floor = true; })},
      {"crf_oracle_lines", Crf([](CrfSetup* s) { s->stages.lines = true; })},
      // The exact flow in the parallax too: its flow reading, not the sweep.
      {"crf_oracle_flow", Crf([](CrfSetup* s) {
         s->stages.flow = true;
         s->options.observations.parallax_sweep = false;
       })},
      {"crf_oracle_odometry", Crf([](CrfSetup* s) { s->stages.odometry = true; })},
      {"crf_oracle_all", Crf([](CrfSetup* s) {
         s->stages = {true, true, true, true};
         s->options.observations.parallax_sweep = false;
       })},
      {"always_frontier",
       Crf([](CrfSetup* s) { s->labels = CrfRunner::Labels::kAlwaysFrontier; })},
      {"random_labels", Crf([](CrfSetup* s) { s->labels = CrfRunner::Labels::kRandom; })},
      {"sparse_map", BuildSparseMap},
  };
  return kBuilders;
}

}  // namespace

std::vector<std::string> BuiltMethods() {
  std::vector<std::string> names;
  for (const auto& [name, builder] : Builders()) names.push_back(name);
  return names;
}

Result<std::unique_ptr<MethodRunner>> CreateMethodRunner(const std::string& name,
                                                         const detector::CrfModel& model,
                                                         const scenarios::Scenario& scenario,
                                                         const oracle::Oracle& oracle,
                                                         bool keep_sequences) {
  const auto it = Builders().find(name);
  if (it == Builders().end() || scoring::FindMethod(name) == nullptr) {
    return Error{"unknown method \"" + name + "\""};
  }
  return it->second(name, MethodContext{model, scenario, oracle, keep_sequences});
}

}  // namespace monofrontier::harness
