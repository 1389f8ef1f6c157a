#include "core/camera.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace monofrontier {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kDeg = M_PI / 180.0;

// A strongly distorting but still invertible (over the image) lens, every
// coefficient non-zero.
Distortion TestDistortion() {
  Distortion d;
  d.k1 = -0.28;
  d.k2 = 0.07;
  d.p1 = 1.2e-3;
  d.p2 = -6.0e-4;
  d.k3 = 0.02;
  return d;
}

// Pixels of `camera` projected by OpenCV (calib3d), camera at the origin.
std::vector<cv::Point2d> OpenCvProject(const CameraIntrinsics& camera,
                                       const std::vector<cv::Point3d>& points) {
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::vector<double> dist = {camera.distortion.k1, camera.distortion.k2,
                                    camera.distortion.p1, camera.distortion.p2,
                                    camera.distortion.k3};
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, dist, pixels);
  return pixels;
}

// A grid of 3-D points whose undistorted projections cover the whole image
// (and a margin around it), at two depths.
std::vector<cv::Point3d> ImageGridPoints(const CameraIntrinsics& camera) {
  std::vector<cv::Point3d> points;
  for (double z : {1.0, 2.5}) {
    for (int v = -20; v <= camera.height + 20; v += 25) {
      for (int u = -20; u <= camera.width + 20; u += 25) {
        const double x = (u - camera.cx) / camera.fx, y = (v - camera.cy) / camera.fy;
        points.emplace_back(x * z, y * z, z);
      }
    }
  }
  return points;
}

// ---------------------------------------------------------------- Distortion

TEST(Distortion, DistortMatchesOpenCvProjectPoints) {
  CameraIntrinsics camera;
  camera.distortion = TestDistortion();
  const std::vector<cv::Point3d> points = ImageGridPoints(camera);
  const std::vector<cv::Point2d> expected = OpenCvProject(camera, points);
  ASSERT_EQ(expected.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Vector2d got = camera.Project(Vector3d(points[i].x, points[i].y, points[i].z));
    // 1e-9 px: both evaluate the same polynomial in double, only the order of
    // the floating-point operations differs.
    EXPECT_NEAR(got.x(), expected[i].x, 1e-9) << "point " << i;
    EXPECT_NEAR(got.y(), expected[i].y, 1e-9) << "point " << i;
  }
}

TEST(Distortion, ZeroDistortionMatchesOpenCvPinhole) {
  CameraIntrinsics camera;  // no distortion
  const std::vector<cv::Point3d> points = ImageGridPoints(camera);
  const std::vector<cv::Point2d> expected = OpenCvProject(camera, points);
  for (size_t i = 0; i < points.size(); ++i) {
    const Vector2d n(points[i].x / points[i].z, points[i].y / points[i].z);
    // Zero model: Distort is the identity, bit for bit.
    EXPECT_EQ(camera.distortion.Distort(n), n);
    const Vector2d got = camera.Project(Vector3d(points[i].x, points[i].y, points[i].z));
    EXPECT_NEAR(got.x(), expected[i].x, 1e-9) << "point " << i;  // px
    EXPECT_NEAR(got.y(), expected[i].y, 1e-9) << "point " << i;  // px
  }
}

