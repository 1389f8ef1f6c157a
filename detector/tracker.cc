#include "detector/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>
#include <utility>

#include "detector/vertical_lines.h"

namespace monofrontier::detector {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Angle between two segments' directions, degrees in [0, 90].
double AngleBetweenDeg(const LineSegment& a, const LineSegment& b) {
  const Eigen::Vector2d da = a.bottom - a.top, db = b.bottom - b.top;
  const double n = da.norm() * db.norm();
  if (n < 1e-12) return 90.0;
  return std::acos(std::min(1.0, std::abs(da.dot(db)) / n)) * 180.0 / kPi;
}

// Vertical overlap of the v-extents, pixels (negative: a gap).
double VerticalOverlap(const LineSegment& a, const LineSegment& b) {
  return std::min(a.bottom.y(), b.bottom.y()) - std::max(a.top.y(), b.top.y());
}

double VerticalExtent(const LineSegment& s) { return s.bottom.y() - s.top.y(); }

double Median(std::vector<float>* values) {
  if (values->empty()) return 0.0;
  auto mid = values->begin() + values->size() / 2;
  std::nth_element(values->begin(), mid, values->end());
  double m = *mid;
  if (values->size() % 2 == 0) m = 0.5 * (m + *std::max_element(values->begin(), mid));
  return m;
}

// Median flow at the pixels of `line` (1 px steps) inside `flow` over `patch`.
Eigen::Vector2d MedianFlowAlong(const LineSegment& line, const cv::Rect& patch, const cv::Mat& flow) {
  std::vector<float> us, vs;
  const double len = line.Length();
  const int steps = std::max(1, static_cast<int>(std::ceil(len)));
  us.reserve(steps + 1);
  vs.reserve(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector2d p = line.top + (line.bottom - line.top) * (static_cast<double>(k) / steps);
    const int x = static_cast<int>(std::lround(p.x())) - patch.x;
    const int y = static_cast<int>(std::lround(p.y())) - patch.y;
    if (x < 0 || y < 0 || x >= flow.cols || y >= flow.rows) continue;
    const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
    us.push_back(f[0]);
    vs.push_back(f[1]);
  }
  if (us.empty()) return Eigen::Vector2d::Zero();
  return Eigen::Vector2d(Median(&us), Median(&vs));
}

bool MidpointInside(const LineSegment& s, const cv::Size& image) {
  const Eigen::Vector2d m = 0.5 * (s.top + s.bottom);
  return m.x() >= 0 && m.y() >= 0 && m.x() <= image.width - 1 && m.y() <= image.height - 1;
}

}  // namespace

Status TrackerOptions::Check() const {
  return OptionCheck("tracker")
      .Gt("patch_half_width_px", patch_half_width_px, 0)
      .Ge("patch_margin_px", patch_margin_px, 0)
      .Gt("max_match_px", max_match_px, 0)
      .In("max_angle_change_deg", max_angle_change_deg, 0, 90, OptionCheck::kOpenClosed)
      .In("min_overlap_fraction", min_overlap_fraction, 0, 1, OptionCheck::kClosed)
      .AtLeast("max_missed_frames", max_missed_frames, 0)
      .Ge("fragment_offset_px", fragment_offset_px, 0)
      .Ge("fragment_gap_px", fragment_gap_px, 0);
}

cv::Rect PatchAroundLine(const LineSegment& line, double half_width_px, double margin_px,
                         const cv::Size& image) {
  const double u0 = std::min(line.top.x(), line.bottom.x()) - half_width_px;
  const double u1 = std::max(line.top.x(), line.bottom.x()) + half_width_px;
  const double v0 = std::min(line.top.y(), line.bottom.y()) - margin_px;
  const double v1 = std::max(line.top.y(), line.bottom.y()) + margin_px;
  // Clamp before converting: lines far outside must not overflow int.
  auto clamp_int = [](double x) { return static_cast<int>(std::clamp(x, -1e6, 1e6)); };
  const int x0 = clamp_int(std::floor(u0)), x1 = clamp_int(std::ceil(u1));
  const int y0 = clamp_int(std::floor(v0)), y1 = clamp_int(std::ceil(v1));
  return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) & cv::Rect(0, 0, image.width, image.height);
}

