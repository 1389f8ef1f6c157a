#include "detector/observations.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"
#include "detector/flow.h"
#include "detector/ground_homography.h"

namespace monofrontier::detector {
namespace {

constexpr int kWidth = 640, kHeight = 480;

LineSegment Line(double u_bottom, double v_bottom, double u_top, double v_top) {
  LineSegment l;
  l.bottom = Eigen::Vector2d(u_bottom, v_bottom);
  l.top = Eigen::Vector2d(u_top, v_top);
  return l;
}

// Ground homography of the default camera driving 5 cm straight ahead.
Eigen::Matrix3d ForwardHomography() {
  const CameraMount mount;
  return GroundHomographyFromPoses(CameraIntrinsics{}, WorldFromCamera(Pose2{0, 0, 0}, mount),
                                   WorldFromCamera(Pose2{0.05, 0, 0}, mount));
}

cv::Mat WarpByH(const cv::Mat& map, const Eigen::Matrix3d& H) {
  cv::Matx33d h;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) h(r, c) = H(r, c);
  cv::Mat out;
  cv::warpPerspective(map, out, h, map.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

// A smooth P(floor) pattern in [0.1, 0.9].
cv::Mat SmoothFloorMap() {
  cv::Mat m(kHeight, kWidth, CV_32FC1);
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u)
      m.at<float>(v, u) = static_cast<float>(0.5 + 0.4 * std::sin(u / 15.0) * std::cos(v / 20.0));
  return m;
}

// A track at `line` whose patch flow is `left` left of u_split and `right`
// from it on.
// A track on the vertical line u = 400 from row 150 down to `v_base`, in a
// 60×200 patch from (370, 140), with zero patch flow.
Track EdgeTrack(int id, double v_base) {
  Track track;
  track.id = id;
  track.line.top = Eigen::Vector2d(400, 150);
  track.line.bottom = Eigen::Vector2d(400, v_base);
  track.patch = cv::Rect(370, 140, 60, 200);
  track.patch_flow = cv::Mat(track.patch.size(), CV_32FC2, cv::Scalar(0, 0));
  return track;
}

// A level camera 0.3 m above the floor looking along world x, moved 5 cm
// to its right (camera x) from the previous frame to the current one.
ObservationSequence::CameraMotion SidewaysMotion() {
  ObservationSequence::CameraMotion motion;
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: camera x, y, z in the world
  motion.world_from_prev.linear() = r;
  motion.world_from_prev.translation() = Eigen::Vector3d(0, 0, 0.3);
  motion.world_from_cur = motion.world_from_prev;
  motion.world_from_cur.translation() = Eigen::Vector3d(0, -0.05, 0.3);
  return motion;
}

Track FlowTrack(const LineSegment& line, cv::Vec2f left, cv::Vec2f right, double u_split) {
  Track t;
  t.id = 1;
  t.line = line;
  t.patch = cv::Rect(static_cast<int>(line.bottom.x()) - 40, static_cast<int>(line.top.y()) - 10,
                     80, static_cast<int>(line.bottom.y() - line.top.y()) + 20);
  t.patch_flow.create(t.patch.size(), CV_32FC2);
  for (int y = 0; y < t.patch.height; ++y)
    for (int x = 0; x < t.patch.width; ++x)
      t.patch_flow.at<cv::Vec2f>(y, x) = t.patch.x + x < u_split ? left : right;
  return t;
}

TEST(ObservationExtractor, PatchesSitBesideTheBottomOfTheLine) {
  const ObservationExtractor extractor{ObservationOptions{}};
  const auto left = extractor.Patches(Line(320, 400, 320, 200), true);
  const auto right = extractor.Patches(Line(320, 400, 320, 200), false);
  ASSERT_EQ(left.size(), 3u);
  ASSERT_EQ(right.size(), 3u);
  // 24×24, 2 px from the line, the lowest reaching 6 px below the bottom end.
  EXPECT_EQ(left[0], cv::Rect(294, 382, 24, 24));  // columns 294..317
  EXPECT_EQ(right[0], cv::Rect(322, 382, 24, 24));
  EXPECT_EQ(right[1], cv::Rect(322, 358, 24, 24));
  EXPECT_EQ(right[2], cv::Rect(322, 334, 24, 24));
}

// Stationary robot (H = I): the region right of the edge gains 0.5 of floor
// probability, the left keeps its floor: right patches +0.5, left 0.
TEST(ObservationExtractor, FloorGainedRightOfTheEdgeIsExact) {
  const LineSegment line = Line(320, 400, 320, 200);
  const cv::Mat prev(kHeight, kWidth, CV_32FC1, cv::Scalar(0.3));
  cv::Mat cur = prev.clone();
  cur.colRange(321, kWidth).setTo(0.8);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Both sides averaged (the paper's z1; the default is now kLarger).
  ObservationOptions options;
  options.sides = PatchSides::kBoth;
  EXPECT_NEAR(ObservationExtractor(options).FloorSpread(line, prev, cur, I), 0.25, 1e-6);
  options.sides = PatchSides::kRight;
  EXPECT_NEAR(ObservationExtractor(options).FloorSpread(line, prev, cur, I), 0.5, 1e-6);
  options.sides = PatchSides::kLeft;
  EXPECT_NEAR(ObservationExtractor(options).FloorSpread(line, prev, cur, I), 0.0, 1e-6);
  options.sides = PatchSides::kLarger;
  EXPECT_NEAR(ObservationExtractor(options).FloorSpread(line, prev, cur, I), 0.5, 1e-6);
}

// Driving forward: the previous floor moves exactly by H, and the floor
// right of the edge (u >= 402 in the current view, which holds the warped
// right patches and none of the left ones) gains 0.5: z1 = (3·0.5 + 3·0)/6.
TEST(ObservationExtractor, FloorGainedWhileDrivingMatchesExpectedAmount) {
  const Eigen::Matrix3d H = ForwardHomography();
  const LineSegment line = Line(400, 380, 400, 250);
  const cv::Mat prev = SmoothFloorMap() * 0.5;
  cv::Mat cur = WarpByH(prev, H);
  cur.colRange(402, kWidth) += 0.5;
  // Both sides averaged (the paper's z1; the default kLarger gives the
  // right side's 0.5, checked below).
  ObservationOptions both;
  both.sides = PatchSides::kBoth;
  const ObservationExtractor extractor{both};
  // The warped patches really are where the test assumes.
  for (bool left : {true, false}) {
    for (const cv::Rect& r : extractor.Patches(line, left)) {
      Eigen::Vector2d a, b;
      ASSERT_TRUE(ApplyHomography(H, Eigen::Vector2d(r.x - 0.5, r.y - 0.5), &a));
      ASSERT_TRUE(ApplyHomography(H, Eigen::Vector2d(r.x + r.width - 0.5, r.y + r.height - 0.5), &b));
      if (left) {
        EXPECT_LT(std::max(a.x(), b.x()), 401.5);
      } else {
        EXPECT_GT(std::min(a.x(), b.x()), 402.5);
      }
    }
  }
  EXPECT_NEAR(extractor.FloorSpread(line, prev, cur, H), 0.25, 0.02);
  EXPECT_NEAR(ObservationExtractor(ObservationOptions{}).FloorSpread(line, prev, cur, H), 0.5, 0.04);
}

TEST(ObservationExtractor, FloorCarriedExactlyByHGivesZero) {
  const Eigen::Matrix3d H = ForwardHomography();
  const cv::Mat prev = SmoothFloorMap();
  const cv::Mat cur = WarpByH(prev, H);
  const ObservationExtractor extractor{ObservationOptions{}};
  for (double u : {150.0, 320.0, 480.0}) {
    const double z1 = extractor.FloorSpread(Line(u, 400, u + 5, 250), prev, cur, H);
    EXPECT_LT(std::abs(z1), 0.02) << "line at u = " << u;
  }
  // Degenerate: nothing moves, nothing changes.
  EXPECT_NEAR(extractor.FloorSpread(Line(320, 400, 320, 250), prev, prev,
                                    Eigen::Matrix3d::Identity()),
              0.0, 1e-9);
}

TEST(ObservationExtractor, GrowingFlowStepGivesPositiveFlowSpread) {
  const ObservationExtractor extractor{ObservationOptions{}};
  const LineSegment line = Line(320, 350, 320, 150);
  const cv::Mat floor(kHeight, kWidth, CV_32FC1, cv::Scalar(0.5));
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Frame t-1: step of 0.5 px/frame across the line; frame t: 1.25 px/frame.
  const Track before = FlowTrack(line, {1.0f, 0.2f}, {1.5f, 0.2f}, 320.0);
  const Track after = FlowTrack(line, {1.0f, 0.2f}, {2.0f, -0.55f}, 320.0);
  double d_before = 0.0, d_after = 0.0;
  (void)extractor.Compute(before, line, floor, floor, I, std::nan(""), &d_before);
  EXPECT_NEAR(d_before, 0.5, 1e-6);
  const Observation obs = extractor.Compute(after, line, floor, floor, I, d_before, &d_after);
  EXPECT_NEAR(d_after, 1.25, 1e-6);  // |(1, 0.75)|
  EXPECT_TRUE(obs.valid);
  EXPECT_NEAR(obs.flow_spread, 0.75, 1e-6);
  EXPECT_NEAR(obs.floor_spread, 0.0, 1e-9);
}

TEST(ObservationExtractor, UniformFlowGivesZeroFlowSpread) {
  const ObservationExtractor extractor{ObservationOptions{}};
  const LineSegment line = Line(320, 350, 322, 150);  // slightly tilted
  const cv::Mat floor(kHeight, kWidth, CV_32FC1, cv::Scalar(0.5));
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  double d1 = 0.0, d2 = 0.0;
  (void)extractor.Compute(FlowTrack(line, {3, 1}, {3, 1}, 0.0), line, floor, floor, I,
                          std::nan(""), &d1);
  const Observation obs =
      extractor.Compute(FlowTrack(line, {4, 1}, {4, 1}, 0.0), line, floor, floor, I, d1, &d2);
  EXPECT_NEAR(d1, 0.0, 1e-9);
  EXPECT_TRUE(obs.valid);
  EXPECT_NEAR(obs.flow_spread, 0.0, 1e-9);
}

TEST(ObservationExtractor, NormalisedFlowDiscontinuityDividesByGroundFlow) {
  ObservationOptions options;
  options.normalise_by_ground_flow = true;
  const ObservationExtractor extractor(options);
  const Eigen::Matrix3d H = ForwardHomography();
  const LineSegment line = Line(400, 380, 400, 250);
  Eigen::Vector2d moved;
  ASSERT_TRUE(ApplyHomography(H, line.bottom, &moved));
  const double ground = (moved - line.bottom).norm();
  ASSERT_GT(ground, options.min_ground_flow);
  const Track t = FlowTrack(line, {1, 0}, {3, 0}, 400.0);
  EXPECT_NEAR(extractor.FlowDiscontinuity(t, line, H), 2.0 / ground, 1e-6);
}

TEST(ObservationExtractor, PatchesOutsideTheImageAreInvalid) {
  const ObservationExtractor extractor{ObservationOptions{}};
  const cv::Mat floor(kHeight, kWidth, CV_32FC1, cv::Scalar(0.5));
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // A coasting track predicted beyond the right border.
  const LineSegment gone = Line(700, 400, 700, 200);
  Track t = FlowTrack(Line(320, 350, 320, 150), {1, 0}, {1, 0}, 0.0);
  t.line = gone;
  double d = 0.0;
  const Observation obs = extractor.Compute(t, gone, floor, floor, I, 0.0, &d);
  EXPECT_FALSE(obs.valid);
  EXPECT_TRUE(std::isnan(extractor.FloorSpread(gone, floor, floor, I)));
  // Right side only, at the border: its patches stick out.
  ObservationOptions right;
  right.sides = PatchSides::kRight;
  EXPECT_TRUE(std::isnan(
      ObservationExtractor(right).FloorSpread(Line(630, 400, 630, 200), floor, floor, I)));
  // Warped out of the image: a line at the bottom edge while driving forward.
  EXPECT_TRUE(std::isnan(extractor.FloorSpread(Line(600, 470, 600, 300), floor, floor,
                                               ForwardHomography())));
  // No flow (a track's first frame): D is unknown, the observation invalid.
  Track no_flow = t;
  no_flow.line = Line(320, 350, 320, 150);
  no_flow.patch_flow = cv::Mat();
  const Observation first = extractor.Compute(no_flow, no_flow.line, floor, floor, I, 0.0, &d);
  EXPECT_FALSE(first.valid);
  EXPECT_TRUE(std::isnan(d));
  // Too few flow pixels beside a short line.
  const Track short_line = FlowTrack(Line(320, 200, 320, 198), {1, 0}, {1, 0}, 0.0);
  EXPECT_TRUE(std::isnan(extractor.FlowDiscontinuity(short_line, short_line.line, I)));
}

TEST(ObservationSequence, RemembersTracksByIdAndForgetsDeadOnes) {
  ObservationSequence sequence{ObservationExtractor(ObservationOptions{})};
  const cv::Mat floor(kHeight, kWidth, CV_32FC1, cv::Scalar(0.5));
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const LineSegment line = Line(320, 350, 320, 150);
  auto step = [&](double s) {
    Track t = FlowTrack(line, {1, 0}, {static_cast<float>(1 + s), 0}, 320.0);
    t.id = 7;
    return t;
  };
  auto o1 = sequence.Update({step(0.2)}, floor, floor, I);
  ASSERT_EQ(o1.size(), 1u);
  EXPECT_FALSE(o1[0].valid);  // first sight: no previous line
  auto o2 = sequence.Update({step(0.5)}, floor, floor, I);
  EXPECT_TRUE(o2[0].valid);
  EXPECT_NEAR(o2[0].flow_spread, 0.3, 1e-6);
  auto o3 = sequence.Update({}, floor, floor, I);  // track 7 died
  EXPECT_TRUE(o3.empty());
  auto o4 = sequence.Update({step(0.9)}, floor, floor, I);
  EXPECT_FALSE(o4[0].valid);  // a new life for id 7 starts afresh
}

TEST(ObservationSequence, WindowedCuesSumTheChangeOverTheWindow) {
  // Uniform floor maps 0.1, 0.2, ... (identity motion): per frame the floor
  // gains 0.1 everywhere; over a 3-frame window 0.3. D grows by 0.3 px/frame
  // each frame: per frame z2 = 0.3, over 3 frames 0.9, and its level is D.
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const LineSegment line = Line(320, 350, 320, 150);
  auto run = [&](ObservationOptions options) {
    ObservationSequence sequence{ObservationExtractor(options)};
    std::vector<Observation> last;
    for (int f = 1; f <= 5; ++f) {
      const cv::Mat prev(kHeight, kWidth, CV_32FC1, cv::Scalar(0.1 * (f - 1)));
      const cv::Mat cur(kHeight, kWidth, CV_32FC1, cv::Scalar(0.1 * f));
      Track t = FlowTrack(line, {1, 0}, {static_cast<float>(1 + 0.3 * f), 0}, 320.0);
      last = sequence.Update({t}, prev, cur, I);
    }
    return last.at(0);
  };
  ObservationOptions per_frame;  // the paper's per-frame z1 (default 20 frames)
  per_frame.floor_window_frames = 1;
  const Observation one = run(per_frame);
  EXPECT_TRUE(one.valid);
  EXPECT_NEAR(one.floor_spread, 0.1, 1e-5);
  EXPECT_NEAR(one.flow_spread, 0.3, 1e-5);
  ObservationOptions windowed;
  windowed.floor_window_frames = 3;
  windowed.flow_window_frames = 3;
  const Observation three = run(windowed);
  EXPECT_TRUE(three.valid);
  EXPECT_NEAR(three.floor_spread, 0.3, 1e-5);
  EXPECT_NEAR(three.flow_spread, 0.9, 1e-5);
  // A window longer than the track: from its birth (4 frames back at frame 5).
  windowed.floor_window_frames = 10;
  windowed.flow_window_frames = 1;
  windowed.flow_change = false;
  const Observation level = run(windowed);
  EXPECT_NEAR(level.floor_spread, 0.4, 1e-5);
  EXPECT_NEAR(level.flow_spread, 1.5, 1e-5);
}

TEST(ObservationOptions, CheckMessagesNameTheField) {
  EXPECT_TRUE(ObservationOptions{}.Check().ok());
  auto message = [](auto mutate) {
    ObservationOptions o;
    mutate(o);
    const Status s = o.Check();
    return s.ok() ? std::string("ok") : s.error().message;
  };
  EXPECT_EQ(message([](auto& o) { o.patch_size = 2; }),
            "observations.patch_size: must be in 4..256 pixels, got 2");
  EXPECT_EQ(message([](auto& o) { o.patches_per_side = 0; }),
            "observations.patches_per_side: must be in 1..16, got 0");
  EXPECT_EQ(message([](auto& o) { o.strip_width = 0.5; }),
            "observations.strip_width: must be >= 1 pixel, got 0.5");
  EXPECT_EQ(message([](auto& o) { o.min_strip_pixels = 0; }),
            "observations.min_strip_pixels: must be >= 1, got 0");
  EXPECT_EQ(message([](auto& o) { o.min_usable_patch_fraction = 0.0; }),
            "observations.min_usable_patch_fraction: must be in (0, 1], got 0");
  EXPECT_EQ(message([](auto& o) { o.min_ground_flow = -1; }),
            "observations.min_ground_flow: must be > 0 pixels/frame, got -1");
  EXPECT_EQ(message([](auto& o) { o.floor_window_frames = 0; }),
            "observations.floor_window_frames: must be in 1..60 frames, got 0");
  EXPECT_EQ(message([](auto& o) { o.flow_window_frames = 61; }),
            "observations.flow_window_frames: must be in 1..60 frames, got 61");
  ObservationOptions bad;
  bad.patch_gap = -1.0;
  const auto created = ObservationExtractor::Create(bad);
  ASSERT_FALSE(created.ok());
  EXPECT_EQ(created.error().message, "observations.patch_gap: must be >= 0 pixels, got -1");
}

// Prints the cost of 20 tracks per frame (typical); asserts nothing on time.
TEST(ObservationExtractor, PrintsTimings) {
  const ObservationExtractor extractor{ObservationOptions{}};
  const Eigen::Matrix3d H = ForwardHomography();
  const cv::Mat prev = SmoothFloorMap();
  const cv::Mat cur = WarpByH(prev, H);
  std::vector<Track> tracks;
  for (int i = 0; i < 20; ++i) {
    const double u = 40 + 28 * i;
    Track t = FlowTrack(Line(u, 400, u, 200), {1, 0}, {2, 0}, u);
    t.id = i + 1;
    tracks.push_back(t);
  }
  double best = 1e9, best_floor = 1e9, best_flow = 1e9;
  auto ms_since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  for (int rep = 0; rep < 20; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    for (const Track& t : tracks) {
      double d;
      (void)extractor.Compute(t, t.line, prev, cur, H, 0.5, &d);
    }
    best = std::min(best, ms_since(t0));
    t0 = std::chrono::steady_clock::now();
    for (const Track& t : tracks) (void)extractor.FloorSpread(t.line, prev, cur, H);
    best_floor = std::min(best_floor, ms_since(t0));
    t0 = std::chrono::steady_clock::now();
    for (const Track& t : tracks) (void)extractor.FlowDiscontinuity(t, t.line, H);
    best_flow = std::min(best_flow, ms_since(t0));
  }
  std::printf("[ observations ] 20 tracks (6 patches of 24x24, 200-px lines): %.3f ms/frame "
              "(z1 %.3f, z2 %.3f)\n",
              best, best_floor, best_flow);
}

// top_height: a level camera 0.3 m above the floor, an edge standing at
// depth 2 m (its base at v = 239.5 + 525 * 0.3 / 2). Its upper end at v =
// 150 is 0.3 + 2 * 89.5 / 525 m above the floor; a later, shorter line of
// the same track (upper end at v = 250, below the horizon) does not lower
// the track's largest height; a track that only ever shows the short line
// stands 0.3 * (v_b - 250) / (v_b - 239.5) m high, lower than the camera; a
// lower end above the horizon gives no height.
TEST(ObservationSequence, TopHeightIsTheLargestHeightOfTheUpperEndSoFar) {
  const ObservationSequence::CameraMotion motion = SidewaysMotion();
  const double v_base = 239.5 + 525.0 * 0.3 / 2.0;
  const cv::Mat floor(480, 640, CV_32FC1, cv::Scalar(0));
  const Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  ObservationSequence sequence{ObservationExtractor(ObservationOptions{})};
  Track tall = EdgeTrack(4, v_base);
  std::vector<Observation> zs = sequence.Update({tall}, floor, floor, h, motion);
  ASSERT_EQ(zs.size(), 1u);
  const double tall_height = 0.3 + 2.0 * 89.5 / 525.0;
  EXPECT_NEAR(zs[0].top_height, tall_height, 1e-9);
  Track cut = tall;
  cut.line.top = Eigen::Vector2d(400, 250);
  zs = sequence.Update({cut}, floor, floor, h, motion);
  EXPECT_NEAR(zs[0].top_height, tall_height, 1e-9);
  ObservationSequence fresh{ObservationExtractor(ObservationOptions{})};
  zs = fresh.Update({cut}, floor, floor, h, motion);
  EXPECT_NEAR(zs[0].top_height, 0.3 * (v_base - 250.0) / (v_base - 239.5), 1e-9);
  EXPECT_LT(zs[0].top_height, 0.3);
  ObservationSequence high{ObservationExtractor(ObservationOptions{})};
  Track above = EdgeTrack(5, 200.0);
  above.line.top = Eigen::Vector2d(400, 100);
  zs = high.Update({above}, floor, floor, h, motion);
  EXPECT_TRUE(std::isnan(zs[0].top_height));
  // Capped at top_height_max: the same track reads the cap, its state keeps
  // the height.
  ObservationOptions low_cap;
  low_cap.top_height_max = 0.5;
  ObservationSequence capped{ObservationExtractor(low_cap)};
  EXPECT_EQ(capped.Update({tall}, floor, floor, h, motion)[0].top_height, 0.5);
  EXPECT_EQ(capped.Update({cut}, floor, floor, h, motion)[0].top_height, 0.5);
  // The cue by name, in CueValues.
  const std::vector<CueInfo>& cues = ObservationCues();
  EXPECT_EQ(std::string(cues.back().name), "top_height");
  EXPECT_NEAR(CueValues(sequence.Update({tall}, floor, floor, h, motion)[0]).back(), tall_height,
              1e-9);
}

// A level camera 0.3 m above the floor looking along world x, moved 5 cm
// to its right (camera x): a point at depth Z moves -525 * 0.05 / Z px. An
// edge whose base sits at depth 2 m (v = 239.5 + 525 * 0.3 / 2): its left
// side moves with it (a surface at the edge's depth), its right side not at
// all (a background at infinity), so the parallax fractions are 0 and 1.
TEST(ObservationSequence, ParallaxOfTheFarSideAndFloorBeyondTheBase) {
  const ObservationSequence::CameraMotion motion = SidewaysMotion();
  const double v_base = 239.5 + 525.0 * 0.3 / 2.0;
  const double shift = -525.0 * 0.05 / 2.0;

  Track track = EdgeTrack(4, v_base);
  for (int y = 0; y < track.patch_flow.rows; ++y) {
    for (int x = 0; x < track.patch_flow.cols; ++x) {
      if (track.patch.x + x < 400) track.patch_flow.at<cv::Vec2f>(y, x) = cv::Vec2f(shift, 0);
    }
  }
  // Floor beyond the base on the right (the far side) only.
  cv::Mat floor(480, 640, CV_32FC1, cv::Scalar(0));
  floor(cv::Rect(400, 200, 240, 280)).setTo(1.0);
  floor(cv::Rect(0, static_cast<int>(v_base), 640, 480 - static_cast<int>(v_base))).setTo(1.0);

  // The tracker's flow between consecutive frames: a one-frame baseline.
  ObservationOptions one_frame;
  one_frame.parallax_baseline_frames = 1;
  ObservationSequence sequence{ObservationExtractor(one_frame)};
  const Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  // Birth: no flow yet, so no parallax; the floor boxes are single-frame.
  Track born = track;
  born.patch_flow = cv::Mat();
  std::vector<Observation> zs = sequence.Update({born}, floor, floor, h, motion);
  ASSERT_EQ(zs.size(), 1u);
  EXPECT_TRUE(std::isnan(zs[0].parallax));
  EXPECT_NEAR(zs[0].floor_side_max, 1.0, 1e-9);
  zs = sequence.Update({track}, floor, floor, h, motion);
  EXPECT_NEAR(zs[0].parallax, 1.0, 1e-6);
  EXPECT_NEAR(zs[0].parallax_contrast, 1.0, 1e-6);
  EXPECT_NEAR(zs[0].floor_beyond, 1.0, 1e-9);
  EXPECT_NEAR(zs[0].floor_side_max, 1.0, 1e-9);
  // Degenerate: no motion, no parallax defined.
  ObservationSequence still{ObservationExtractor(one_frame)};
  ObservationSequence::CameraMotion rest = motion;
  rest.world_from_cur = rest.world_from_prev;
  still.Update({born}, floor, floor, h, rest);
  zs = still.Update({track}, floor, floor, h, rest);
  EXPECT_TRUE(std::isnan(zs[0].parallax));
  // A line whose lower end is above the horizon has no depth.
  Track high = track;
  high.line.bottom = Eigen::Vector2d(400, 200);
  Track high_born = high;
  high_born.patch_flow = cv::Mat();
  ObservationSequence sky{ObservationExtractor(one_frame)};
  sky.Update({high_born}, floor, floor, h, motion);
  EXPECT_TRUE(std::isnan(sky.Update({high}, floor, floor, h, motion)[0].parallax));
}

// The camera of the baseline-parallax tests: level, 0.3 m above the floor,
// looking along world x and moving 1 cm to its right (world -y) per frame.
Eigen::Isometry3d SlidingCamera(int frame) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  p.translation() = Eigen::Vector3d(0, -0.01 * frame, 0.3);
  return p;
}

// Uniform grey noise blurred by σ 1.5: a texture DIS and the sweep can follow.
cv::Mat BlurredNoise(int rows, int cols, cv::RNG* rng) {
  cv::Mat texture(rows, cols, CV_8UC1);
  rng->fill(texture, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.5);
  return texture;
}

// The scene of the baseline-parallax tests: an edge 2 m in front of the
// SlidingCamera (its base at v = 239.5 + 525 * 0.3 / 2), `texture` on its
// left moving with it (2.625 px left per frame), `background(frame)` on its
// right; frames 0 .. kSlidingBaseline + 1, the parallax's baseline
// kSlidingBaseline frames (the images, and `flow` when not null). `*zs` are
// the last frame's observations; no parallax before the baseline is full.
constexpr int kSlidingBaseline = 3;
// With `near_right_px` > 0 the near surface also covers that many columns
// right of the edge (a door's reveal at the edge's depth).
void PlaySlidingEdge(const ObservationOptions& options, FlowEstimator* flow, const cv::Mat& texture,
                     const std::function<cv::Mat(int)>& background, std::vector<Observation>* zs,
                     int near_right_px = 0) {
  const double v_base = 239.5 + 525.0 * 0.3 / 2.0;
  const double shift = -525.0 * 0.01 / 2.0;
  ObservationSequence sequence{ObservationExtractor(options)};
  const cv::Mat floor(480, 640, CV_32FC1, cv::Scalar(0));
  std::vector<cv::Mat> grays;
  for (int frame = 0; frame <= kSlidingBaseline + 1; ++frame) {
    cv::Mat img = background(frame);
    const double edge = 400 + frame * shift;
    cv::Mat shifted;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, frame * shift - 60, 0, 1, 0);
    cv::warpAffine(texture, shifted, m, img.size(), cv::INTER_LINEAR);
    const cv::Rect near(0, 0, static_cast<int>(std::floor(edge)) + near_right_px, 480);
    shifted(near).copyTo(img(near));
    grays.push_back(img);
    Track track;
    track.id = 2;
    track.line.top = Eigen::Vector2d(edge, 150);
    track.line.bottom = Eigen::Vector2d(edge, v_base);
    track.patch = cv::Rect(static_cast<int>(edge) - 30, 140, 60, 200);
    ObservationSequence::CameraMotion motion;
    motion.world_from_prev = SlidingCamera(std::max(0, frame - 1));
    motion.world_from_cur = SlidingCamera(frame);
    if (frame >= kSlidingBaseline) {
      motion.world_from_baseline = SlidingCamera(frame - kSlidingBaseline);
      motion.baseline_gray = &grays[static_cast<size_t>(frame - kSlidingBaseline)];
      motion.current_gray = &grays[static_cast<size_t>(frame)];
      motion.baseline_flow = flow;
    }
    *zs = sequence.Update({track}, floor, floor, Eigen::Matrix3d::Identity(), motion);
    ASSERT_EQ(zs->size(), 1u);
    if (frame < kSlidingBaseline) {
      EXPECT_TRUE(std::isnan((*zs)[0].parallax)) << "frame " << frame;
    }
  }
}

// DIS flow on rendered-like images: a textured surface at the edge's depth
// (2 m) left of the edge moves 525 * 0.01 / 2 = 2.625 px left per frame as
// the camera moves 1 cm right; the textured background right of it is at
// infinity and stays. The flow from frame t - 3 to t at the track's line of
// frame t - 3 gives parallax fractions near 0 (left) and 1 (right); the
// tracker's patch flow (empty here) is not read.
TEST(ObservationSequence, ParallaxOverABaselineOfFramesUsesItsOwnFlow) {
  ObservationOptions options;
  options.parallax_baseline_frames = kSlidingBaseline;
  options.parallax_baseline_stride = 1;
  options.parallax_sweep = false;  // the flow reading of the parallax
  auto flow = FlowEstimator::Create(FlowOptions{});
  ASSERT_TRUE(flow.ok());
  cv::RNG rng(7);
  const cv::Mat texture = BlurredNoise(480, 760, &rng);
  const cv::Mat background = BlurredNoise(480, 640, &rng);
  std::vector<Observation> zs;
  PlaySlidingEdge(options, &*flow, texture, [&](int) { return background.clone(); }, &zs);
  const double v_base = 239.5 + 525.0 * 0.3 / 2.0;
  const auto pose = SlidingCamera;
  cv::Mat floor(480, 640, CV_32FC1, cv::Scalar(0));
  const Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  constexpr int kBaseline = kSlidingBaseline;
  // Two measurements (frames 3 and 4) summed.
  EXPECT_NEAR(zs[0].parallax, 1.0, 0.02) << "contrast " << zs[0].parallax_contrast;
  EXPECT_NEAR(zs[0].parallax_contrast, 1.0, 0.03);

  // Without the images no parallax is measured, whatever the patch flow says.
  ObservationSequence blind{ObservationExtractor(options)};
  const Track track = EdgeTrack(3, v_base);
  ObservationSequence::CameraMotion motion;
  motion.world_from_prev = pose(0);
  motion.world_from_cur = pose(1);
  for (int frame = 0; frame <= kBaseline + 1; ++frame) zs = blind.Update({track}, floor, floor, h, motion);
  EXPECT_TRUE(std::isnan(zs[0].parallax));
}

// The scene of ParallaxOverABaselineOfFramesUsesItsOwnFlow measured by the
// sweep along the epipolar direction, no flow (DESIGN §2.4): the camera
// moves 1 cm to its right per frame, an edge 2 m away with a textured near
// surface on its left moving with it (α = 0) and a background on its right
// that does not move (at infinity, α = 1). The sweep finds both; a plain
// background gives no parallax on its side (the near side's α is the only
// one, no contrast); a background of fresh noise every frame matches
// nothing (NCC under parallax_sweep_min_ncc).
TEST(ObservationSequence, ParallaxSweepMatchesTheStripsAlongTheEpipolarLine) {
  cv::RNG rng(7);
  const cv::Mat texture = BlurredNoise(480, 760, &rng);
  const cv::Mat textured = BlurredNoise(480, 640, &rng);
  enum class Background { kTextured, kPlain, kNoise };
  const auto run = [&](Background kind, std::vector<Observation>* zs) {
    ObservationOptions options;
    options.parallax_baseline_frames = kSlidingBaseline;
    options.parallax_baseline_stride = 1;
    options.parallax_sweep = true;
    PlaySlidingEdge(options, nullptr, texture, [&](int) {
      if (kind == Background::kTextured) return textured.clone();
      if (kind == Background::kPlain) return cv::Mat(480, 640, CV_8UC1, cv::Scalar(128));
      cv::Mat noise(480, 640, CV_8UC1);
      rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
      return noise;
    }, zs);
  };
  std::vector<Observation> zs;
  run(Background::kTextured, &zs);
  EXPECT_NEAR(zs[0].parallax, 1.0, 0.02) << "contrast " << zs[0].parallax_contrast;
  EXPECT_NEAR(zs[0].parallax_contrast, 1.0, 0.03);
  run(Background::kPlain, &zs);
  EXPECT_NEAR(zs[0].parallax, 0.0, 0.02);
  EXPECT_TRUE(std::isnan(zs[0].parallax_contrast));
  run(Background::kNoise, &zs);
  EXPECT_NEAR(zs[0].parallax, 0.0, 0.02);
  EXPECT_TRUE(std::isnan(zs[0].parallax_contrast));
}

// parallax_sweep_strips: the near surface reaches 18 px right of the edge
// (a reveal at the edge's depth) and the background at infinity lies
// beyond. One strip (5..17 px) sees only the reveal: both sides at the
// edge's depth, α 0. A second strip (17..29 px) sees the background, and the
// side's α is the larger, 1.
TEST(ObservationSequence, ParallaxSweepStripsReachPastARevealBesideTheEdge) {
  cv::RNG rng(7);
  const cv::Mat texture = BlurredNoise(480, 760, &rng);
  const cv::Mat background = BlurredNoise(480, 640, &rng);
  ObservationOptions options;
  options.parallax_baseline_frames = kSlidingBaseline;
  options.parallax_baseline_stride = 1;
  options.parallax_sweep = true;
  std::vector<Observation> zs;
  PlaySlidingEdge(options, nullptr, texture, [&](int) { return background.clone(); }, &zs, 18);
  EXPECT_NEAR(zs[0].parallax, 0.0, 0.03);
  EXPECT_NEAR(zs[0].parallax_contrast, 0.0, 0.05);
  options.parallax_sweep_strips = 2;
  PlaySlidingEdge(options, nullptr, texture, [&](int) { return background.clone(); }, &zs, 18);
  EXPECT_NEAR(zs[0].parallax, 1.0, 0.05);
  EXPECT_NEAR(zs[0].parallax_contrast, 1.0, 0.06);
}

// The edge of ParallaxOfTheFarSideAndFloorBeyondTheBase, whose line of the
// previous frame ended 28 px above the base (a detected end) and whose
// current line ends at it (a triangulated one). The depth from the old end,
// 0.3 * 525 / (290 - 239.5) = 3.12 m, predicts the near surface to move
// -8.42 px where it moves -13.1: its alpha is -(13.125 - 8.416) / 8.416 =
// -0.56, the contrast 1.56. The depth from the current end, carried into
// the previous frame (the camera moved sideways: 2 m there too), gives 0
// and 1, the contrast 1.
TEST(ObservationSequence, ParallaxDepthFromTheCurrentLowerEnd) {
  const ObservationSequence::CameraMotion motion = SidewaysMotion();
  const double v_base = 239.5 + 525.0 * 0.3 / 2.0;
  Track track = EdgeTrack(4, v_base);
  for (int y = 0; y < track.patch_flow.rows; ++y) {
    for (int x = 0; x < track.patch_flow.cols; ++x) {
      if (track.patch.x + x < 400) {
        track.patch_flow.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(-525.0 * 0.05 / 2.0), 0);
      }
    }
  }
  Track born = track;
  born.line.bottom.y() = 290;
  born.patch_flow = cv::Mat();
  const cv::Mat floor(480, 640, CV_32FC1, cv::Scalar(0));
  const Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  const auto second = [&](bool from_current) {
    ObservationOptions options;
    options.parallax_baseline_frames = 1;
    options.parallax_depth_from_current = from_current;
    ObservationSequence sequence{ObservationExtractor(options)};
    sequence.Update({born}, floor, floor, h, motion);
    return sequence.Update({track}, floor, floor, h, motion)[0];
  };
  const double z_old = 0.3 * 525.0 / (290.0 - 239.5);
  const double f_e = 525.0 * 0.05 / z_old, f_obs = 525.0 * 0.05 / 2.0;
  Observation z = second(false);
  EXPECT_NEAR(z.parallax, 1.0, 1e-6);
  EXPECT_NEAR(z.parallax_contrast, 1.0 + (f_obs - f_e) / f_e, 1e-4);
  z = second(true);
  EXPECT_NEAR(z.parallax, 1.0, 1e-6);
  EXPECT_NEAR(z.parallax_contrast, 1.0, 1e-6);
}

