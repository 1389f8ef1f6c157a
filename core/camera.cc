#include "core/camera.h"

#include <cmath>
#include <sstream>

namespace monofrontier {

Eigen::Vector2d Distortion::Distort(const Eigen::Vector2d& p) const {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Matrix2d Distortion::Jacobian(const Eigen::Vector2d& p) const {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // d radial / d r2
  Eigen::Matrix2d J;
  J(0, 0) = radial + x * dradial * 2.0 * x + 2.0 * p1 * y + p2 * 6.0 * x;
  J(0, 1) = x * dradial * 2.0 * y + 2.0 * p1 * x + p2 * 2.0 * y;
  J(1, 0) = y * dradial * 2.0 * x + p1 * 2.0 * x + 2.0 * p2 * y;
  J(1, 1) = radial + y * dradial * 2.0 * y + p1 * 6.0 * y + 2.0 * p2 * x;
  return J;
}

bool Distortion::Undistort(const Eigen::Vector2d& distorted,
                           Eigen::Vector2d* undistorted) const {
  Eigen::Vector2d p = distorted;
  for (int iter = 0; iter < 50; ++iter) {
    const Eigen::Vector2d residual = Distort(p) - distorted;
    if (residual.norm() < 1e-12) {
      // Accept only the root in the model's invertible region: the same side
      // of the centre as the distorted point, where the map is orientation-
      // preserving (barrel models fold back beyond their extreme radius).
      if (distorted.squaredNorm() > 0.0 && p.dot(distorted) <= 0.0) return false;
      if (!(Jacobian(p).determinant() > 0.0)) return false;
      *undistorted = p;
      return true;
    }
    const Eigen::Matrix2d J = Jacobian(p);
    const double det = J.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-9) return false;
    p -= J.inverse() * residual;
    if (!p.allFinite()) return false;
  }
  return false;
}

Status CameraIntrinsics::Check() const {
  std::ostringstream err;
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
    err << "camera size: must be within 1..8192 pixels, got " << width << "x" << height;
  } else if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    err << "camera focal length: fx and fy must be > 0, got " << fx << ", " << fy;
  } else if (!std::isfinite(cx) || !std::isfinite(cy)) {
    err << "camera principal point: must be finite";
  }
  if (err.tellp() > 0) return Error{err.str()};
  return Status::Ok();
}

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return k;
}

Eigen::Vector2d CameraIntrinsics::Project(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d d = distortion.Distort(p.head<2>() / p.z());
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Status CameraMount::Check() const {
  return OptionCheck("mount")
      .That(height > 0.0 && std::isfinite(height), "height", "> 0 metres", height)
      .That(std::abs(pitch) < M_PI / 2, "pitch", "in (-90, 90) degrees", pitch * 180.0 / M_PI)
      .Gt("robot_radius", robot_radius, 0, "metres");
}

Eigen::Isometry3d CameraMount::BaseFromCamera() const {
  // Optical axes in base coordinates for a level camera: x_cam = -y_base,
  // y_cam = -z_base, z_cam = +x_base; then pitch down about base y.
  Eigen::Matrix3d level;
  level.col(0) = Eigen::Vector3d(0, -1, 0);
  level.col(1) = Eigen::Vector3d(0, 0, -1);
  level.col(2) = Eigen::Vector3d(1, 0, 0);
  const Eigen::Matrix3d pitch_down =
      Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = pitch_down * level;
  t.translation() = Eigen::Vector3d(forward, 0.0, height);
  return t;
}

Eigen::Isometry3d Pose2::WorldFromBase() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  return t;
}

Eigen::Isometry3d WorldFromCamera(const Pose2& base, const CameraMount& mount) {
  return base.WorldFromBase() * mount.BaseFromCamera();
}

}  // namespace monofrontier
