#include "detector/vertical_lines.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"

namespace monofrontier::detector {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Deg(double d) { return d * kPi / 180.0; }

const Eigen::Vector3d kLevelUp(0, -1, 0);

// A box filled from column x0 to x1 - 1 has its edges at x0 - 0.5 and
// x1 - 0.5 (pixel centres at integers).
cv::Mat BoxesImage() {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(70));
  cv::rectangle(img, cv::Rect(100, 120, 80, 230), cv::Scalar(170), cv::FILLED);  // edges 99.5, 179.5
  cv::rectangle(img, cv::Rect(300, 60, 120, 300), cv::Scalar(130), cv::FILLED);  // edges 299.5, 419.5
  cv::rectangle(img, cv::Rect(500, 200, 60, 150), cv::Scalar(20), cv::FILLED);   // edges 499.5, 559.5
  cv::Mat noise(img.size(), CV_16SC1);
  cv::RNG rng(20141214u);  // the same image whichever tests ran before
  rng.fill(noise, cv::RNG::NORMAL, 0, 2);
  cv::Mat out;
  cv::add(img, noise, out, cv::noArray(), CV_8UC1);
  return out;
}

struct ExpectedLine {
  double x;       // pixels
  double top;     // v of the top end
  double bottom;  // v of the bottom end
};

const std::vector<ExpectedLine> kBoxLines = {
    {99.5, 119.5, 349.5}, {179.5, 119.5, 349.5}, {299.5, 59.5, 359.5},
    {419.5, 59.5, 359.5}, {499.5, 199.5, 349.5}, {559.5, 199.5, 349.5}};

const LineSegment* FindNearX(const std::vector<LineSegment>& lines, double x, double tol) {
  const LineSegment* best = nullptr;
  for (const LineSegment& s : lines) {
    const double mx = 0.5 * (s.top.x() + s.bottom.x());
    if (std::abs(mx - x) <= tol && (best == nullptr || s.Length() > best->Length())) best = &s;
  }
  return best;
}

VerticalLineDetector MakeDetector(const VerticalLineOptions& options = {}) {
  auto detector = VerticalLineDetector::Create(options);
  EXPECT_TRUE(detector.ok()) << detector.error().message;
  return std::move(detector).value();
}

// Tolerances: 1 px across the line (the brief), a few px along it: the
// default detection scale is 1/4 vertically, so end points are ~2 px coarse.
void ExpectBoxLines(const std::vector<LineSegment>& lines, double along_tol) {
  EXPECT_EQ(lines.size(), kBoxLines.size());
  for (const ExpectedLine& e : kBoxLines) {
    const LineSegment* s = FindNearX(lines, e.x, 1.0);
    ASSERT_NE(s, nullptr) << "no line at x " << e.x;
    EXPECT_NEAR(s->bottom.x(), e.x, 1.0);
    EXPECT_NEAR(s->top.x(), e.x, 1.0);
    EXPECT_NEAR(s->top.y(), e.top, along_tol) << "x " << e.x;
    EXPECT_NEAR(s->bottom.y(), e.bottom, along_tol) << "x " << e.x;
  }
}

TEST(VerticalLineDetector, FindsBoxEdgesLevelCamera) {
  VerticalLineDetector detector = MakeDetector();
  const std::vector<LineSegment> lines = detector.Detect(BoxesImage(), kLevelUp, CameraIntrinsics{}, {});
  ExpectBoxLines(lines, 4.0);
  for (size_t i = 1; i < lines.size(); ++i) EXPECT_LE(lines[i - 1].bottom.x(), lines[i].bottom.x());
  for (const LineSegment& s : lines) EXPECT_GE(s.bottom.y(), s.top.y());
}

TEST(VerticalLineDetector, FullResolutionIsAccurateToOnePixelAlong) {
  VerticalLineOptions options;
  options.scale = 1.0;
  options.vertical_scale = 1.0;
  VerticalLineDetector detector = MakeDetector(options);
  ExpectBoxLines(detector.Detect(BoxesImage(), kLevelUp, CameraIntrinsics{}, {}), 1.5);
}