double MeanHorizontalDistance(const LineSegment& segment, const LineSegment& line) {
  const Eigen::Vector2d d = line.bottom - line.top;
  double sum = 0;
  for (const Eigen::Vector2d& p : {segment.top, segment.bottom}) {
    if (std::abs(d.y()) < 1e-9) {
      const double n = d.norm();
      sum += n < 1e-12 ? (p - line.top).norm() : std::abs(d.x() * (p.y() - line.top.y()) -
                                                          d.y() * (p.x() - line.top.x())) / n;
    } else {
      const double u_on_line = line.top.x() + (p.y() - line.top.y()) * d.x() / d.y();
      sum += std::abs(p.x() - u_on_line);
    }
  }
  return 0.5 * sum;
}

LineTracker::LineTracker(const TrackerOptions& options) : options_(options) {}

std::vector<Track> LineTracker::TakeDead() { return std::exchange(dead_, {}); }

Status LineTracker::PatchFlows(const cv::Mat& prev_gray, const cv::Mat& gray,
                               FlowEstimator* flow, std::vector<cv::Rect>* patches_out,
                               std::vector<cv::Mat>* flows_out,
                               std::vector<Eigen::Vector2d>* motion_out) {
  const TrackerOptions& o = options_;
  const cv::Size size = gray.size();
  const bool have_prev = !prev_gray.empty();
  // 1. Patches, grouped into flow rois where one computation is cheaper.
  const int n = static_cast<int>(tracks_.size());
  std::vector<cv::Rect>& patches = *patches_out;
  patches.assign(n, cv::Rect());
  for (int i = 0; i < n; ++i) {
    patches[i] = PatchAroundLine(tracks_[i].line, o.patch_half_width_px, o.patch_margin_px, size);
  }
  std::vector<Eigen::Vector2d>& motion = *motion_out;
  motion.assign(n, Eigen::Vector2d::Zero());
  std::vector<cv::Mat>& patch_flows = *flows_out;
  patch_flows.assign(n, cv::Mat());
  if (have_prev && n > 0) {
    const int margin = flow->options().margin_px;
    const cv::Rect bounds(0, 0, size.width, size.height);
    auto crop_area = [&](const cv::Rect& r) {
      return static_cast<long>((cv::Rect(r.x - margin, r.y - margin, r.width + 2 * margin,
                                         r.height + 2 * margin) & bounds).area());
    };
    struct Group {
      cv::Rect roi;
      std::vector<int> members;
    };
    std::vector<Group> groups;
    for (int i = 0; i < n; ++i) {
      if (!patches[i].empty()) groups.push_back({patches[i], {i}});
    }
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t a = 0; a < groups.size() && !merged; ++a) {
        for (size_t b = a + 1; b < groups.size() && !merged; ++b) {
          const cv::Rect joint = groups[a].roi | groups[b].roi;
          if (crop_area(joint) <= crop_area(groups[a].roi) + crop_area(groups[b].roi)) {
            groups[a].roi = joint;
            groups[a].members.insert(groups[a].members.end(), groups[b].members.begin(),
                                     groups[b].members.end());
            groups.erase(groups.begin() + b);
            merged = true;
          }
        }
      }
    }
    const auto flow_start = Clock::now();
    cv::Mat roi_flow;
    for (const Group& g : groups) {
      MF_RETURN_IF_ERROR(flow->Compute(prev_gray, gray, g.roi, &roi_flow));
      ++stats_.flow_rois;
      stats_.flow_pixels += g.roi.area();
      for (int i : g.members) {
        const cv::Rect local(patches[i].x - g.roi.x, patches[i].y - g.roi.y, patches[i].width,
                             patches[i].height);
        patch_flows[i] = roi_flow(local).clone();
        motion[i] = MedianFlowAlong(tracks_[i].line, patches[i], patch_flows[i]);
      }
    }
    stats_.flow_ms = MsSince(flow_start);
  }

  return Status::Ok();
}

Status LineTracker::CheckInputs(const cv::Mat& prev_gray, const cv::Mat& gray,
                                const FlowEstimator* flow) const {
  MF_RETURN_IF_ERROR(options_.Check());
  if (gray.empty() || gray.type() != CV_8UC1) {
    return Error{"tracker: the image must be non-empty CV_8UC1, got " +
                 (gray.empty() ? std::string("an empty image") : cv::typeToString(gray.type()))};
  }
  const bool have_prev = !prev_gray.empty();
  if (have_prev && (prev_gray.type() != CV_8UC1 || prev_gray.size() != gray.size())) {
    return Error{"tracker: the previous image must be CV_8UC1 of the current image's size"};
  }
  if (have_prev && !tracks_.empty() && flow == nullptr) {
    return Error{"tracker: a flow estimator is needed when there is a previous image"};
  }
  return Status::Ok();
}