TEST(Distortion, UndistortInvertsDistortOverTheImage) {
  const CameraIntrinsics camera;
  const Distortion d = TestDistortion();
  int count = 0;
  for (int v = 0; v < camera.height; v += 8) {
    for (int u = 0; u < camera.width; u += 8) {
      const Vector2d p((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy);
      Vector2d back;
      ASSERT_TRUE(d.Undistort(d.Distort(p), &back)) << "pixel " << u << "," << v;
      // 1e-10 in normalised coordinates (5e-8 px): Newton stops at a
      // residual < 1e-12 and the Jacobian is well conditioned here.
      EXPECT_NEAR(back.x(), p.x(), 1e-10) << "pixel " << u << "," << v;
      EXPECT_NEAR(back.y(), p.y(), 1e-10) << "pixel " << u << "," << v;
      ++count;
    }
  }
  // The image corners themselves.
  for (const Vector2d& corner : {Vector2d(-camera.cx / camera.fx, -camera.cy / camera.fy),
                                 Vector2d((camera.width - 1 - camera.cx) / camera.fx,
                                          (camera.height - 1 - camera.cy) / camera.fy)}) {
    Vector2d back;
    ASSERT_TRUE(d.Undistort(d.Distort(corner), &back));
    EXPECT_NEAR((back - corner).norm(), 0.0, 1e-10);
  }
  EXPECT_GT(count, 4000);
}

TEST(Distortion, UndistortWithZeroModelIsIdentity) {
  const Distortion d;
  for (const Vector2d& p : {Vector2d(0, 0), Vector2d(0.3, -0.2), Vector2d(-5.0, 7.0)}) {
    Vector2d back(99, 99);
    ASSERT_TRUE(d.Undistort(p, &back));
    EXPECT_EQ(back, p);  // exact: the residual is 0 before any iteration
  }
}

TEST(Distortion, UndistortWithHugePositiveK1StillInverts) {
  // k1 > 0 alone makes r -> r (1 + k1 r^2) monotone: invertible everywhere.
  Distortion d;
  d.k1 = 1e6;
  for (const Vector2d& target : {Vector2d(0.1, 0.03), Vector2d(10.0, 3.0)}) {
    Vector2d p;
    ASSERT_TRUE(d.Undistort(target, &p));
    EXPECT_NEAR((d.Distort(p) - target).norm(), 0.0, 1e-12);
    EXPECT_GT(p.dot(target), 0.0);  // same side of the principal point
  }
}

TEST(Distortion, UndistortReportsFalseWhenItCannotInvert) {
  Vector2d p;
  for (double k1 : {1e6, -1e6}) {
    Distortion d;
    d.k1 = k1;
    // Far outside: the model overflows to inf, no Newton step is finite.
    EXPECT_FALSE(d.Undistort(Vector2d(1e160, 0.0), &p)) << "k1 " << k1;
    EXPECT_FALSE(d.Undistort(Vector2d(-1e160, 1e160), &p)) << "k1 " << k1;
  }
  // Singular Jacobian at the start point: k1 = -1 folds the unit circle onto
  // the centre (radial factor 1 - r^2 = 0), so Newton cannot take a step.
  Distortion fold;
  fold.k1 = -1.0;
  EXPECT_FALSE(fold.Undistort(Vector2d(1.0, 0.0), &p));
  // Not a number in, false out.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(TestDistortion().Undistort(Vector2d(nan, 0.0), &p));
}

// BUG (core/camera.cc, Distortion::Undistort, lines 16-41; line 21 accepts
// any root of the residual): with k1 < 0 the
// radial map r -> r (1 + k1 r^2) is only invertible for r < 1/sqrt(3 |k1|)
// and its image is r_d < 2 / (3 sqrt(3 |k1|)). For a distorted point beyond
// that (outside the model's invertible region) the header promises `false`,
// but Newton converges to the folded branch on the opposite side of the
// principal point and returns true: k1 = -1, distorted (1, 0.3) gives
// true with p = (-1.27865, -0.383594); k1 = -1e6, distorted (0.1, 0.03)
// gives p = (-0.00458, -0.00137). The back-projected ray points to the
// other side of the image.
TEST(Distortion, UndistortReportsFalseOutsideInvertibleRegionForNegativeK1) {
  for (double k1 : {-1.0, -1e6}) {
    Distortion d;
    d.k1 = k1;
    const double max_distorted = 2.0 / (3.0 * std::sqrt(3.0 * std::abs(k1)));
    const Vector2d target = Vector2d(1.0, 0.3).normalized() * (3.0 * max_distorted);
    Vector2d p;
    const bool ok = d.Undistort(target, &p);
    EXPECT_FALSE(ok) << "k1 " << k1 << " returned p = " << p.transpose();
    if (ok) {
      EXPECT_GT(p.dot(target), 0.0) << "undistorted point flipped sides";
    }
  }
}

TEST(Distortion, IsZero) {
  EXPECT_TRUE(Distortion().IsZero());
  Distortion negative_zero;
  negative_zero.k2 = -0.0;  // -0.0 == 0.0
  EXPECT_TRUE(negative_zero.IsZero());
  for (int i = 0; i < 5; ++i) {
    Distortion d;
    double* coefficient[] = {&d.k1, &d.k2, &d.p1, &d.p2, &d.k3};
    *coefficient[i] = 1e-300;  // any non-zero value counts
    EXPECT_FALSE(d.IsZero()) << "coefficient " << i;
  }
}

// ---------------------------------------------------------- CameraIntrinsics

TEST(CameraIntrinsics, DefaultChecksOk) { EXPECT_TRUE(CameraIntrinsics().Check().ok()); }

TEST(CameraIntrinsics, CheckMessages) {
  CameraIntrinsics c;
  c.width = 0;
  ASSERT_FALSE(c.Check().ok());
  EXPECT_EQ(c.Check().error().message, "camera size: must be within 1..8192 pixels, got 0x480");

  c = CameraIntrinsics();
  c.height = 8193;
  ASSERT_FALSE(c.Check().ok());
  EXPECT_EQ(c.Check().error().message,
            "camera size: must be within 1..8192 pixels, got 640x8193");

  c = CameraIntrinsics();
  c.fx = -1;
  ASSERT_FALSE(c.Check().ok());
  EXPECT_EQ(c.Check().error().message,
            "camera focal length: fx and fy must be > 0, got -1, 525");

  c = CameraIntrinsics();
  c.fy = std::numeric_limits<double>::quiet_NaN();
  ASSERT_FALSE(c.Check().ok());
  EXPECT_EQ(c.Check().error().message,
            "camera focal length: fx and fy must be > 0, got 525, nan");

  c = CameraIntrinsics();
  c.fx = std::numeric_limits<double>::infinity();
  ASSERT_FALSE(c.Check().ok());
  EXPECT_EQ(c.Check().error().message,
            "camera focal length: fx and fy must be > 0, got inf, 525");

  c = CameraIntrinsics();
  c.cy = std::numeric_limits<double>::infinity();
  ASSERT_FALSE(c.Check().ok());
  EXPECT_EQ(c.Check().error().message, "camera principal point: must be finite");
}

TEST(CameraIntrinsics, CheckAcceptsSizeLimits) {
  CameraIntrinsics c;
  c.width = 1;
  c.height = 8192;
  EXPECT_TRUE(c.Check().ok());
}

TEST(CameraIntrinsics, K) {
  CameraIntrinsics c;
  c.fx = 500;
  c.fy = 510;
  c.cx = 320.25;
  c.cy = 240.75;
  Eigen::Matrix3d expected;
  expected << 500, 0, 320.25, 0, 510, 240.75, 0, 0, 1;
  EXPECT_EQ(c.K(), expected);  // exact: the entries are copied
}

TEST(CameraIntrinsics, ProjectPinhole) {
  const CameraIntrinsics c;
  // On the optical axis: the principal point, at any depth (exact).
  EXPECT_EQ(c.Project(Vector3d(0, 0, 1)), Vector2d(c.cx, c.cy));
  EXPECT_EQ(c.Project(Vector3d(0, 0, 1e-6)), Vector2d(c.cx, c.cy));
  // 1 m right, 0.5 m down at 2 m: u = cx + fx / 2, v = cy + fy / 4.
  const Vector2d uv = c.Project(Vector3d(1.0, 0.5, 2.0));
  EXPECT_NEAR(uv.x(), 319.5 + 262.5, 1e-12);  // px
  EXPECT_NEAR(uv.y(), 239.5 + 131.25, 1e-12);  // px
  // Scaling the point along its ray does not move the pixel (1e-12 px).
  const Vector3d p(-0.4, 0.3, 1.7);
  EXPECT_NEAR((c.Project(p) - c.Project(3.0 * p)).norm(), 0.0, 1e-12);
}

TEST(CameraIntrinsics, ProjectAppliesDistortion) {
  CameraIntrinsics c;
  c.distortion = TestDistortion();
  const Vector3d p(0.4, -0.2, 1.0);
  const Vector2d d = c.distortion.Distort(Vector2d(0.4, -0.2));
  const Vector2d uv = c.Project(p);
  EXPECT_NEAR(uv.x(), c.fx * d.x() + c.cx, 1e-12);  // px
  EXPECT_NEAR(uv.y(), c.fy * d.y() + c.cy, 1e-12);  // px
  // The principal point is a fixed point of any distortion.
  EXPECT_EQ(c.Project(Vector3d(0, 0, 4)), Vector2d(c.cx, c.cy));
}

// --------------------------------------------------------------- CameraMount

// 1e-12: rotation matrices built from sin/cos of the pitch.
constexpr double kRotTol = 1e-12;

TEST(CameraMount, BaseFromCameraLevel) {
  CameraMount mount;
  mount.height = 0.42;
  mount.forward = 0.07;
  const Eigen::Isometry3d t = mount.BaseFromCamera();
  const Eigen::Matrix3d r = t.linear();
  EXPECT_TRUE(r.col(2).isApprox(Vector3d(1, 0, 0), kRotTol)) << r;   // optical z = base +x
  EXPECT_TRUE(r.col(0).isApprox(Vector3d(0, -1, 0), kRotTol)) << r;  // optical x = base -y
  EXPECT_TRUE(r.col(1).isApprox(Vector3d(0, 0, -1), kRotTol)) << r;  // optical y = base -z
  EXPECT_NEAR(r.determinant(), 1.0, kRotTol);
  EXPECT_EQ(t.translation(), Vector3d(0.07, 0.0, 0.42));
}

TEST(CameraMount, BaseFromCameraPitchedDown) {
  CameraMount mount;
  mount.pitch = 10.0 * kDeg;
  const Eigen::Isometry3d t = mount.BaseFromCamera();
  const Vector3d axis = t.linear().col(2);
  EXPECT_NEAR(axis.x(), std::cos(10.0 * kDeg), kRotTol);
  EXPECT_NEAR(axis.y(), 0.0, kRotTol);
  EXPECT_NEAR(axis.z(), -std::sin(10.0 * kDeg), kRotTol);  // looks down
  // Image x stays horizontal (pitch is about base y), image y tilts forward.
  EXPECT_TRUE(t.linear().col(0).isApprox(Vector3d(0, -1, 0), kRotTol));
  EXPECT_NEAR(t.linear().col(1).x(), -std::sin(10.0 * kDeg), kRotTol);
  // Pitch does not move the optical centre.
  EXPECT_EQ(t.translation(), Vector3d(0.0, 0.0, 0.30));
  // A floor point straight ahead at distance 0.30 / tan(10°) is on the
  // optical axis: depth along z_cam, zero x/y in the camera frame (1e-12 m).
  const Vector3d floor_point(0.30 / std::tan(10.0 * kDeg), 0, 0);
  const Vector3d in_cam = t.inverse() * floor_point;
  EXPECT_NEAR(in_cam.x(), 0.0, 1e-12);
  EXPECT_NEAR(in_cam.y(), 0.0, 1e-12);
  EXPECT_NEAR(in_cam.z(), 0.30 / std::sin(10.0 * kDeg), 1e-12);
}

TEST(CameraMount, DefaultChecksOk) { EXPECT_TRUE(CameraMount().Check().ok()); }

TEST(CameraMount, CheckMessages) {
  CameraMount m;
  m.height = 0.0;
  ASSERT_FALSE(m.Check().ok());
  EXPECT_EQ(m.Check().error().message, "mount.height: must be > 0 metres, got 0");

  m = CameraMount();
  m.height = std::numeric_limits<double>::infinity();
  ASSERT_FALSE(m.Check().ok());
  EXPECT_EQ(m.Check().error().message, "mount.height: must be > 0 metres, got inf");

  m = CameraMount();
  m.pitch = -M_PI / 2;
  ASSERT_FALSE(m.Check().ok());
  EXPECT_EQ(m.Check().error().message, "mount.pitch: must be in (-90, 90) degrees, got -90");

  m = CameraMount();
  m.pitch = std::numeric_limits<double>::quiet_NaN();
  ASSERT_FALSE(m.Check().ok());
  EXPECT_EQ(m.Check().error().message, "mount.pitch: must be in (-90, 90) degrees, got nan");

  m = CameraMount();
  m.robot_radius = -0.1;
  ASSERT_FALSE(m.Check().ok());
  EXPECT_EQ(m.Check().error().message, "mount.robot_radius: must be > 0 metres, got -0.1");
}

TEST(CameraMount, CheckAcceptsPitchJustInsideLimit) {
  CameraMount m;
  m.pitch = 89.9 * kDeg;
  EXPECT_TRUE(m.Check().ok());
}

// --------------------------------------------------------------------- Pose2

TEST(Pose2, WorldFromBase) {
  Pose2 pose;
  pose.x = 1.0;
  pose.y = 2.0;
  pose.yaw = 90.0 * kDeg;
  const Eigen::Isometry3d t = pose.WorldFromBase();
  EXPECT_EQ(t.translation(), Vector3d(1.0, 2.0, 0.0));
  EXPECT_TRUE((t.linear() * Vector3d::UnitX()).isApprox(Vector3d::UnitY(), kRotTol));
  EXPECT_TRUE((t.linear() * Vector3d::UnitY()).isApprox(-Vector3d::UnitX(), kRotTol));
  EXPECT_TRUE((t.linear() * Vector3d::UnitZ()).isApprox(Vector3d::UnitZ(), kRotTol));
}

TEST(Pose2, WorldFromBaseIdentityAtOrigin) {
  EXPECT_TRUE(Pose2().WorldFromBase().matrix().isIdentity(0.0));
}

TEST(Pose2, WorldFromCameraRobotFacingY) {
  Pose2 pose;
  pose.x = 1.0;
  pose.y = 2.0;
  pose.yaw = 90.0 * kDeg;
  const Eigen::Isometry3d t = WorldFromCamera(pose, CameraMount());
  // 1e-12 m / unitless: one sin/cos of 90°.
  EXPECT_TRUE(t.translation().isApprox(Vector3d(1.0, 2.0, 0.30), 1e-12)) << t.translation();
  const Vector3d optical_axis = t.linear().col(2);
  EXPECT_NEAR((optical_axis - Vector3d(0, 1, 0)).norm(), 0.0, kRotTol) << optical_axis;
  // Image right (optical x = base -y) is world +x for this heading.
  EXPECT_NEAR((t.linear().col(0) - Vector3d(1, 0, 0)).norm(), 0.0, kRotTol);
  // Image down is world down.
  EXPECT_NEAR((t.linear().col(1) - Vector3d(0, 0, -1)).norm(), 0.0, kRotTol);
}

TEST(Pose2, WorldFromCameraAtOriginIsBaseFromCamera) {
  CameraMount mount;
  mount.pitch = -5.0 * kDeg;
  mount.forward = 0.1;
  EXPECT_TRUE(WorldFromCamera(Pose2(), mount).isApprox(mount.BaseFromCamera(), 1e-15));
}

}  // namespace
}  // namespace monofrontier