// FLD and EDLines at full resolution: 1 px across; their ends stop up to
// ~15 px short of the box corners (their edge chains bend there), so the
// along-line tolerance is 15 px. At reduced scales they lose more (measured
// up to 22 px along and 3 px across), hence scale 1 for them.
TEST(VerticalLineDetector, OtherMethodsFindTheBoxEdges) {
  for (auto method : {VerticalLineOptions::Method::kFld, VerticalLineOptions::Method::kEdLines}) {
    SCOPED_TRACE(VerticalLineMethodName(method));
    VerticalLineOptions options;
    options.method = method;
    options.scale = 1.0;
    options.vertical_scale = 1.0;
    VerticalLineDetector detector = MakeDetector(options);
    ExpectBoxLines(detector.Detect(BoxesImage(), kLevelUp, CameraIntrinsics{}, {}), 15.0);
  }
}

VerticalLineOptions VedgeOptions() {
  VerticalLineOptions options;
  options.method = VerticalLineOptions::Method::kVedge;
  options.scale = 1.0;
  options.vertical_scale = 0.25;
  return options;
}

// vedge at 640x120: 1 px across (sub-pixel maxima), ends within a row of 4 px.
TEST(VerticalLineDetector, VedgeFindsTheBoxEdges) {
  VerticalLineDetector detector = MakeDetector(VedgeOptions());
  const std::vector<LineSegment> lines = detector.Detect(BoxesImage(), kLevelUp, CameraIntrinsics{}, {});
  ExpectBoxLines(lines, 4.0);
  for (const LineSegment& s : lines) {
    EXPECT_NEAR(s.top.x(), s.bottom.x(), 0.2);
    EXPECT_GE(s.bottom.y(), s.top.y());
  }
}

// A corner between two walls of one paint: 4 grey levels of step under
// noise of sigma 1. vedge with its default threshold of 4 finds it to
// 0.5 px; LSD at its usual 320×120 does not (its gradient-angle test needs
// more contrast).
TEST(VerticalLineDetector, VedgeFindsALowContrastCornerThatLsdMisses) {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(120));
  img(cv::Rect(320, 0, 320, 480)).setTo(124);  // edge at 319.5
  cv::Mat noise(img.size(), CV_16SC1);
  cv::RNG rng(7u);
  rng.fill(noise, cv::RNG::NORMAL, 0, 1);
  cv::Mat noisy;
  cv::add(img, noise, noisy, cv::noArray(), CV_8UC1);
  VerticalLineOptions low = VedgeOptions();
  low.vedge_min_gradient = 4;
  VerticalLineDetector vedge = MakeDetector(low);
  const std::vector<LineSegment> lines = vedge.Detect(noisy, kLevelUp, CameraIntrinsics{}, {});
  const LineSegment* s = FindNearX(lines, 319.5, 0.5);
  ASSERT_NE(s, nullptr);
  EXPECT_GE(s->Length(), 400.0);
  // A threshold of 8 does not see it.
  VerticalLineOptions high = VedgeOptions();
  high.vedge_min_gradient = 8;
  EXPECT_EQ(FindNearX(MakeDetector(high).Detect(noisy, kLevelUp, CameraIntrinsics{}, {}), 319.5, 2.0),
            nullptr);
  VerticalLineOptions lsd;
  lsd.method = VerticalLineOptions::Method::kLsd;
  lsd.scale = 0.5;
  lsd.vertical_scale = 0.5;
  EXPECT_EQ(FindNearX(MakeDetector(lsd).Detect(noisy, kLevelUp, CameraIntrinsics{}, {}), 319.5, 2.0),
            nullptr);
}

// A corner between two walls of one paint on a noisy sensor (the kinect_v1
// corridors): a step of 6 grey levels spread over 4 px under a per-pixel
// noise of sigma 3. The fine pass's threshold (3.5 times the gradient noise
// of rows averaged by 4, about 7 levels here, against a gradient of 3) misses
// it; the faint-edge pass (rows averaged by 16, a box derivative over 3
// columns a side: a peak of 5, noise about 0.6 levels) finds it to 1 px, and
// finds nothing in the noise alone.
cv::Mat FaintCornerImage(bool with_step, unsigned seed) {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(120));
  if (with_step) {
    for (int u = 0; u < 640; ++u) {
      // ramp from 120 to 126 over columns 318..320: the edge at 319
      const double level = 120.0 + 6.0 * std::clamp((u - 317) / 4.0, 0.0, 1.0);
      img.col(u).setTo(cv::Scalar(level));
    }
  }
  cv::Mat noise(img.size(), CV_16SC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  cv::Mat noisy;
  cv::add(img, noise, noisy, cv::noArray(), CV_8UC1);
  return noisy;
}