// The edge of ParallaxOfTheFarSideAndFloorBeyondTheBase with an
// architrave's outer edge: a second tracked line 13 px right of it, the
// surface between the two at the edge's depth, and beyond the second line a
// background at infinity with floor above the base row (a doorway). The
// first line's right strip (10..22 px) and floor box (2..18 px) reach past
// the second line and see the doorway: parallax 1, floor 5/16. Clipped 3 px
// short of the neighbour the strip is empty (its side undefined) and the box
// is 8 px wide, on the architrave: parallax 0 (the left side), no floor.
TEST(ObservationSequence, ClippedWindowsStopShortOfTheNeighbouringLine) {
  const ObservationSequence::CameraMotion motion = SidewaysMotion();
  const double v_base = 239.5 + 525.0 * 0.3 / 2.0;
  const float shift = static_cast<float>(-525.0 * 0.05 / 2.0);
  constexpr double kDoorway = 413;
  const auto with_flow = [&](Track t) {
    for (int y = 0; y < t.patch_flow.rows; ++y) {
      for (int x = 0; x < t.patch_flow.cols; ++x) {
        t.patch_flow.at<cv::Vec2f>(y, x) = cv::Vec2f(t.patch.x + x < kDoorway ? shift : 0.0f, 0);
      }
    }
    return t;
  };
  const Track jamb_side = with_flow(EdgeTrack(4, v_base));
  Track architrave = EdgeTrack(5, v_base);
  architrave.line.top.x() = architrave.line.bottom.x() = kDoorway;
  architrave.patch.x = 383;
  architrave = with_flow(architrave);
  cv::Mat floor(480, 640, CV_32FC1, cv::Scalar(0));
  floor(cv::Rect(static_cast<int>(kDoorway), 200, 640 - static_cast<int>(kDoorway), 280)).setTo(1.0);
  floor(cv::Rect(0, static_cast<int>(v_base), 640, 480 - static_cast<int>(v_base))).setTo(1.0);
  const Eigen::Matrix3d h = Eigen::Matrix3d::Identity();

  const auto second_frame = [&](const ObservationOptions& options, const Track& neighbour) {
    ObservationSequence sequence{ObservationExtractor(options)};
    std::vector<Track> born = {jamb_side, neighbour};
    for (Track& t : born) t.patch_flow = cv::Mat();
    sequence.Update(born, floor, floor, h, motion);
    return sequence.Update({jamb_side, neighbour}, floor, floor, h, motion)[0];
  };
  ObservationOptions plain;
  plain.parallax_baseline_frames = 1;
  plain.parallax_strip_gap = 10;  // the strips 10..22 px from the line
  Observation z = second_frame(plain, architrave);
  EXPECT_NEAR(z.parallax, 1.0, 1e-6);
  EXPECT_NEAR(z.parallax_contrast, 1.0, 1e-6);
  EXPECT_NEAR(z.floor_beyond, 5.0 / 16.0, 1e-6);

  ObservationOptions clipped = plain;
  clipped.clip_at_neighbours = true;
  z = second_frame(clipped, architrave);
  EXPECT_NEAR(z.parallax, 0.0, 1e-6);
  EXPECT_TRUE(std::isnan(z.parallax_contrast));
  EXPECT_NEAR(z.floor_beyond, 0.0, 1e-9);
  EXPECT_NEAR(z.floor_side_max, 0.0, 1e-9);

  // With no margin the strip keeps 10..13 px: three columns of the
  // architrave (moving) and the doorway's first (at rest), median moving,
  // so parallax 0 on both sides; the box keeps 2..13 px (columns 402..412),
  // all architrave.
  clipped.neighbour_margin_px = 0.0;
  z = second_frame(clipped, architrave);
  EXPECT_NEAR(z.parallax, 0.0, 1e-6);
  EXPECT_NEAR(z.parallax_contrast, 0.0, 1e-6);
  EXPECT_NEAR(z.floor_side_max, 0.0, 1e-9);
  clipped.neighbour_margin_px = 3.0;

  // A line within the margin is the same edge seen twice; one spanning less
  // than half of the window's rows, or beyond the window, bounds nothing.
  Track twin = architrave;
  twin.line.top.x() = twin.line.bottom.x() = 402;
  Track short_line = architrave;  // the architrave's upper part only
  short_line.line.bottom.y() = 200;
  Track far_line = architrave;
  far_line.line.top.x() = far_line.line.bottom.x() = 440;
  for (const Track& neighbour : {twin, short_line, far_line}) {
    const Observation c = second_frame(clipped, neighbour);
    const Observation p = second_frame(plain, neighbour);
    EXPECT_EQ(c.parallax, p.parallax) << neighbour.line.top.transpose();
    EXPECT_EQ(c.floor_beyond, p.floor_beyond) << neighbour.line.top.transpose();
  }
}

