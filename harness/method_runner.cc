#include "harness/method_runner.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <random>

#include <opencv2/imgproc.hpp>

#include "detector/flow.h"
#include "scoring/matching.h"
#include "worlds/world.h"

namespace monofrontier::harness {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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
        truth_(scoring::MatchOptions{}) {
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
    const std::vector<int> match = scoring::MatchLines(detected, tall, scoring::MatchOptions{});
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
  std::map<int, std::string> kinds_;
  std::vector<double> path_m_;
  std::vector<detector::TrackState> last_tracks_;
  scoring::MethodRecord record_;
};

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
  return Error{"unknown method \"" + name + "\""};
}

}  // namespace monofrontier::harness