TEST(VerticalLineDetector, FaintPassFindsASameColourCornerUnderSensorNoise) {
  const cv::Mat corner = FaintCornerImage(true, 11u);
  VerticalLineOptions off = VedgeOptions();
  EXPECT_EQ(FindNearX(MakeDetector(off).Detect(corner, kLevelUp, CameraIntrinsics{}, {}), 319.0, 3.0),
            nullptr);
  VerticalLineOptions on = VedgeOptions();
  on.vedge_faint_rows = 4;
  VerticalLineDetector faint = MakeDetector(on);
  const std::vector<LineSegment> lines = faint.Detect(corner, kLevelUp, CameraIntrinsics{}, {});
  const LineSegment* s = FindNearX(lines, 319.0, 1.0);
  ASSERT_NE(s, nullptr);
  EXPECT_GE(s->Length(), 400.0);
  EXPECT_NEAR(s->top.x(), 319.0, 1.0);
  EXPECT_NEAR(s->bottom.x(), 319.0, 1.0);
  EXPECT_EQ(lines.size(), 1u);
  // Noise alone: no line, in either pass, for several noise images.
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    EXPECT_TRUE(faint.Detect(FaintCornerImage(false, seed), kLevelUp, CameraIntrinsics{}, {}).empty())
        << "seed " << seed;
  }
}

// The faint-edge pass on its own: a box derivative's maxima, to sub-pixel,
// its threshold, and the inputs it refuses.
TEST(VerticalEdgeChains, FaintPassBoxDerivative) {
  cv::Mat img(30, 200, CV_32FC1, cv::Scalar(50.0f));
  img(cv::Rect(100, 5, 50, 20)).setTo(53.0f);  // rising edge at 99.5, falling at 149.5, rows 5-24
  const std::vector<cv::Vec4f> chains = DetectFaintVerticalEdgeChains(img, 3, 2.0, 1.0, 0);
  ASSERT_EQ(chains.size(), 2u);
  std::vector<double> xs;
  for (const cv::Vec4f& c : chains) {
    EXPECT_FLOAT_EQ(c[1], 4.5f);
    EXPECT_FLOAT_EQ(c[3], 24.5f);
    EXPECT_NEAR(c[0], c[2], 1e-4);
    xs.push_back(c[0]);
  }
  std::sort(xs.begin(), xs.end());
  // The box derivative of a step is a triangle whose peak lies on the
  // pixel at the step's right (3 columns of a side: 100 and 150, the
  // maximum's plateau of two broken to the left by the >= test).
  EXPECT_NEAR(xs[0], 99.5, 0.51);
  EXPECT_NEAR(xs[1], 149.5, 0.51);
  // A contrast of 3 is below a minimum of 3.5 (the noise is 0 here).
  EXPECT_TRUE(DetectFaintVerticalEdgeChains(img, 3, 3.5, 1.0, 0).empty());
  // Refused: 8-bit input, a half width under 1, an image narrower than the box.
  cv::Mat bytes;
  img.convertTo(bytes, CV_8U);
  EXPECT_TRUE(DetectFaintVerticalEdgeChains(bytes, 3, 2.0, 1.0, 0).empty());
  EXPECT_TRUE(DetectFaintVerticalEdgeChains(img, 0, 2.0, 1.0, 0).empty());
  EXPECT_TRUE(DetectFaintVerticalEdgeChains(img(cv::Rect(0, 0, 6, 30)).clone(), 3, 2.0, 1.0, 0).empty());
}

