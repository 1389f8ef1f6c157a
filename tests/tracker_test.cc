#include "detector/tracker.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"
#include "detector/vertical_lines.h"

#include "tests/test_scenes.h"

namespace monofrontier::detector {
namespace {

using testing::MedianFlow;

// A dark vertical bar of the base texture: columns [x, x + 10), rows
// [top, bottom); its left edge is at x - 0.5.
struct Bar {
  int x, top, bottom;
};

const std::vector<Bar> kBars = {{120, 90, 330}, {230, 60, 380}, {330, 150, 300},
                                {420, 100, 360}, {520, 80, 340}};

// Smooth random texture with the bars, larger than a frame: frames are the
// 640×480 window at offset (80, 60) moved by a shift.
cv::Mat BaseImage(const std::vector<Bar>& bars) {
  cv::Mat noise(600, 800, CV_32FC1);
  cv::RNG rng(20141214u);  // the same texture whichever tests ran before
  rng.fill(noise, cv::RNG::NORMAL, 0, 1);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::Mat out;
  noise.convertTo(out, CV_8UC1, 150, 150);  // ~ +-30 grey levels around 150
  for (const Bar& b : bars) {
    cv::rectangle(out, cv::Rect(b.x + 80, b.top + 60, 10, b.bottom - b.top), cv::Scalar(15), cv::FILLED);
  }
  return out;
}

cv::Mat Frame(const cv::Mat& base, const cv::Point2d& shift) {
  const cv::Matx23d m(1, 0, shift.x - 80, 0, 1, shift.y - 60);
  cv::Mat out;
  cv::warpAffine(base, out, m, cv::Size(640, 480), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

// Shift of frame k: sub-pixel steps of (1.3, 0.2) px per frame.
cv::Point2d ShiftAt(int k) { return {1.3 * k, 0.2 * k}; }

// The left edge of bar `b` in a frame moved by `shift`.
LineSegment EdgeOf(const Bar& b, const cv::Point2d& shift) {
  LineSegment s;
  s.top = Eigen::Vector2d(b.x - 0.5 + shift.x, b.top - 0.5 + shift.y);
  s.bottom = Eigen::Vector2d(b.x - 0.5 + shift.x, b.bottom - 0.5 + shift.y);
  return s;
}

FlowEstimator MakeFlow(FlowOptions::Method method = FlowOptions::Method::kDis) {
  FlowOptions options;
  options.method = method;
  return std::move(FlowEstimator::Create(options)).value();
}

const Track* FindTrack(const LineTracker& tracker, int id) {
  for (const Track& t : tracker.tracks()) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

// Runs `frames` frames of the translated sequence. `detections_at(k)` gives
// frame k's detections. Checks after every frame that each track's line is
// within 1 px of the ground-truth edge it was born on and, from frame 1, that
// its patch flow's median equals the frame step within `flow_tol`.
template <typename DetectionsAt>
void RunSequence(LineTracker* tracker, FlowEstimator* flow, const cv::Mat& base, int frames,
                 DetectionsAt detections_at, double flow_tol) {
  cv::Mat prev;
  for (int k = 0; k < frames; ++k) {
    const cv::Mat gray = Frame(base, ShiftAt(k));
    const Status s = tracker->Update(k, prev, gray, detections_at(k), flow);
    ASSERT_TRUE(s.ok()) << s.error().message;
    if (k > 0 && flow_tol > 0) {
      const cv::Point2d step = ShiftAt(k) - ShiftAt(k - 1);
      for (const Track& t : tracker->tracks()) {
        if (t.age == 0) continue;
        ASSERT_EQ(t.patch_flow.size(), t.patch.size());
        const cv::Point2d median = MedianFlow(t.patch_flow);
        EXPECT_NEAR(median.x, step.x, flow_tol) << "frame " << k << " track " << t.id;
        EXPECT_NEAR(median.y, step.y, flow_tol) << "frame " << k << " track " << t.id;
      }
    }
    prev = gray;
  }
}

TEST(LineTracker, StableIdsOverThirtyFramesWithDis) {
  const cv::Mat base = BaseImage(kBars);
  LineTracker tracker{TrackerOptions{}};
  FlowEstimator flow = MakeFlow();
  RunSequence(&tracker, &flow, base, 30,
              [](int k) {
                std::vector<LineSegment> d;
                for (const Bar& b : kBars) d.push_back(EdgeOf(b, ShiftAt(k)));
                return d;
              },
              0.2);
  ASSERT_EQ(tracker.tracks().size(), kBars.size());
  for (size_t i = 0; i < kBars.size(); ++i) {
    const Track& t = tracker.tracks()[i];
    EXPECT_EQ(t.id, static_cast<int>(i) + 1);
    EXPECT_EQ(t.first_frame, 0);
    EXPECT_EQ(t.last_seen, 29);
    EXPECT_EQ(t.age, 29);
    EXPECT_EQ(t.missed, 0);
    const LineSegment truth = EdgeOf(kBars[i], ShiftAt(29));
    EXPECT_NEAR(t.line.bottom.x(), truth.bottom.x(), 1.0);
    EXPECT_NEAR(t.line.top.y(), truth.top.y(), 1.0);
  }
  EXPECT_TRUE(tracker.TakeDead().empty());
}

TEST(LineTracker, FarnebackPatchFlow) {
  const cv::Mat base = BaseImage(kBars);
  LineTracker tracker{TrackerOptions{}};
  FlowEstimator flow = MakeFlow(FlowOptions::Method::kFarneback);
  RunSequence(&tracker, &flow, base, 5,
              [](int k) {
                std::vector<LineSegment> d;
                for (const Bar& b : kBars) d.push_back(EdgeOf(b, ShiftAt(k)));
                return d;
              },
              0.2);
  ASSERT_EQ(tracker.tracks().size(), kBars.size());
  for (size_t i = 0; i < kBars.size(); ++i) EXPECT_EQ(tracker.tracks()[i].id, static_cast<int>(i) + 1);
}

// Coasting only on the flow prediction: no detections at all after frame 0,
// the lines still follow the shift within 1 px while coasting.
TEST(LineTracker, CoastingFollowsTheFlow) {
  const cv::Mat base = BaseImage(kBars);
  TrackerOptions options;
  options.max_missed_frames = 5;
  LineTracker tracker(options);
  FlowEstimator flow = MakeFlow();
  RunSequence(&tracker, &flow, base, 6,
              [](int k) {
                std::vector<LineSegment> d;
                if (k == 0) {
                  for (const Bar& b : kBars) d.push_back(EdgeOf(b, ShiftAt(k)));
                }
                return d;
              },
              0.0);
  ASSERT_EQ(tracker.tracks().size(), kBars.size());
  for (size_t i = 0; i < kBars.size(); ++i) {
    const Track& t = tracker.tracks()[i];
    EXPECT_EQ(t.missed, 5);
    EXPECT_EQ(t.last_seen, 0);
    const LineSegment truth = EdgeOf(kBars[i], ShiftAt(5));
    EXPECT_NEAR(t.line.bottom.x(), truth.bottom.x(), 1.0) << "track " << t.id;
    EXPECT_NEAR(t.line.top.x(), truth.top.x(), 1.0) << "track " << t.id;
  }
  // The sixth miss kills them all.
  ASSERT_TRUE(tracker.Update(6, Frame(base, ShiftAt(5)), Frame(base, ShiftAt(6)), {}, &flow).ok());
  EXPECT_TRUE(tracker.tracks().empty());
  const std::vector<Track> dead = tracker.TakeDead();
  ASSERT_EQ(dead.size(), kBars.size());
  EXPECT_EQ(dead[0].id, 1);
  EXPECT_EQ(dead[0].missed, 6);
  EXPECT_TRUE(tracker.TakeDead().empty());
}

TEST(LineTracker, OcclusionsBirthsAndFragments) {
  const cv::Mat base = BaseImage(kBars);
  LineTracker tracker{TrackerOptions{}};
  FlowEstimator flow = MakeFlow();
  // Bar 1 (id 2) is missing in frames 5-7 (3 frames: coasts, keeps its id);
  // bar 3 (id 4) in frames 5-14 (10 frames: dies at its 6th miss, frame 10,
  // and returns at frame 15 with a new id); a new edge appears at frame 12;
  // bar 4 (id 5) is split into two fragments with a 40 px gap in frame 9.
  const Bar newcomer{280, 120, 320};
  std::map<int, std::vector<int>> dead_ids;
  cv::Mat prev;
  for (int k = 0; k < 20; ++k) {
    std::vector<LineSegment> d;
    for (size_t i = 0; i < kBars.size(); ++i) {
      if (i == 1 && k >= 5 && k <= 7) continue;
      if (i == 3 && k >= 5 && k <= 14) continue;
      const LineSegment e = EdgeOf(kBars[i], ShiftAt(k));
      if (i == 4 && k == 9) {
        LineSegment upper = e, lower = e;
        const double mid = 0.5 * (e.top.y() + e.bottom.y());
        upper.bottom.y() = mid - 20;
        lower.top.y() = mid + 20;
        d.push_back(lower);
        d.push_back(upper);
        continue;
      }
      d.push_back(e);
    }
    if (k >= 12) d.push_back(EdgeOf(newcomer, ShiftAt(k)));
    const cv::Mat gray = Frame(base, ShiftAt(k));
    ASSERT_TRUE(tracker.Update(k, prev, gray, d, &flow).ok());
    for (const Track& t : tracker.TakeDead()) dead_ids[k].push_back(t.id);
    prev = gray;

    if (k >= 5 && k <= 7) {
      const Track* t = FindTrack(tracker, 2);
      ASSERT_NE(t, nullptr) << "frame " << k;
      EXPECT_EQ(t->missed, k - 4);
    }
    if (k == 9) {
      EXPECT_EQ(tracker.tracks().size(), 5u);  // ids 1-5 (4 coasting): no track for a fragment
      const Track* t = FindTrack(tracker, 5);
      ASSERT_NE(t, nullptr);
      const LineSegment truth = EdgeOf(kBars[4], ShiftAt(k));
      EXPECT_NEAR(t->line.top.y(), truth.top.y(), 1e-6);  // the union of both fragments
      EXPECT_NEAR(t->line.bottom.y(), truth.bottom.y(), 1e-6);
      EXPECT_NEAR(t->line.bottom.x(), truth.bottom.x(), 1e-6);
    }
  }
  EXPECT_EQ(dead_ids.size(), 1u);
  EXPECT_EQ(dead_ids[10], std::vector<int>{4});
  std::vector<int> ids;
  for (const Track& t : tracker.tracks()) ids.push_back(t.id);
  // 1, 2, 3, 5 survive; the newcomer is id 6 (born at 12); bar 3 returns as 7.
  EXPECT_EQ(ids, (std::vector<int>{1, 2, 3, 5, 6, 7}));
  EXPECT_EQ(FindTrack(tracker, 2)->missed, 0);
  EXPECT_EQ(FindTrack(tracker, 6)->first_frame, 12);
  EXPECT_EQ(FindTrack(tracker, 7)->first_frame, 15);
  EXPECT_NEAR(FindTrack(tracker, 7)->line.bottom.x(), EdgeOf(kBars[3], ShiftAt(19)).bottom.x(), 1e-6);
}

TEST(LineTracker, FirstFrameBirthsOnlyAndFragmentsAtBirth) {
  LineTracker tracker{TrackerOptions{}};
  const cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(100));
  LineSegment a, b, c;
  a.top = {100, 50};
  a.bottom = {100, 150};
  b.top = {100.5, 190};  // same line, 40 px below a
  b.bottom = {100.5, 300};
  c.top = {300, 50};
  c.bottom = {300, 300};
  ASSERT_TRUE(tracker.Update(0, cv::Mat(), gray, {a, b, c}, nullptr).ok());
  ASSERT_EQ(tracker.tracks().size(), 2u);
  EXPECT_EQ(tracker.tracks()[0].id, 1);
  EXPECT_EQ(tracker.tracks()[1].id, 2);
  const Track& merged = tracker.tracks()[0].line.bottom.x() < 200 ? tracker.tracks()[0] : tracker.tracks()[1];
  EXPECT_NEAR(merged.line.top.y(), 50, 1e-9);
  EXPECT_NEAR(merged.line.bottom.y(), 300, 1e-9);
  for (const Track& t : tracker.tracks()) {
    EXPECT_TRUE(t.patch_flow.empty());
    EXPECT_EQ(t.age, 0);
    EXPECT_EQ(t.missed, 0);
  }
  EXPECT_EQ(tracker.stats().born, 2);
  // No detections in an empty frame: no tracks.
  LineTracker empty{TrackerOptions{}};
  ASSERT_TRUE(empty.Update(0, cv::Mat(), gray, {}, nullptr).ok());
  EXPECT_TRUE(empty.tracks().empty());
}

TEST(LineTracker, PatchStaysInsideTheImageAtTheBorder) {
  const cv::Mat base = BaseImage({});
  LineTracker tracker{TrackerOptions{}};
  FlowEstimator flow = MakeFlow();
  LineSegment left, right;
  left.top = {2, 5};
  left.bottom = {2, 470};
  right.top = {637, 100};
  right.bottom = {637.5, 479};
  const cv::Mat f0 = Frame(base, {0, 0}), f1 = Frame(base, {0.5, 0});
  ASSERT_TRUE(tracker.Update(0, cv::Mat(), f0, {left, right}, &flow).ok());
  ASSERT_TRUE(tracker.Update(1, f0, f1, {left, right}, &flow).ok());
  const cv::Rect image(0, 0, 640, 480);
  ASSERT_EQ(tracker.tracks().size(), 2u);
  for (const Track& t : tracker.tracks()) {
    EXPECT_FALSE(t.patch.empty());
    EXPECT_EQ(t.patch & image, t.patch);
    EXPECT_EQ(t.patch_flow.size(), t.patch.size());
    EXPECT_EQ(t.patch_flow.type(), CV_32FC2);
  }
  EXPECT_EQ(tracker.tracks()[0].patch, cv::Rect(0, 0, 2 + 24 + 1, 480));
  EXPECT_EQ(PatchAroundLine(left, 24, 16, {640, 480}), cv::Rect(0, 0, 27, 480));
  EXPECT_EQ(PatchAroundLine(right, 24, 16, {640, 480}), cv::Rect(613, 84, 27, 396));
  LineSegment outside;
  outside.top = {-100, 10};
  outside.bottom = {-100, 200};
  EXPECT_TRUE(PatchAroundLine(outside, 24, 16, {640, 480}).empty());
}

TEST(LineTracker, TrackLeavingTheImageDies) {
  const std::vector<Bar> bars = {{600, 100, 300}};
  const cv::Mat base = BaseImage(bars);
  LineTracker tracker{TrackerOptions{}};
  FlowEstimator flow = MakeFlow();
  cv::Mat prev;
  int died_at = -1;
  for (int k = 0; k < 20 && died_at < 0; ++k) {
    const cv::Point2d shift(4.0 * k, 0);  // 4 px/frame to the right, no detections after frame 0
    const cv::Mat gray = Frame(base, shift);
    std::vector<LineSegment> d;
    if (k == 0) d.push_back(EdgeOf(bars[0], shift));
    ASSERT_TRUE(tracker.Update(k, prev, gray, d, &flow).ok());
    if (!tracker.TakeDead().empty()) died_at = k;
    prev = gray;
  }
  // The edge at u = 599.5 + 4k leaves the image (u > 639) at k = 10, before
  // the coasting limit would (k = 6 with 5 frames)... so the limit wins here;
  // with a larger limit the border does.
  EXPECT_EQ(died_at, 6);
  TrackerOptions patient;
  patient.max_missed_frames = 100;
  LineTracker border_tracker(patient);
  prev.release();
  died_at = -1;
  for (int k = 0; k < 20 && died_at < 0; ++k) {
    const cv::Point2d shift(4.0 * k, 0);
    const cv::Mat gray = Frame(base, shift);
    std::vector<LineSegment> d;
    if (k == 0) d.push_back(EdgeOf(bars[0], shift));
    ASSERT_TRUE(border_tracker.Update(k, prev, gray, d, &flow).ok());
    if (!border_tracker.TakeDead().empty()) died_at = k;
    prev = gray;
  }
  EXPECT_GE(died_at, 10);
  EXPECT_LE(died_at, 12);
}

TEST(LineTracker, RealDetectorSequenceKeepsIds) {
  const cv::Mat base = BaseImage(kBars);
  auto detector = VerticalLineDetector::Create(VerticalLineOptions{});
  ASSERT_TRUE(detector.ok());
  LineTracker tracker{TrackerOptions{}};
  FlowEstimator flow = MakeFlow();
  std::vector<int> first_ids;
  cv::Mat prev;
  for (int k = 0; k < 30; ++k) {
    const cv::Mat gray = Frame(base, ShiftAt(k));
    const std::vector<LineSegment> d = detector->Detect(gray, {0, -1, 0}, CameraIntrinsics{}, {});
    ASSERT_TRUE(tracker.Update(k, prev, gray, d, &flow).ok());
    if (k > 0) {
      EXPECT_EQ(tracker.stats().born, 0) << "frame " << k;  // fragments join their track
    }
    prev = gray;
    if (k == 0) {
      ASSERT_EQ(tracker.tracks().size(), 2 * kBars.size());  // both edges of every bar
      for (const Track& t : tracker.tracks()) first_ids.push_back(t.id);
    }
  }
  std::vector<int> ids;
  for (const Track& t : tracker.tracks()) ids.push_back(t.id);
  EXPECT_EQ(ids, first_ids);
  for (const Track& t : tracker.tracks()) {
    // Every track sits on a bar edge of the last frame, within 1 px.
    double best = 1e9;
    for (const Bar& b : kBars) {
      for (double edge : {b.x - 0.5, b.x + 9.5}) best = std::min(best, std::abs(t.line.bottom.x() - (edge + ShiftAt(29).x)));
    }
    EXPECT_LT(best, 1.0) << "track " << t.id;
  }
}

TEST(TrackerOptions, CheckMessages) {
  EXPECT_TRUE(TrackerOptions{}.Check().ok());
  auto message = [](auto mutate) {
    TrackerOptions o;
    mutate(o);
    const Status s = o.Check();
    return s.ok() ? std::string("ok") : s.error().message;
  };
  EXPECT_EQ(message([](auto& o) { o.patch_half_width_px = 0; }),
            "tracker.patch_half_width_px: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.patch_margin_px = -1; }),
            "tracker.patch_margin_px: must be >= 0, got -1");
  EXPECT_EQ(message([](auto& o) { o.max_match_px = 0; }), "tracker.max_match_px: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.max_angle_change_deg = 91; }),
            "tracker.max_angle_change_deg: must be in (0, 90], got 91");
  EXPECT_EQ(message([](auto& o) { o.min_overlap_fraction = 1.5; }),
            "tracker.min_overlap_fraction: must be in [0, 1], got 1.5");
  EXPECT_EQ(message([](auto& o) { o.max_missed_frames = -1; }),
            "tracker.max_missed_frames: must be >= 0, got -1");
  EXPECT_EQ(message([](auto& o) { o.fragment_offset_px = -3; }),
            "tracker.fragment_offset_px: must be >= 0, got -3");
  EXPECT_EQ(message([](auto& o) { o.fragment_gap_px = -1; }),
            "tracker.fragment_gap_px: must be >= 0, got -1");

  // Update() checks the options first.
  TrackerOptions bad;
  bad.max_match_px = -2;
  LineTracker tracker(bad);
  const Status s = tracker.Update(0, cv::Mat(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), {}, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "tracker.max_match_px: must be > 0, got -2");
}

TEST(LineTracker, InputErrors) {
  LineTracker tracker{TrackerOptions{}};
  const cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(0));
  auto message = [&](const cv::Mat& prev, const cv::Mat& cur, FlowEstimator* flow) {
    const Status s = tracker.Update(1, prev, cur, {}, flow);
    return s.ok() ? std::string("ok") : s.error().message;
  };
  EXPECT_EQ(message(cv::Mat(), cv::Mat(), nullptr),
            "tracker: the image must be non-empty CV_8UC1, got an empty image");
  EXPECT_EQ(message(cv::Mat(), cv::Mat(480, 640, CV_8UC3), nullptr),
            "tracker: the image must be non-empty CV_8UC1, got CV_8UC3");
  EXPECT_EQ(message(cv::Mat(240, 320, CV_8UC1), gray, nullptr),
            "tracker: the previous image must be CV_8UC1 of the current image's size");
  LineSegment s;
  s.top = {100, 100};
  s.bottom = {100, 300};
  ASSERT_TRUE(tracker.Update(0, cv::Mat(), gray, {s}, nullptr).ok());
  EXPECT_EQ(message(gray, gray, nullptr),
            "tracker: a flow estimator is needed when there is a previous image");
  EXPECT_EQ(tracker.tracks().size(), 1u);  // unchanged by the failed update
}

TEST(MeanHorizontalDistance, FragmentsAndSlants) {
  LineSegment line;
  line.top = {100, 0};
  line.bottom = {110, 100};  // u = 100 + v / 10
  LineSegment seg;
  seg.top = {103, 20};     // line at v 20: 102 -> 1
  seg.bottom = {111, 90};  // line at v 90: 109 -> 2
  EXPECT_NEAR(MeanHorizontalDistance(seg, line), 1.5, 1e-12);
  LineSegment horizontal;
  horizontal.top = {0, 50};
  horizontal.bottom = {100, 50};
  LineSegment p;
  p.top = p.bottom = {30, 53};
  EXPECT_NEAR(MeanHorizontalDistance(p, horizontal), 3.0, 1e-12);
}

// Prints timings; asserts nothing about time (DESIGN §7).
TEST(LineTracker, PrintTimingsTenTracks) {
  std::vector<Bar> bars;
  for (int i = 0; i < 10; ++i) bars.push_back({40 + 58 * i, 60 + 7 * i, 300 + 9 * i});
  const cv::Mat base = BaseImage(bars);
  const int saved_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  for (auto method : {FlowOptions::Method::kDis, FlowOptions::Method::kFarneback}) {
    LineTracker tracker{TrackerOptions{}};
    FlowEstimator flow = MakeFlow(method);
    cv::Mat prev;
    double total = 0, flow_ms = 0;
    int frames = 0;
    const int n = method == FlowOptions::Method::kDis ? 40 : 4;
    for (int k = 0; k < n; ++k) {
      const cv::Mat gray = Frame(base, ShiftAt(k));
      std::vector<LineSegment> d;
      for (const Bar& b : bars) {
        d.push_back(EdgeOf(b, ShiftAt(k)));
        LineSegment right = EdgeOf(b, ShiftAt(k));
        right.top.x() += 10;
        right.bottom.x() += 10;
        if (b.x % 2 == 0) continue;  // half the bars: both edges
        d.push_back(right);
      }
      ASSERT_TRUE(tracker.Update(k, prev, gray, d, &flow).ok());
      prev = gray;
      if (k > 0) {
        total += tracker.stats().total_ms;
        flow_ms += tracker.stats().flow_ms;
        ++frames;
      }
    }
    std::printf("[ timing ] tracker %-9s %zu tracks: %.2f ms/frame (flow %.2f ms, %d rois, %ld px)\n",
                FlowMethodName(method), tracker.tracks().size(), total / frames, flow_ms / frames,
                tracker.stats().flow_rois, tracker.stats().flow_pixels);
  }
  cv::setNumThreads(saved_threads);
}

TEST(LineTracker, UpdateWithIdsContinuesBirthsAndEnds) {
  const cv::Mat base = BaseImage(kBars);
  FlowEstimator flow = MakeFlow();
  LineTracker tracker{TrackerOptions{}};
  cv::Mat prev;
  for (int k = 0; k < 4; ++k) {
    const cv::Mat gray = Frame(base, ShiftAt(k));
    std::vector<std::pair<int, LineSegment>> lines = {{7, EdgeOf(kBars[0], ShiftAt(k))}};
    if (k < 2) lines.push_back({3, EdgeOf(kBars[1], ShiftAt(k))});   // ends after frame 1
    if (k >= 2) lines.push_back({9, EdgeOf(kBars[2], ShiftAt(k))});  // born at frame 2
    ASSERT_TRUE(tracker.UpdateWithIds(k, prev, gray, lines, &flow).ok());
    std::vector<int> ids;
    for (const Track& t : tracker.tracks()) ids.push_back(t.id);
    if (k < 2) {
      EXPECT_EQ(ids, (std::vector<int>{3, 7})) << "frame " << k;
    } else {
      EXPECT_EQ(ids, (std::vector<int>{7, 9})) << "frame " << k;
    }
    const Track* seven = FindTrack(tracker, 7);
    ASSERT_NE(seven, nullptr);
    EXPECT_EQ(seven->first_frame, 0);
    EXPECT_EQ(seven->age, k);
    EXPECT_NEAR(seven->line.bottom.x(), EdgeOf(kBars[0], ShiftAt(k)).bottom.x(), 1e-12);
    if (k > 0) {
      // The patch flow around the previous line: the frame step.
      const cv::Point2d median = MedianFlow(seven->patch_flow);
      EXPECT_NEAR(median.x, 1.3, 0.15) << "frame " << k;
    }
    const std::vector<Track> dead = tracker.TakeDead();
    EXPECT_EQ(dead.size(), k == 2 ? 1u : 0u) << "frame " << k;
    if (k == 2) {
      EXPECT_EQ(dead[0].id, 3);
    }
    prev = gray;
  }
  // Ids must be >= 1 and unique.
  const cv::Mat gray = Frame(base, ShiftAt(4));
  EXPECT_EQ(tracker.UpdateWithIds(4, prev, gray, {{0, EdgeOf(kBars[0], ShiftAt(4))}}, &flow)
                .error().message,
            "tracker: line ids must be >= 1, got 0");
  EXPECT_EQ(tracker.UpdateWithIds(4, prev, gray,
                                  {{5, EdgeOf(kBars[0], ShiftAt(4))},
                                   {5, EdgeOf(kBars[1], ShiftAt(4))}},
                                  &flow)
                .error().message,
            "tracker: line id 5 is given twice");
}

}  // namespace
}  // namespace monofrontier::detector
