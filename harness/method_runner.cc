#include "harness/method_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>

#include <opencv2/imgproc.hpp>

#include "detector/flow.h"
#ifdef MONOFRONTIER_HAVE_BASELINE
#include "baseline/sparse_map.h"
#include "scoring/sparse_map_metrics.h"
#endif
#include "worlds/plan_image.h"
#include "scoring/matching.h"
#include "worlds/world.h"

namespace monofrontier::harness {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// DESIGN §5: 8 px at 640 wide, scaled with the image width.
scoring::MatchOptions MatchOptionsFor(const detector::DetectorOptions&, const oracle::Oracle& oracle) {
  scoring::MatchOptions m;
  m.max_horizontal_px = 8.0 * oracle.intrinsics().width / 640.0;
  return m;
}

// The CRF detector and its ablations.
class CrfRunner : public MethodRunner {
 public:
  // How the labels are made from the detector's tracks: the CRF's own, or
  // the scoring's sanity checks (every label frontier, random labels).
  enum class Labels { kCrf, kAlwaysFrontier, kRandom };

  CrfRunner(std::string name, std::unique_ptr<detector::Detector> detector, bool oracle_floor,
            Labels labels, uint64_t seed, const oracle::Oracle& oracle)
      : MethodRunner(std::move(name)),
        detector_(std::move(detector)),
        oracle_floor_(oracle_floor),
        labels_(labels),
        rng_(seed),
        truth_(MatchOptionsFor(detector_->options(), oracle)) {
    truth_options_ = MatchOptionsFor(detector_->options(), oracle);
    for (const worlds::VerticalEdge& e : oracle.candidate_edges()) kinds_[e.id] = e.kind;
  }

  Status Frame(const SimulatedFrame& frame,
               const std::vector<dataset::EdgeRecord>& edges) override {
    const cv::Mat floor_truth = frame.buffers->class_mask ==
                                static_cast<uint8_t>(worlds::ClassId::kFloor);
    if (oracle_floor_) MF_RETURN_IF_ERROR(detector_->SetOracleFloorMask(floor_truth));
    const auto t0 = std::chrono::steady_clock::now();
    auto result = detector_->Process(frame.buffers->rgb, frame.world_from_camera_odometry,
                                     frame.t);
    total_ms_ += MsSince(t0);
    if (!result.ok()) return result.error();
    path_m_.push_back(frame.path_m);

    std::vector<int> ids;
    std::vector<detector::LineSegment> lines, detected;
    for (const detector::TrackState& t : result->tracks) {
      ids.push_back(t.id);
      lines.push_back(t.line);
      if (t.detected) detected.push_back(t.line);
    }
    truth_.AddFrame(frame.index, ids, lines, edges);
    // Line recall over the tall visible edges.
    std::vector<dataset::EdgeRecord> tall;
    for (const dataset::EdgeRecord& e : edges) {
      if (std::abs(e.image_bottom.y() - e.image_top.y()) >= kRecallMinEdgeHeightPx) {
        tall.push_back(e);
      }
    }
    record_.lines_visible += static_cast<long>(tall.size());
    const std::vector<int> match = scoring::MatchLines(detected, tall, truth_options_);
    record_.lines_matched += std::count_if(match.begin(), match.end(), [](int m) { return m >= 0; });
    // Floor IoU at the segmenter's resolution.
    const cv::Mat& p = detector_->FloorProbability();
    if (!p.empty()) {
      cv::Mat truth_small;
      cv::resize(floor_truth, truth_small, p.size(), 0, 0, cv::INTER_NEAREST);
      const cv::Mat mine = p >= 0.5;
      record_.floor_intersection += cv::countNonZero(mine & truth_small);
      record_.floor_union += cv::countNonZero(mine | truth_small);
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
    std::sort(record_.tracks.begin(), record_.tracks.end(),
              [](const scoring::TrackRecord& a, const scoring::TrackRecord& b) {
                return a.id < b.id;
              });
    record_.name = name_;
    return record_;
  }

  const std::vector<detector::TrackState>* LastTracks() const override { return &last_tracks_; }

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
      scoring::TrackRecord r = scoring::ScoreTrack(h, truth_, path_m_,
                                                   detector_->options().frontier_threshold);
      if (r.edge_id >= 0) {
        const auto it = kinds_.find(r.edge_id);
        r.edge_kind = it == kinds_.end() ? "" : it->second;
      }
      record_.tracks.push_back(std::move(r));
      truth_.Forget(h.id);
    }
  }