// The chain linker on its own, in detection-scale pixels.
TEST(VerticalEdgeChains, LinksRowsBySignAndFitAndBridgesShortGaps) {
  cv::Mat img(60, 200, CV_8UC1, cv::Scalar(50));
  img(cv::Rect(100, 10, 50, 40)).setTo(150);  // rising edge at 99.5, falling at 149.5, rows 10-49
  const std::vector<cv::Vec4f> chains = DetectVerticalEdgeChains(img, 4.0, 1.0, 0);
  ASSERT_EQ(chains.size(), 2u);
  for (const cv::Vec4f& c : chains) {
    EXPECT_FLOAT_EQ(c[1], 9.5f);
    EXPECT_FLOAT_EQ(c[3], 49.5f);
    EXPECT_NEAR(c[0], c[2], 1e-4);
  }
  std::vector<double> xs = {chains[0][0], chains[1][0]};
  std::sort(xs.begin(), xs.end());
  EXPECT_NEAR(xs[0], 99.5, 1e-4);
  EXPECT_NEAR(xs[1], 149.5, 1e-4);

  // A slanted edge, 0.3 px per row: one chain following the slope.
  cv::Mat slant(60, 200, CV_8UC1, cv::Scalar(40));
  for (int r = 0; r < 60; ++r) {
    const double edge = 80.0 + 0.3 * r;  // exact edge position in this row
    for (int u = 0; u < 200; ++u) {
      const double cover = std::clamp(u + 0.5 - edge, 0.0, 1.0);  // share of the pixel right of it
      slant.at<uint8_t>(r, u) = static_cast<uint8_t>(std::lround(40 + 160 * cover));
    }
  }
  const std::vector<cv::Vec4f> one = DetectVerticalEdgeChains(slant, 4.0, 1.0, 0);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0][0], 80.0 + 0.3 * -0.5, 0.15);
  EXPECT_NEAR(one[0][2], 80.0 + 0.3 * 59.5, 0.15);

  // Two missing rows: bridged with a gap of 2 rows allowed, split without.
  cv::Mat gap = img.clone();
  gap(cv::Rect(0, 25, 200, 2)).setTo(cv::Scalar(50));
  EXPECT_EQ(DetectVerticalEdgeChains(gap, 4.0, 1.0, 2).size(), 2u);
  EXPECT_EQ(DetectVerticalEdgeChains(gap, 4.0, 1.0, 1).size(), 4u);
  // Below the threshold: nothing.
  EXPECT_TRUE(DetectVerticalEdgeChains(img, 101.0, 1.0, 0).empty());
}

TEST(VerticalLineDetector, UniformImageHasNoLines) {
  VerticalLineDetector detector = MakeDetector();
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  EXPECT_TRUE(detector.Detect(blank, kLevelUp, CameraIntrinsics{}, {}).empty());
}

// A parallelogram whose left and right sides point along image direction
// `up` (unit, v < 0), bottom ends at v = 350, top ends at v = 100.
cv::Mat SlantedBoxImage(const Eigen::Vector2d& up, double x_left, double x_right) {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(60));
  const double t = 250.0 / -up.y();
  const Eigen::Vector2d shift = t * up;
  std::vector<cv::Point> poly = {
      cv::Point(static_cast<int>(std::lround(x_left)), 350),
      cv::Point(static_cast<int>(std::lround(x_right)), 350),
      cv::Point(static_cast<int>(std::lround(x_right + shift.x())), 100),
      cv::Point(static_cast<int>(std::lround(x_left + shift.x())), 100)};
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(180), cv::LINE_AA);
  return img;
}

TEST(VerticalLineDetector, SlantedEdgesNeedARolledCamera) {
  VerticalLineDetector detector = MakeDetector();
  const double roll = Deg(10);
  // Image direction of world up for a camera rolled so that it is 10° off.
  const Eigen::Vector3d rolled_up(std::sin(roll), -std::cos(roll), 0);
  const cv::Mat slanted = SlantedBoxImage(Eigen::Vector2d(std::sin(roll), -std::cos(roll)), 200, 400);
  EXPECT_TRUE(detector.Detect(slanted, kLevelUp, CameraIntrinsics{}, {}).empty());
  const std::vector<LineSegment> lines = detector.Detect(slanted, rolled_up, CameraIntrinsics{}, {});
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(lines[0].bottom.x(), 200, 2.0);
  EXPECT_NEAR(lines[1].bottom.x(), 400, 2.0);
  // And the upright box edges are rejected by the rolled camera.
  EXPECT_TRUE(detector.Detect(SlantedBoxImage(Eigen::Vector2d(0, -1), 200, 400), rolled_up,
                              CameraIntrinsics{}, {})
                  .empty());
}