TEST(ObservationOptions, GeometricCueOptionsAreChecked) {
  ObservationOptions o;
  o.parallax_window_frames = 0;
  EXPECT_EQ(o.Check().error().message,
            "observations.parallax_window_frames: must be in 1..60 frames, got 0");
  o = {};
  o.parallax_baseline_frames = 31;
  EXPECT_EQ(o.Check().error().message,
            "observations.parallax_baseline_frames: must be in 1..30 frames, got 31");
  o = {};
  o.parallax_baseline_stride = 0;
  EXPECT_EQ(o.Check().error().message,
            "observations.parallax_baseline_stride: must be in 1..30 frames, got 0");
  o = {};
  o.min_parallax_px2 = 0;
  EXPECT_EQ(o.Check().error().message, "observations.min_parallax_px2: must be > 0 pixels^2, got 0");
  o = {};
  o.floor_beyond_lift = -1;
  EXPECT_EQ(o.Check().error().message, "observations.floor_beyond_lift: must be >= 0 pixels, got -1");
  o = {};
  o.neighbour_margin_px = -0.5;
  EXPECT_EQ(o.Check().error().message,
            "observations.neighbour_margin_px: must be >= 0 pixels, got -0.5");
  o = {};
  o.parallax_sweep_strips = 0;
  EXPECT_EQ(o.Check().error().message, "observations.parallax_sweep_strips: must be in 1..8, got 0");
  o = {};
  o.parallax_sweep_step_px = 0;
  EXPECT_EQ(o.Check().error().message,
            "observations.parallax_sweep_step_px: must be > 0 pixels, got 0");
  o = {};
  o.parallax_sweep_min_ncc = 1.5;
  EXPECT_EQ(o.Check().error().message,
            "observations.parallax_sweep_min_ncc: must be in [-1, 1], got 1.5");
  o = {};
  o.parallax_sweep_min_variance = -1;
  EXPECT_EQ(o.Check().error().message,
            "observations.parallax_sweep_min_variance: must be >= 0 grey levels^2, got -1");
  o = {};
  o.top_height_max = 0;
  EXPECT_EQ(o.Check().error().message, "observations.top_height_max: must be > 0 metres, got 0");
}

}  // namespace
}  // namespace monofrontier::detector
