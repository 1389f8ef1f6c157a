#include "harness/method_runner.h"

#include <gtest/gtest.h>

namespace monofrontier::harness {
namespace {

// A fronto-parallel plane 2 m ahead; the camera moves 0.1 m forward along
// its optical axis: a pixel moves radially, u' = c + (u - c) * 2 / 1.9.
TEST(ExactFlow, ForwardMotionOverAPlaneIsRadial) {
  CameraIntrinsics k;  // 640 x 480, f 525
  cv::Mat depth(k.height, k.width, CV_32FC1, cv::Scalar(2.0f));
  depth.at<float>(5, 7) = 0.0f;  // no return: at infinity
  Eigen::Isometry3d cur = Eigen::Isometry3d::Identity();
  cur.translation() = Eigen::Vector3d(0, 0, 0.1);
  const cv::Mat flow = ExactFlow(depth, Eigen::Isometry3d::Identity(), cur, k);
  ASSERT_EQ(flow.type(), CV_32FC2);
  for (const cv::Point p : {cv::Point(0, 0), cv::Point(600, 400), cv::Point(320, 240)}) {
    const cv::Vec2f f = flow.at<cv::Vec2f>(p);
    EXPECT_NEAR(f[0], (p.x - k.cx) * (2.0 / 1.9 - 1.0), 1e-4) << p;
    EXPECT_NEAR(f[1], (p.y - k.cy) * (2.0 / 1.9 - 1.0), 1e-4) << p;
  }
  // A point at infinity does not move under translation.
  EXPECT_NEAR(flow.at<cv::Vec2f>(5, 7)[0], 0.0f, 1e-6);
  EXPECT_NEAR(flow.at<cv::Vec2f>(5, 7)[1], 0.0f, 1e-6);
}

// Degenerate: a pure rotation about the optical axis moves every pixel the
// same whatever its depth; moving behind the plane gives NaN.
TEST(ExactFlow, RotationIsDepthFreeAndPointsBehindAreNaN) {
  CameraIntrinsics k;
  cv::Mat depth(k.height, k.width, CV_32FC1, cv::Scalar(1.0f));
  depth.at<float>(100, 100) = 7.0f;
  Eigen::Isometry3d cur = Eigen::Isometry3d::Identity();
  cur.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const cv::Mat flow = ExactFlow(depth, Eigen::Isometry3d::Identity(), cur, k);
  EXPECT_NEAR(flow.at<cv::Vec2f>(100, 100)[0], flow.at<cv::Vec2f>(100, 101)[0], 0.05);
  Eigen::Isometry3d behind = Eigen::Isometry3d::Identity();
  behind.translation() = Eigen::Vector3d(0, 0, 1.5);
  const cv::Mat past = ExactFlow(depth, Eigen::Isometry3d::Identity(), behind, k);
  EXPECT_TRUE(std::isnan(past.at<cv::Vec2f>(240, 320)[0]));
  EXPECT_FALSE(std::isnan(past.at<cv::Vec2f>(100, 100)[0]));  // the 7 m pixel
}

}  // namespace
}  // namespace monofrontier::harness