TEST(VerticalLineDetector, PitchedCameraLinesThroughVanishingPoint) {
  // World up in the optical frame of a camera pitched 20° down, from the
  // project's mount convention.
  CameraMount mount;
  mount.pitch = Deg(20);
  const Eigen::Matrix3d world_from_camera = WorldFromCamera(Pose2{}, mount).rotation();
  const Eigen::Vector3d up = world_from_camera.transpose() * Eigen::Vector3d::UnitZ();
  ASSERT_NEAR(up.x(), 0, 1e-12);
  ASSERT_NEAR(up.y(), -std::cos(Deg(20)), 1e-12);
  ASSERT_NEAR(up.z(), -std::sin(Deg(20)), 1e-12);

  const CameraIntrinsics intrinsics;
  const Eigen::Vector3d vp_h = VerticalVanishingPoint(up, intrinsics);
  const Eigen::Vector2d vp = vp_h.head<2>() / vp_h.z();
  EXPECT_NEAR(vp.x(), intrinsics.cx, 1e-9);
  EXPECT_GT(vp.y(), 480);  // below the image

  // Quadrilaterals whose sides lie on lines through the vanishing point.
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(60));
  auto x_at = [&](double x_bottom, double v) {
    return vp.x() + (x_bottom - vp.x()) * (vp.y() - v) / (vp.y() - 350);
  };
  const std::vector<std::pair<double, double>> boxes = {{60, 160}, {440, 600}};
  for (const auto& [xl, xr] : boxes) {
    std::vector<cv::Point2f> corners = {{float(xl), 350.f}, {float(xr), 350.f},
                                        {float(x_at(xr, 100)), 100.f}, {float(x_at(xl, 100)), 100.f}};
    std::vector<cv::Point> poly;
    for (const auto& c : corners) poly.emplace_back(int(std::lround(c.x * 16)), int(std::lround(c.y * 16)));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(180), cv::LINE_AA, 4);
  }
  VerticalLineDetector detector = MakeDetector();
  const std::vector<LineSegment> pitched = detector.Detect(img, up, intrinsics, {});
  ASSERT_EQ(pitched.size(), 4u);
  const double expected[] = {60, 160, 440, 600};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(pitched[i].bottom.x(), x_at(expected[i], pitched[i].bottom.y()), 1.0);
    EXPECT_NEAR(pitched[i].top.x(), x_at(expected[i], pitched[i].top.y()), 1.0);
    EXPECT_LT(AngleToVanishingPointDeg(pitched[i], vp_h), 1.0);
  }
  // The same converging edges are too slanted for a level camera (the outer
  // ones lean by ~8°) ...
  EXPECT_LT(detector.Detect(img, kLevelUp, intrinsics, {}).size(), 4u);
  // ... and upright edges far from the centre column are not images of
  // vertical lines for the pitched camera.
  cv::Mat upright(480, 640, CV_8UC1, cv::Scalar(60));
  cv::rectangle(upright, cv::Rect(60, 100, 100, 250), cv::Scalar(180), cv::FILLED);
  EXPECT_TRUE(detector.Detect(upright, up, intrinsics, {}).empty());
}

TEST(AngleToVanishingPoint, FiniteAndInfinite) {
  LineSegment s;
  s.bottom = Eigen::Vector2d(100, 300);
  s.top = Eigen::Vector2d(100 + 100 * std::tan(Deg(10)), 200);
  // Level camera: the vanishing point is at infinity in direction (0, -1).
  EXPECT_NEAR(AngleToVanishingPointDeg(s, Eigen::Vector3d(0, -525, 0)), 10.0, 1e-9);
  // A finite point on the line's extension.
  const Eigen::Vector2d p = s.bottom + 5.0 * (s.bottom - s.top);
  EXPECT_NEAR(AngleToVanishingPointDeg(s, Eigen::Vector3d(p.x(), p.y(), 1.0) * 3.0), 0.0, 1e-6);
  // Degenerate: zero-length segment or midpoint at the vanishing point.
  LineSegment point;
  EXPECT_EQ(AngleToVanishingPointDeg(point, Eigen::Vector3d(0, -1, 0)), 90.0);
  EXPECT_EQ(AngleToVanishingPointDeg(s, Eigen::Vector3d(0.5 * (s.top.x() + s.bottom.x()), 250, 1)), 90.0);
}

LineSegment Seg(double xb, double yb, double xt, double yt) {
  LineSegment s;
  s.bottom = Eigen::Vector2d(xb, yb);
  s.top = Eigen::Vector2d(xt, yt);
  return s;
}

