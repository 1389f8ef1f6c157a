#include "detector/flow.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/test_scenes.h"

namespace monofrontier::detector {
namespace {

using testing::MedianFlow;

// Smooth random texture (blurred noise), 8-bit, larger than a frame.
cv::Mat Texture(int width = 800, int height = 600) {
  cv::Mat noise(height, width, CV_32FC1);
  cv::RNG rng(20141214u);  // the same texture whichever tests ran before
  rng.fill(noise, cv::RNG::NORMAL, 0, 1);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::Mat out;
  noise.convertTo(out, CV_8UC1, 40.0 / 0.2, 128);  // blurred std ~0.2 -> ~40 grey levels
  return out;
}

// The texture moved by `shift` (content at x goes to x + shift), 640×480.
cv::Mat Shifted(const cv::Mat& texture, const cv::Point2d& shift) {
  const cv::Matx23d m(1, 0, shift.x - 80, 0, 1, shift.y - 60);
  cv::Mat out;
  cv::warpAffine(texture, out, m, cv::Size(640, 480), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

FlowEstimator MakeEstimator(FlowOptions::Method method) {
  FlowOptions options;
  options.method = method;
  auto estimator = FlowEstimator::Create(options);
  EXPECT_TRUE(estimator.ok()) << estimator.error().message;
  return std::move(estimator).value();
}

// Median flow of a translated texture equals the translation within 0.2 px.
void ExpectTranslationRecovered(FlowOptions::Method method, const cv::Rect& roi,
                                bool dis_half_resolution = true) {
  const cv::Mat texture = Texture();
  FlowOptions options;
  options.method = method;
  options.dis_half_resolution = dis_half_resolution;
  FlowEstimator estimator = std::move(FlowEstimator::Create(options)).value();
  const cv::Point2d shifts[] = {{1.0, 0.0}, {2.5, -0.7}, {-3.3, 1.2}, {0.4, 0.3}};
  const cv::Mat prev = Shifted(texture, {0, 0});
  for (const cv::Point2d& s : shifts) {
    SCOPED_TRACE(::testing::Message() << "shift " << s);
    cv::Mat flow;
    const Status status = estimator.Compute(prev, Shifted(texture, s), roi, &flow);
    ASSERT_TRUE(status.ok()) << status.error().message;
    ASSERT_EQ(flow.type(), CV_32FC2);
    ASSERT_EQ(flow.size(), roi.size());
    const cv::Point2d median = MedianFlow(flow);
    EXPECT_NEAR(median.x, s.x, 0.2);
    EXPECT_NEAR(median.y, s.y, 0.2);
  }
}

TEST(FlowEstimator, DisRecoversTranslation) {
  ExpectTranslationRecovered(FlowOptions::Method::kDis, cv::Rect(200, 100, 49, 233));
}

TEST(FlowEstimator, DisFullResolutionRecoversTranslation) {
  ExpectTranslationRecovered(FlowOptions::Method::kDis, cv::Rect(200, 100, 49, 233), false);
}

TEST(FlowEstimator, FarnebackRecoversTranslation) {
  ExpectTranslationRecovered(FlowOptions::Method::kFarneback, cv::Rect(200, 100, 49, 233));
}

// The accurate methods are slow (~100 ms for a line patch): tiny roi.
TEST(FlowEstimator, DeepFlowRecoversTranslationTinyRoi) {
  ExpectTranslationRecovered(FlowOptions::Method::kDeepFlow, cv::Rect(300, 200, 40, 40));
}

TEST(FlowEstimator, DualTvl1RecoversTranslationTinyRoi) {
  ExpectTranslationRecovered(FlowOptions::Method::kDualTvl1, cv::Rect(300, 200, 24, 24));
}

TEST(FlowEstimator, RoiAtTheBordersAndChangingSizes) {
  const cv::Mat texture = Texture();
  FlowEstimator estimator = MakeEstimator(FlowOptions::Method::kDis);
  const cv::Mat prev = Shifted(texture, {0, 0});
  const cv::Mat next = Shifted(texture, {1.5, 0.5});
  // Corners, full image, one pixel, and a sequence of changing sizes (OpenCV
  // 4.6's DIS crashes on size changes when an instance is reused).
  const cv::Rect rois[] = {{0, 0, 49, 200},   {591, 280, 49, 200}, {0, 0, 640, 480},
                           {320, 240, 1, 1},  {100, 100, 49, 233}, {100, 100, 49, 233},
                           {100, 100, 49, 233}, {0, 0, 640, 480},  {630, 470, 10, 10}};
  for (const cv::Rect& roi : rois) {
    SCOPED_TRACE(::testing::Message() << "roi " << roi);
    cv::Mat flow;
    const Status status = estimator.Compute(prev, next, roi, &flow);
    ASSERT_TRUE(status.ok()) << status.error().message;
    EXPECT_EQ(flow.size(), roi.size());
    if (roi.area() > 1000) {
      const cv::Point2d median = MedianFlow(flow);
      EXPECT_NEAR(median.x, 1.5, 0.2);
      EXPECT_NEAR(median.y, 0.5, 0.2);
    }
  }
}

TEST(FlowEstimator, InputErrors) {
  FlowEstimator estimator = MakeEstimator(FlowOptions::Method::kDis);
  const cv::Mat a(480, 640, CV_8UC1, cv::Scalar(0));
  cv::Mat flow;
  auto message = [&](const cv::Mat& p, const cv::Mat& c, const cv::Rect& roi, cv::Mat* out) {
    const Status s = estimator.Compute(p, c, roi, out);
    return s.ok() ? std::string("ok") : s.error().message;
  };
  EXPECT_EQ(message(a, a, cv::Rect(0, 0, 10, 10), &flow), "ok");
  EXPECT_EQ(message(a, a, cv::Rect(0, 0, 10, 10), nullptr), "flow: output pointer is null");
  EXPECT_EQ(message(cv::Mat(), a, cv::Rect(0, 0, 10, 10), &flow), "flow: an input image is empty");
  EXPECT_EQ(message(a, cv::Mat(480, 640, CV_8UC3), cv::Rect(0, 0, 10, 10), &flow),
            "flow: images must be CV_8UC1, got CV_8UC1 and CV_8UC3");
  EXPECT_EQ(message(a, cv::Mat(240, 320, CV_8UC1), cv::Rect(0, 0, 10, 10), &flow),
            "flow: image sizes differ: 640x480 and 320x240");
  EXPECT_EQ(message(a, a, cv::Rect(600, 0, 50, 10), &flow),
            "flow: roi (x 600, y 0, 50x10) is empty or not inside the 640x480 image");
  EXPECT_EQ(message(a, a, cv::Rect(10, 10, 0, 5), &flow),
            "flow: roi (x 10, y 10, 0x5) is empty or not inside the 640x480 image");
  const cv::Mat tiny(8, 8, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(message(tiny, tiny, cv::Rect(0, 0, 8, 8), &flow),
            "flow: image 8x8 is too small (needs a side >= 16)");
}

TEST(FlowOptions, CheckMessages) {
  EXPECT_TRUE(FlowOptions{}.Check().ok());
  FlowOptions o;
  o.dis_preset = 3;
  EXPECT_EQ(o.Check().error().message,
            "flow.dis_preset: must be 0 (ultrafast), 1 (fast) or 2 (medium), got 3");
  o = FlowOptions{};
  o.margin_px = -1;
  EXPECT_EQ(o.Check().error().message, "flow.margin_px: must be >= 0, got -1");
  o = FlowOptions{};
  o.dis_refinement_iterations = -2;
  EXPECT_EQ(o.Check().error().message,
            "flow.dis_refinement_iterations: must be >= -1 (-1: the preset's), got -2");
  o = FlowOptions{};
  o.dis_finest_scale = 5;
  EXPECT_EQ(o.Check().error().message,
            "flow.dis_finest_scale: must be within -1..4 (-1: the preset's), got 5");
  o = FlowOptions{};
  o.method = static_cast<FlowOptions::Method>(9);
  EXPECT_EQ(o.Check().error().message, "flow.method: unknown value 9");
  auto created = FlowEstimator::Create(o);
  ASSERT_FALSE(created.ok());
  EXPECT_EQ(created.error().message, "flow.method: unknown value 9");
}

// An occluding edge: a textured foreground left of x = 123 moves 3 px right,
// the textured background right of it stays. At the default finest scale
// (0: 8-px patches at full resolution) the flow 10-22 px beside the edge is
// each side's own motion: what the parallax strips read (DESIGN §2.5).
TEST(FlowEstimator, DefaultKeepsTheTwoSidesOfAnOccludingEdgeApart) {
  cv::Mat prev(200, 240, CV_8UC1), next;
  cv::RNG rng(7);
  cv::Mat noise(50, 60, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::resize(noise, prev, prev.size(), 0, 0, cv::INTER_CUBIC);
  next = prev.clone();
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 3, 0, 1, 0);
  cv::Mat moved;
  cv::warpAffine(prev, moved, m, prev.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  moved(cv::Rect(0, 0, 123, 200)).copyTo(next(cv::Rect(0, 0, 123, 200)));
  auto flow = FlowEstimator::Create(FlowOptions{});
  ASSERT_TRUE(flow.ok());
  EXPECT_EQ(flow->options().dis_finest_scale, 0);
  cv::Mat f;
  const cv::Rect roi(60, 40, 120, 120);
  ASSERT_TRUE(flow->Compute(prev, next, roi, &f).ok());
  const auto strip_median_x = [&](int x0, int x1) {
    std::vector<float> xs;
    for (int y = 10; y < f.rows - 10; ++y) {
      for (int x = x0 - roi.x; x < x1 - roi.x; ++x) xs.push_back(f.at<cv::Vec2f>(y, x)[0]);
    }
    std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
    return xs[xs.size() / 2];
  };
  EXPECT_NEAR(strip_median_x(98, 110), 3.0, 0.3);   // foreground, 13-25 px left
  EXPECT_NEAR(strip_median_x(133, 145), 0.0, 0.3);  // background, 10-22 px right
}

TEST(FlowOptions, ParseMethod) {
  EXPECT_EQ(*ParseFlowMethod("dis"), FlowOptions::Method::kDis);
  EXPECT_EQ(*ParseFlowMethod("deepflow"), FlowOptions::Method::kDeepFlow);
  EXPECT_EQ(*ParseFlowMethod("dualtvl1"), FlowOptions::Method::kDualTvl1);
  EXPECT_EQ(*ParseFlowMethod("farneback"), FlowOptions::Method::kFarneback);
  for (auto m : {FlowOptions::Method::kDis, FlowOptions::Method::kDeepFlow,
                 FlowOptions::Method::kDualTvl1, FlowOptions::Method::kFarneback}) {
    EXPECT_EQ(*ParseFlowMethod(FlowMethodName(m)), m);
  }
  for (const char* bad : {"DIS", "ldof", ""}) {
    auto parsed = ParseFlowMethod(bad);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.error().message, std::string("unknown flow method '") + bad +
                                          "'; expected one of: dis, deepflow, dualtvl1, farneback");
  }
}

// Prints timings; asserts nothing about time (DESIGN §7).
TEST(FlowEstimator, PrintTimings) {
  const cv::Mat texture = Texture();
  const cv::Mat prev = Shifted(texture, {0, 0});
  const cv::Mat next = Shifted(texture, {1.7, 0.3});
  const int saved_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  // A patch around a 200 px line: 49×233 (+16 px margin each side inside).
  const cv::Rect patch(300, 120, 49, 233);
  struct Config {
    const char* name;
    FlowOptions::Method method;
    int preset;
    int reps;
    cv::Rect roi;
  };
  const Config configs[] = {{"dis ultrafast half-res (default)", FlowOptions::Method::kDis, 0, 200, patch},
                            {"dis ultrafast full-res", FlowOptions::Method::kDis, -1, 200, patch},
                            {"dis fast", FlowOptions::Method::kDis, 1, 100, patch},
                            {"dis medium", FlowOptions::Method::kDis, 2, 20, patch},
                            {"dis default, full frame", FlowOptions::Method::kDis, 0, 10,
                             cv::Rect(0, 0, 640, 480)},
                            {"farneback", FlowOptions::Method::kFarneback, 0, 5, patch},
                            {"deepflow", FlowOptions::Method::kDeepFlow, 0, 1, patch},
                            {"dualtvl1", FlowOptions::Method::kDualTvl1, 0, 1, patch}};
  for (const Config& c : configs) {
    FlowOptions options;
    options.method = c.method;
    options.dis_preset = std::max(0, c.preset);
    options.dis_half_resolution = c.preset == 0;
    FlowEstimator estimator = std::move(FlowEstimator::Create(options)).value();
    cv::Mat flow;
    ASSERT_TRUE(estimator.Compute(prev, next, c.roi, &flow).ok());
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < c.reps; ++i) ASSERT_TRUE(estimator.Compute(prev, next, c.roi, &flow).ok());
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / c.reps;
    const cv::Point2d median = MedianFlow(flow);
    std::printf("[ timing ] flow %-33s %dx%d: %.3f ms, median (%.3f, %.3f) for (1.7, 0.3)\n", c.name,
                c.roi.width, c.roi.height, ms, median.x, median.y);
  }
  cv::setNumThreads(saved_threads);
}

}  // namespace
}  // namespace monofrontier::detector

namespace monofrontier::detector {
namespace {

TEST(FlowEstimator, ExternalFlowIsCroppedInsteadOfEstimated) {
  auto flow = FlowEstimator::Create(FlowOptions{});
  ASSERT_TRUE(flow.ok());
  cv::Mat full(480, 640, CV_32FC2);
  for (int y = 0; y < full.rows; ++y) {
    for (int x = 0; x < full.cols; ++x) full.at<cv::Vec2f>(y, x) = cv::Vec2f(x * 0.01f, y * 0.02f);
  }
  ASSERT_TRUE(flow->SetExternalFlow(full).ok());
  const cv::Mat a(480, 640, CV_8UC1, cv::Scalar(0)), b = a.clone();
  cv::Mat out;
  ASSERT_TRUE(flow->Compute(a, b, cv::Rect(100, 50, 20, 30), &out).ok());
  ASSERT_EQ(out.size(), cv::Size(20, 30));
  EXPECT_FLOAT_EQ(out.at<cv::Vec2f>(0, 0)[0], 1.0f);
  EXPECT_FLOAT_EQ(out.at<cv::Vec2f>(29, 19)[1], 79 * 0.02f);
  // Wrong type, then wrong size for the images.
  EXPECT_EQ(flow->SetExternalFlow(cv::Mat(4, 4, CV_8UC1)).error().message,
            "flow: an external flow must be CV_32FC2, got CV_8UC1");
  ASSERT_TRUE(flow->SetExternalFlow(cv::Mat(10, 10, CV_32FC2)).ok());
  EXPECT_EQ(flow->Compute(a, b, cv::Rect(0, 0, 5, 5), &out).error().message,
            "flow: the external flow is 10x10, the images 640x480");
  // Cleared: estimated again (a blank pair has zero flow).
  ASSERT_TRUE(flow->SetExternalFlow(cv::Mat()).ok());
  ASSERT_TRUE(flow->Compute(a, b, cv::Rect(100, 50, 20, 30), &out).ok());
  EXPECT_NEAR(out.at<cv::Vec2f>(10, 10)[0], 0.0f, 1e-3);
}

}  // namespace
}  // namespace monofrontier::detector
