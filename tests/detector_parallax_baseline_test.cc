// The parallax over a baseline of frames in the detector facade
// (ObservationOptions::parallax_baseline_frames): the detector keeps the last
// k grey images and poses and gives the parallax a flow of its own from the
// frame k back, which an evaluation can replace (SetExternalBaselineFlow).
// Synthetic frames: one dark vertical bar standing on the floor; the robot
// slides 1 cm to its left per frame (pure translation, so a point at
// infinity does not move, f_inf = 0).

#include <cmath>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "detector/crf_model.h"
#include "detector/detector.h"

namespace monofrontier::detector {
namespace {

cv::Mat Frame(bool textured = false) {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(200, 200, 200));
  image.rowRange(240, 480).setTo(cv::Scalar(120, 130, 140));
  if (textured) {
    // A wall of blurred noise (grey 150-250) above the floor.
    cv::Mat noise(240, 640, CV_8UC1);
    cv::RNG rng(3);
    rng.fill(noise, cv::RNG::UNIFORM, 150, 250);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
    cv::Mat wall;
    cv::cvtColor(noise, wall, cv::COLOR_GRAY2BGR);
    wall.copyTo(image.rowRange(0, 240));
  }
  image(cv::Rect(300, 60, 40, 271)).setTo(cv::Scalar(40, 40, 40));
  return image;
}

// The largest |parallax| reported at each frame (NaN when none is defined);
// `external_flow(frame)` is the baseline flow given before that frame.
// With `sweep` (ObservationOptions::parallax_sweep) no flow is given and the
// frames are textured.
std::vector<double> Play(int baseline, int stride, const std::function<cv::Mat(int)>& external_flow,
                         bool sweep = false) {
  DetectorOptions options;
  options.observations.parallax_baseline_frames = baseline;
  options.observations.parallax_baseline_stride = stride;
  options.observations.parallax_sweep = sweep;  // the flow reading unless sweeping
  const CameraMount mount;
  auto detector = Detector::Create(options, DefaultUntrainedModel(), CameraIntrinsics{}, mount);
  EXPECT_TRUE(detector.ok()) << detector.error().message;
  std::vector<double> out;
  for (int k = 0; k < 8; ++k) {
    if (!sweep) {
      EXPECT_TRUE((*detector)->SetExternalBaselineFlow(external_flow(k)).ok());
    }
    const Eigen::Isometry3d pose = WorldFromCamera(Pose2{0.0, 0.01 * k, 0.0}, mount);
    auto result = (*detector)->Process(Frame(sweep), pose, k / 15.0);
    EXPECT_TRUE(result.ok()) << result.error().message;
    if (!result.ok()) break;
    double best = NAN;
    for (const TrackState& t : result->tracks) {
      if (std::isfinite(t.observation.parallax) &&
          !(std::abs(t.observation.parallax) <= std::abs(best))) {
        best = t.observation.parallax;
      }
    }
    out.push_back(best);
  }
  return out;
}

TEST(DetectorParallaxBaseline, MeasuredFromTheFrameKBackWithItsOwnFlow) {
  // Zero flow everywhere: both sides stand still like a background at
  // infinity, so α = (0 − f_e)·(0 − f_e)/|f_e|² = 1 once a track has k
  // frames of history, and undefined before.
  const cv::Mat zero(480, 640, CV_32FC2, cv::Scalar(0, 0));
  const std::vector<double> p = Play(3, 1, [&zero](int) { return zero; });
  ASSERT_EQ(p.size(), 8u);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isnan(p[k])) << "frame " << k << ": " << p[k];
  for (int k = 3; k < 8; ++k) EXPECT_NEAR(p[k], 1.0, 1e-6) << "frame " << k;
}

TEST(DetectorParallaxBaseline, AStrideSkipsTheFramesBetween) {
  // The flow given at frame 4 alone says the sides moved 5 px right, part
  // of the way with the edge (f_e is about +9 px over 3 cm at 1.7 m): read
  // at every frame it pulls the summed α well below 1; with a stride of 2
  // the track (born at frame 0, measured at frames 3, 5, 7) never reads it.
  const cv::Mat zero(480, 640, CV_32FC2, cv::Scalar(0, 0));
  const cv::Mat moved(480, 640, CV_32FC2, cv::Scalar(5, 0));
  const auto flow = [&](int frame) { return frame == 4 ? moved : zero; };
  const std::vector<double> every = Play(3, 1, flow);
  const std::vector<double> strided = Play(3, 2, flow);
  ASSERT_EQ(every.size(), 8u);
  ASSERT_EQ(strided.size(), 8u);
  EXPECT_LT(every[4], 0.9);
  for (int k = 3; k < 8; ++k) EXPECT_NEAR(strided[k], 1.0, 1e-6) << "frame " << k;
  EXPECT_TRUE(std::isnan(strided[2]));
}

TEST(DetectorParallaxBaseline, TheSweepMatchesTheFrameKBackWithoutFlow) {
  // The same frame at every pose: the textured wall beside the bar stands
  // still like a background at infinity, α = 1 from the k-th frame on (the
  // sweep matches the images the detector kept, smoothed or not).
  const std::vector<double> p = Play(3, 1, [](int) { return cv::Mat(); }, true);
  ASSERT_EQ(p.size(), 8u);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isnan(p[k])) << "frame " << k << ": " << p[k];
  for (int k = 3; k < 8; ++k) EXPECT_NEAR(p[k], 1.0, 0.02) << "frame " << k;
}

TEST(DetectorParallaxBaseline, AnExternalBaselineFlowNeedsTheFlowParallax) {
  DetectorOptions options;
  options.observations.parallax_sweep = true;
  auto detector = Detector::Create(options, DefaultUntrainedModel(), CameraIntrinsics{}, CameraMount{});
  ASSERT_TRUE(detector.ok());
  const Status s = (*detector)->SetExternalBaselineFlow(cv::Mat(480, 640, CV_32FC2));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "detector: an external baseline flow is not read with observations.parallax_sweep "
            "(the sweep matches the images; set it false)");
}

TEST(DetectorParallaxBaseline, AnExternalBaselineFlowNeedsABaseline) {
  DetectorOptions options;
  options.observations.parallax_baseline_frames = 1;
  auto detector = Detector::Create(options, DefaultUntrainedModel(), CameraIntrinsics{}, CameraMount{});
  ASSERT_TRUE(detector.ok());
  const Status s = (*detector)->SetExternalBaselineFlow(cv::Mat(480, 640, CV_32FC2));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "detector: an external baseline flow needs observations.parallax_baseline_frames > 1");
}

}  // namespace
}  // namespace monofrontier::detector