TEST(MergeCollinearSegments, GapAndOffsetLimits) {
  // Gap 10 (<= 12), offset 1 (<= 2.5): one line spanning both.
  auto merged = MergeCollinearSegments({Seg(100, 300, 100, 200), Seg(101, 190, 101, 100)}, 12, 2.5);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_NEAR(merged[0].bottom.y(), 300, 1e-9);
  EXPECT_NEAR(merged[0].top.y(), 100, 1e-9);
  EXPECT_NEAR(merged[0].bottom.x(), 100.0, 0.5);
  EXPECT_NEAR(merged[0].top.x(), 101.0, 0.5);
  // Gap 20: apart.
  EXPECT_EQ(MergeCollinearSegments({Seg(100, 300, 100, 200), Seg(100, 180, 100, 100)}, 12, 2.5).size(), 2u);
  // Offset 4: apart (two parallel edges).
  EXPECT_EQ(MergeCollinearSegments({Seg(100, 300, 100, 200), Seg(104, 190, 104, 100)}, 12, 2.5).size(), 2u);
  // Overlapping duplicates and a chain of three fragments: one line.
  EXPECT_EQ(MergeCollinearSegments({Seg(50, 300, 50, 200), Seg(50, 250, 50, 150)}, 12, 2.5).size(), 1u);
  EXPECT_EQ(MergeCollinearSegments(
                {Seg(50, 300, 50, 250), Seg(50, 100, 50, 60), Seg(50, 240, 50, 110)}, 12, 2.5)
                .size(),
            1u);
  EXPECT_TRUE(MergeCollinearSegments({}, 12, 2.5).empty());
}

TEST(VerticalLineDetector, MergesFragmentsAcrossASmallOcclusion) {
  // A box edge cut by a 6 px band of background: two fragments, one line.
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(60));
  cv::rectangle(img, cv::Rect(200, 80, 150, 280), cv::Scalar(180), cv::FILLED);  // edges 199.5, 349.5
  cv::rectangle(img, cv::Rect(190, 200, 20, 6), cv::Scalar(60), cv::FILLED);     // cuts the left edge
  VerticalLineOptions options;
  options.method = VerticalLineOptions::Method::kLsd;  // vedge bridges such gaps itself
  options.scale = 1.0;  // keep the gap resolved vertically
  options.vertical_scale = 1.0;
  VerticalLineDetector detector = MakeDetector(options);
  const std::vector<LineSegment> lines = detector.Detect(img, kLevelUp, CameraIntrinsics{}, {});
  const std::vector<LineSegment>& raw = detector.last_raw_segments();
  int raw_left = 0;
  for (const LineSegment& s : raw) {
    if (std::abs(s.bottom.x() - 199.5) < 1.5 && std::abs(s.top.x() - 199.5) < 1.5 && s.Length() > 50) {
      ++raw_left;
    }
  }
  EXPECT_GE(raw_left, 2) << "the test image should fragment the edge";
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(lines[0].bottom.x(), 199.5, 1.0);
  EXPECT_NEAR(lines[0].top.y(), 79.5, 2.0);
  EXPECT_NEAR(lines[0].bottom.y(), 359.5, 2.0);

  // A 40 px cut is a real gap: two fragments stay apart.
  cv::rectangle(img, cv::Rect(190, 200, 20, 40), cv::Scalar(60), cv::FILLED);
  int left = 0;
  for (const LineSegment& s : detector.Detect(img, kLevelUp, CameraIntrinsics{}, {})) {
    if (std::abs(s.bottom.x() - 199.5) < 1.5) ++left;
  }
  EXPECT_EQ(left, 2);
}

TEST(VerticalLineDetector, FloorTestKeepsLinesTouchingTheFloor) {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(60));
  cv::rectangle(img, cv::Rect(100, 100, 100, 250), cv::Scalar(180), cv::FILLED);  // bottom v 349.5
  cv::rectangle(img, cv::Rect(400, 60, 100, 180), cv::Scalar(140), cv::FILLED);   // bottom v 239.5
  cv::Mat floor(480, 640, CV_32FC1, cv::Scalar(0.0f));
  floor.rowRange(352, 480).setTo(1.0f);  // floor starts 2 rows below the first box
  VerticalLineDetector detector = MakeDetector();
  EXPECT_EQ(detector.Detect(img, kLevelUp, CameraIntrinsics{}, {}).size(), 4u);  // no floor test
  const std::vector<LineSegment> lines = detector.Detect(img, kLevelUp, CameraIntrinsics{}, floor);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(lines[0].bottom.x(), 99.5, 1.0);
  EXPECT_NEAR(lines[1].bottom.x(), 199.5, 1.0);
  // Floor everywhere below the second box as well: all four.
  floor.rowRange(242, 480).setTo(1.0f);
  EXPECT_EQ(detector.Detect(img, kLevelUp, CameraIntrinsics{}, floor).size(), 4u);
  // A floor further than floor_touch_px (12) below the bottom end: not touching.
  floor.setTo(0.0f);
  floor.rowRange(365, 480).setTo(1.0f);
  EXPECT_TRUE(detector.Detect(img, kLevelUp, CameraIntrinsics{}, floor).empty());
}