Status LineTracker::UpdateWithIds(int frame, const cv::Mat& prev_gray, const cv::Mat& gray,
                                  const std::vector<std::pair<int, LineSegment>>& lines,
                                  FlowEstimator* flow) {
  const auto start = Clock::now();
  MF_RETURN_IF_ERROR(CheckInputs(prev_gray, gray, flow));
  std::map<int, const LineSegment*> given;
  for (const auto& [id, line] : lines) {
    if (id < 1) return Error{"tracker: line ids must be >= 1, got " + std::to_string(id)};
    if (!given.emplace(id, &line).second) {
      return Error{"tracker: line id " + std::to_string(id) + " is given twice"};
    }
  }
  dead_.clear();
  stats_ = TrackerStats{};
  std::vector<cv::Rect> patches;
  std::vector<cv::Mat> patch_flows;
  std::vector<Eigen::Vector2d> motion;
  MF_RETURN_IF_ERROR(PatchFlows(prev_gray, gray, flow, &patches, &patch_flows, &motion));
  const cv::Size size = gray.size();
  const TrackerOptions& o = options_;
  std::vector<Track> alive;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track t = std::move(tracks_[i]);
    const auto it = given.find(t.id);
    if (it == given.end()) {
      ++stats_.died;
      dead_.push_back(std::move(t));
      continue;
    }
    t.patch = patches[i];
    t.patch_flow = std::move(patch_flows[i]);
    t.age = frame - t.first_frame;
    t.line = *it->second;
    t.last_seen = frame;
    t.missed = 0;
    ++stats_.matched;
    alive.push_back(std::move(t));
    given.erase(it);
  }
  for (const auto& [id, line] : given) {
    Track t;
    t.id = id;
    t.line = *line;
    t.first_frame = frame;
    t.last_seen = frame;
    t.patch = PatchAroundLine(*line, o.patch_half_width_px, o.patch_margin_px, size);
    ++stats_.born;
    alive.push_back(std::move(t));
  }
  std::sort(alive.begin(), alive.end(), [](const Track& a, const Track& b) { return a.id < b.id; });
  tracks_ = std::move(alive);
  stats_.total_ms = MsSince(start);
  return Status::Ok();
}

