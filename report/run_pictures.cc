#include "report/run_pictures.h"

#include <cmath>
#include <cstdio>
#include <map>

#include <opencv2/imgproc.hpp>

#include "detector/overlay.h"
#include "scoring/methods.h"
#include "worlds/plan_image.h"

namespace monofrontier::report {
namespace {

cv::Point Pixel(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

}  // namespace

cv::Mat DrawOverlay(const cv::Mat& rgb, const std::vector<dataset::EdgeRecord>& edges,
                    const std::vector<detector::TrackState>& tracks, int frame) {
  cv::Mat image = rgb.clone();
  for (const dataset::EdgeRecord& e : edges) {
    const cv::Scalar c = e.frontier ? cv::Scalar(0, 255, 0) : cv::Scalar(40, 90, 160);
    cv::line(image, Pixel(e.image_bottom), Pixel(e.image_top), c, 1, cv::LINE_AA);
  }
  detector::DrawTracks(&image, tracks, 4, 0.6);  // halved below
  char label[32];
  std::snprintf(label, sizeof(label), "frame %d", frame);
  cv::putText(image, label, {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {255, 255, 255}, 2,
              cv::LINE_AA);
  cv::Mat half;
  cv::resize(image, half, cv::Size(image.cols / 2, image.rows / 2), 0, 0, cv::INTER_AREA);
  return half;
}

Status DrawTrackDecisions(const scoring::RunRecord& record, const worlds::World& world,
                          const oracle::Oracle& oracle, cv::Mat* image) {
  const scoring::MethodRecord* crf = nullptr;
  for (const scoring::MethodRecord& m : record.methods) {
    const scoring::MethodInfo* info = scoring::FindMethod(m.name);
    if (info != nullptr && info->kind == scoring::MethodKind::kTrack) {
      crf = &m;
      break;
    }
  }
  if (crf == nullptr) return Status::Ok();
  MF_ASSIGN_OR_RETURN(auto layout, worlds::ComputePlanLayout(world, worlds::PlanImageOptions{}));
  std::map<int, Eigen::Vector2d> bases;
  for (const worlds::VerticalEdge& e : oracle.candidate_edges()) bases[e.id] = e.base;
  // The last track on each edge decides (tracks are sorted by id = birth).
  std::map<int, const scoring::TrackRecord*> by_edge;
  for (const scoring::TrackRecord& t : crf->tracks) {
    if (t.edge_id >= 0) by_edge[t.edge_id] = &t;
  }
  for (const auto& [edge, track] : by_edge) {
    const auto it = bases.find(edge);
    if (it == bases.end()) continue;
    const Eigen::Vector2d p = layout.transform.PixelFromWorld(it->second);
    const cv::Point c(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
    const cv::Scalar fill = track->filtering ? cv::Scalar(40, 200, 40) : cv::Scalar(30, 80, 140);
    cv::circle(*image, c, 7, fill, cv::FILLED, cv::LINE_AA);
    if (track->filtering != track->truth) {
      cv::circle(*image, c, 10, cv::Scalar(0, 0, 230), 2, cv::LINE_AA);
    }
  }
  cv::putText(*image, crf->name + " decisions: green frontier, brown not, red ring wrong",
              cv::Point(10, image->rows - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  return Status::Ok();
}

}  // namespace monofrontier::report