TEST(VerticalLineOptions, CheckMessages) {
  EXPECT_TRUE(VerticalLineOptions{}.Check().ok());
  auto message = [](auto mutate) {
    VerticalLineOptions o;
    mutate(o);
    const Status s = o.Check();
    return s.ok() ? std::string("ok") : s.error().message;
  };
  EXPECT_EQ(message([](auto& o) { o.max_angle_deg = 0; }),
            "vertical_lines.max_angle_deg: must be in (0, 45], got 0");
  EXPECT_EQ(message([](auto& o) { o.max_angle_deg = 50; }),
            "vertical_lines.max_angle_deg: must be in (0, 45], got 50");
  EXPECT_EQ(message([](auto& o) { o.min_length_px = -1; }),
            "vertical_lines.min_length_px: must be > 0, got -1");
  EXPECT_EQ(message([](auto& o) { o.min_fragment_px = 0; }),
            "vertical_lines.min_fragment_px: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.merge_gap_px = -2; }),
            "vertical_lines.merge_gap_px: must be >= 0, got -2");
  EXPECT_EQ(message([](auto& o) { o.merge_offset_px = -0.5; }),
            "vertical_lines.merge_offset_px: must be >= 0, got -0.5");
  EXPECT_EQ(message([](auto& o) { o.floor_touch_px = 0; }),
            "vertical_lines.floor_touch_px: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.floor_window_half_width_px = -1; }),
            "vertical_lines.floor_window_half_width_px: must be >= 0, got -1");
  EXPECT_EQ(message([](auto& o) { o.floor_min_prob = 1.5; }),
            "vertical_lines.floor_min_prob: must be in [0, 1], got 1.5");
  EXPECT_EQ(message([](auto& o) { o.scale = 0; }), "vertical_lines.scale: must be in (0, 1], got 0");
  EXPECT_EQ(message([](auto& o) { o.scale = 2; }), "vertical_lines.scale: must be in (0, 1], got 2");
  EXPECT_EQ(message([](auto& o) { o.vertical_scale = 1.25; }),
            "vertical_lines.vertical_scale: must be in (0, 1], got 1.25");
  EXPECT_EQ(message([](auto& o) { o.scale = std::nan(""); }),
            "vertical_lines.scale: must be in (0, 1], got nan");
  EXPECT_EQ(message([](auto& o) { o.vedge_min_gradient = 0; }),
            "vertical_lines.vedge_min_gradient: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.vedge_link_px = -1; }),
            "vertical_lines.vedge_link_px: must be > 0, got -1");
  EXPECT_EQ(message([](auto& o) { o.vedge_faint_rows = -1; }),
            "vertical_lines.vedge_faint_rows: must be >= 0, got -1");
  EXPECT_EQ(message([](auto& o) { o.vedge_faint_half_width = 0; }),
            "vertical_lines.vedge_faint_half_width: must be >= 1, got 0");
  EXPECT_EQ(message([](auto& o) { o.vedge_faint_link_px = 0; }),
            "vertical_lines.vedge_faint_link_px: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.vedge_faint_min_gradient = 0; }),
            "vertical_lines.vedge_faint_min_gradient: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.method = static_cast<VerticalLineOptions::Method>(7); }),
            "vertical_lines.method: unknown value 7");

  VerticalLineOptions bad;
  bad.min_length_px = 0;
  auto created = VerticalLineDetector::Create(bad);
  ASSERT_FALSE(created.ok());
  EXPECT_EQ(created.error().message, "vertical_lines.min_length_px: must be > 0, got 0");
}

TEST(VerticalLineOptions, ParseMethod) {
  EXPECT_EQ(*ParseVerticalLineMethod("lsd"), VerticalLineOptions::Method::kLsd);
  EXPECT_EQ(*ParseVerticalLineMethod("fld"), VerticalLineOptions::Method::kFld);
  EXPECT_EQ(*ParseVerticalLineMethod("edlines"), VerticalLineOptions::Method::kEdLines);
  auto bad = ParseVerticalLineMethod("LSD");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(*ParseVerticalLineMethod("vedge"), VerticalLineOptions::Method::kVedge);
  EXPECT_STREQ(VerticalLineMethodName(VerticalLineOptions::Method::kVedge), "vedge");
  EXPECT_EQ(bad.error().message, "unknown line detector 'LSD'; expected one of: lsd, fld, edlines, vedge");
}