  std::unique_ptr<detector::Detector> detector_;
  bool oracle_floor_;
  Labels labels_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  scoring::TrackTruth truth_;
  scoring::MatchOptions truth_options_;
  std::map<int, std::string> kinds_;
  std::vector<double> path_m_;
  std::vector<detector::TrackState> last_tracks_;
  scoring::MethodRecord record_;
};

#ifdef MONOFRONTIER_HAVE_BASELINE
// The sparse-map baseline (issue 6), scored detector-free on the oracle's
// edges: each edge's decision is the baseline's label (a kept frontier
// cell within r_f of its base) at the edge's last visible frame, against
// the oracle's label then.
class SparseMapRunner : public MethodRunner {
 public:
  SparseMapRunner(std::unique_ptr<baseline::SparseMap> map, const oracle::Oracle& oracle)
      : MethodRunner("sparse_map"), map_(std::move(map)) {
    for (const worlds::VerticalEdge& e : oracle.candidate_edges()) kinds_[e.id] = e.kind;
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
  std::map<int, std::string> kinds_;
  std::map<int, scoring::EdgeDecision> decisions_;
  std::map<int, bool> unseen_;
  Eigen::Vector2d robot_xy_{0, 0};
  double radius_ = 0.5;
};
#endif

}  // namespace

Result<std::unique_ptr<MethodRunner>> CreateMethodRunner(const std::string& name,
                                                         const detector::CrfModel& model,
                                                         const scenarios::Scenario& scenario,
                                                         const oracle::Oracle& oracle) {
  const bool sanity = name == "always_frontier" || name == "random_labels";
  if (name.rfind("crf", 0) == 0 || sanity) {
    detector::DetectorOptions options;
    detector::CrfModel m = model;
    bool oracle_floor = false;
    if (name == "crf_deepflow" || name == "crf_farneback" || name == "crf_dualtvl1") {
      auto method = detector::ParseFlowMethod(name.substr(4));
      if (!method.ok()) return method.error();
      options.flow.method = *method;
    } else if (name == "crf_floor_only") {
      m.lambda_obs[1] = 0.0;
    } else if (name == "crf_flow_only") {
      m.lambda_obs[0] = 0.0;
    } else if (name == "crf_oracle_floor") {
      options.floor.oracle_mode = true;
      oracle_floor = true;
    } else if (name != "crf" && !sanity) {
      return Error{"unknown method \"" + name + "\""};
    }
    const CrfRunner::Labels labels = name == "always_frontier" ? CrfRunner::Labels::kAlwaysFrontier
                                     : name == "random_labels" ? CrfRunner::Labels::kRandom
                                                               : CrfRunner::Labels::kCrf;
    auto detector = detector::Detector::Create(options, m, scenario.camera, scenario.mount);
    if (!detector.ok()) return detector.error();
    return std::unique_ptr<MethodRunner>(
        new CrfRunner(name, std::move(detector).value(), oracle_floor, labels,
                      scenarios::DeriveSeed(scenario.seed, "random_labels"), oracle));
  }
#ifdef MONOFRONTIER_HAVE_BASELINE
  if (name == "sparse_map") {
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
#endif
  return Error{"unknown method \"" + name + "\""};
}

}  // namespace monofrontier::harness