Status LineTracker::Update(int frame, const cv::Mat& prev_gray, const cv::Mat& gray,
                           const std::vector<LineSegment>& detections, FlowEstimator* flow) {
  const auto start = Clock::now();
  MF_RETURN_IF_ERROR(CheckInputs(prev_gray, gray, flow));
  const TrackerOptions& o = options_;
  const cv::Size size = gray.size();
  dead_.clear();
  stats_ = TrackerStats{};

  // 1. Patches, grouped into flow rois where one computation is cheaper.
  const int n = static_cast<int>(tracks_.size());
  std::vector<cv::Rect> patches;
  std::vector<cv::Mat> patch_flows;
  std::vector<Eigen::Vector2d> motion;
  MF_RETURN_IF_ERROR(PatchFlows(prev_gray, gray, flow, &patches, &patch_flows, &motion));

  // 2. Predictions.
  std::vector<LineSegment> predicted(n);
  for (int i = 0; i < n; ++i) {
    predicted[i].top = tracks_[i].line.top + motion[i];
    predicted[i].bottom = tracks_[i].line.bottom + motion[i];
  }

  // 3. Greedy one-to-one association by cost.
  const int m = static_cast<int>(detections.size());
  std::vector<std::tuple<double, int, int>> candidates;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const LineSegment& det = detections[j];
      if (AngleBetweenDeg(predicted[i], det) > o.max_angle_change_deg) continue;
      const double shorter = std::min(VerticalExtent(predicted[i]), VerticalExtent(det));
      if (shorter <= 0 || VerticalOverlap(predicted[i], det) < o.min_overlap_fraction * shorter) {
        continue;
      }
      const double cost = MeanHorizontalDistance(det, predicted[i]);
      if (cost <= o.max_match_px) candidates.emplace_back(cost, i, j);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<int> track_of_detection(m, -1);
  std::vector<int> detection_of_track(n, -1);
  for (const auto& [cost, i, j] : candidates) {
    if (detection_of_track[i] >= 0 || track_of_detection[j] >= 0) continue;
    detection_of_track[i] = j;
    track_of_detection[j] = i;
  }

  // 4./5. Update matched tracks, coast or kill the others.
  std::vector<Track> alive;
  std::vector<std::vector<LineSegment>> fragments;  // per alive track updated from detections
  std::vector<int> fragment_track;                  // index into `alive`
  std::vector<int> fragment_prediction;             // index into `predicted`, -1 for births
  alive.reserve(n + m);
  for (int i = 0; i < n; ++i) {
    Track t = std::move(tracks_[i]);
    t.patch = patches[i];
    t.patch_flow = std::move(patch_flows[i]);
    t.age = frame - t.first_frame;
    if (detection_of_track[i] >= 0) {
      t.line = detections[detection_of_track[i]];
      t.last_seen = frame;
      t.missed = 0;
      ++stats_.matched;
      fragment_track.push_back(static_cast<int>(alive.size()));
      fragment_prediction.push_back(i);
      fragments.push_back({t.line});
      alive.push_back(std::move(t));
      continue;
    }
    t.line = predicted[i];
    ++t.missed;
    if (t.missed > o.max_missed_frames || !MidpointInside(t.line, size) || patches[i].empty()) {
      ++stats_.died;
      dead_.push_back(std::move(t));
      continue;
    }
    ++stats_.coasting;
    alive.push_back(std::move(t));
  }

  // Remaining detections, longest first: fragments of a line assigned this
  // frame, or births (which later fragments may join).
  std::vector<int> rest;
  for (int j = 0; j < m; ++j) {
    if (track_of_detection[j] < 0) rest.push_back(j);
  }
  std::vector<int> birth_detection;  // detection index of each birth, in `alive` order
  std::stable_sort(rest.begin(), rest.end(), [&](int a, int b) {
    return detections[a].Length() > detections[b].Length();
  });
  for (int j : rest) {
    const LineSegment& det = detections[j];
    int best = -1;
    double best_offset = 1e300;
    for (size_t f = 0; f < fragments.size(); ++f) {
      const LineSegment& line = alive[fragment_track[f]].line;
      if (AngleBetweenDeg(line, det) > o.max_angle_change_deg) continue;
      // Near the assigned line, or within the extent the flow predicted.
      const bool within_prediction =
          fragment_prediction[f] >= 0 &&
          VerticalOverlap(predicted[fragment_prediction[f]], det) >=
              o.min_overlap_fraction * VerticalExtent(det);
      if (-VerticalOverlap(line, det) > o.fragment_gap_px && !within_prediction) continue;
      const LineSegment top_only{det.top, det.top}, bottom_only{det.bottom, det.bottom};
      const double offset = std::max(MeanHorizontalDistance(top_only, line),
                                     MeanHorizontalDistance(bottom_only, line));
      if (offset <= o.fragment_offset_px && offset < best_offset) {
        best = static_cast<int>(f);
        best_offset = offset;
      }
    }
    if (best >= 0) {
      fragments[best].push_back(det);
      const std::vector<LineSegment> fit = MergeCollinearSegments(fragments[best], 1e9, 1e9);
      // One cluster unless a fragment is degenerate (zero length): keep the line then.
      if (fit.size() == 1) alive[fragment_track[best]].line = fit[0];
      continue;
    }
    Track t;
    t.id = 0;  // assigned below, in detection order
    t.line = det;
    t.first_frame = frame;
    t.last_seen = frame;
    t.age = 0;
    t.missed = 0;
    t.patch = PatchAroundLine(det, o.patch_half_width_px, o.patch_margin_px, size);
    ++stats_.born;
    fragment_track.push_back(static_cast<int>(alive.size()));
    fragment_prediction.push_back(-1);
    fragments.push_back({det});
    birth_detection.push_back(j);
    alive.push_back(std::move(t));
  }
  // Births get ids in the order of their detections (by bottom u from stage
  // 1), not in the longest-first order used above to collect fragments.
  const size_t first_birth = alive.size() - birth_detection.size();
  std::vector<size_t> order(birth_detection.size());
  for (size_t b = 0; b < order.size(); ++b) order[b] = b;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return birth_detection[a] < birth_detection[b]; });
  std::vector<Track> births;
  births.reserve(order.size());
  for (size_t b : order) {
    births.push_back(std::move(alive[first_birth + b]));
    births.back().id = next_id_++;
  }
  alive.resize(first_birth);
  for (Track& t : births) alive.push_back(std::move(t));

  tracks_ = std::move(alive);
  stats_.total_ms = MsSince(start);
  return Status::Ok();
}

}  // namespace monofrontier::detector