TEST(VerticalLineDetector, InputTypes) {
  VerticalLineDetector detector = MakeDetector();
  const CameraIntrinsics intrinsics;
  const cv::Mat gray = BoxesImage();
  // Colour images are converted to grey: the same lines.
  cv::Mat bgr, bgra;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(gray, bgra, cv::COLOR_GRAY2BGRA);
  EXPECT_TRUE(detector.CheckInput(bgr, kLevelUp, intrinsics, {}).ok());
  EXPECT_EQ(detector.Detect(bgr, kLevelUp, intrinsics, {}).size(), kBoxLines.size());
  EXPECT_EQ(detector.Detect(bgra, kLevelUp, intrinsics, {}).size(), kBoxLines.size());

  auto message = [&](const cv::Mat& image, const Eigen::Vector3d& up, const cv::Mat& floor) {
    const Status s = detector.CheckInput(image, up, intrinsics, floor);
    return s.ok() ? std::string("ok") : s.error().message;
  };
  cv::Mat as_float;
  gray.convertTo(as_float, CV_32F);
  EXPECT_EQ(message(as_float, kLevelUp, {}),
            "image must be 8-bit with 1, 3 or 4 channels, got OpenCV type CV_32FC1");
  EXPECT_EQ(message(cv::Mat(), kLevelUp, {}), "image is empty");
  EXPECT_EQ(message(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), kLevelUp, {}),
            "image is 320x240 but the intrinsics say 640x480");
  EXPECT_EQ(message(gray, kLevelUp, cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))),
            "floor_prob must be CV_32FC1, got CV_8UC1");
  EXPECT_EQ(message(gray, kLevelUp, cv::Mat(10, 10, CV_32FC1, cv::Scalar(0))),
            "floor_prob is 10x10 but the image is 640x480");
  EXPECT_EQ(message(gray, Eigen::Vector3d::Zero(), {}),
            "vertical_in_camera must be a finite non-zero vector");
  // Detect() on bad input warns and returns nothing (never a crash).
  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(detector.Detect(as_float, kLevelUp, intrinsics, {}).empty());
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "warning: vertical lines: image must be 8-bit with 1, 3 or 4 channels, got OpenCV "
            "type CV_32FC1; no lines\n");
}

// Prints timings; asserts nothing about time (DESIGN §7).
TEST(VerticalLineDetector, PrintTimings) {
  cv::Mat img = BoxesImage();
  // Some clutter: a tiled floor and a few more edges, like a rendered corridor.
  for (int v = 380; v < 480; v += 25) cv::line(img, {0, v}, {639, v}, cv::Scalar(40), 2);
  for (int u = -400; u < 1000; u += 120) cv::line(img, {320, 300}, {u, 479}, cv::Scalar(40), 2);
  const int saved_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  struct Config {
    const char* name;
    VerticalLineOptions::Method method;
    double scale, vertical_scale;
  };
  const Config configs[] = {{"lsd 1.0x1.0", VerticalLineOptions::Method::kLsd, 1.0, 1.0},
                            {"lsd 0.5x0.5", VerticalLineOptions::Method::kLsd, 0.5, 1.0},
                            {"lsd 0.5x0.25 (default)", VerticalLineOptions::Method::kLsd, 0.5, 0.5},
                            {"fld 1.0x1.0", VerticalLineOptions::Method::kFld, 1.0, 1.0},
                            {"edlines 1.0x1.0", VerticalLineOptions::Method::kEdLines, 1.0, 1.0},
                            {"vedge 1.0x0.25", VerticalLineOptions::Method::kVedge, 1.0, 0.25}};
  for (const Config& c : configs) {
    VerticalLineOptions options;
    options.method = c.method;
    options.scale = c.scale;
    options.vertical_scale = c.vertical_scale;
    VerticalLineDetector detector = MakeDetector(options);
    size_t count = detector.Detect(img, kLevelUp, CameraIntrinsics{}, {}).size();
    const int reps = 20;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < reps; ++i) count = detector.Detect(img, kLevelUp, CameraIntrinsics{}, {}).size();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / reps;
    std::printf("[ timing ] vertical lines %-24s 640x480: %.2f ms/frame, %zu lines\n", c.name, ms, count);
  }
  cv::setNumThreads(saved_threads);
}

}  // namespace
}  // namespace monofrontier::detector
