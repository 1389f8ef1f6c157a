#pragma once

// Pinhole camera model with Brown distortion, and the robot camera mount.
//
// Frames (DESIGN §3): world z up, floor at z = 0; robot base x forward,
// y left, z up; camera optical frame x right, y down, z forward (OpenCV).
// Pixel (u, v) = (0, 0) is the centre of the top-left pixel.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/status.h"

namespace monofrontier {

// Brown–Conrady distortion, OpenCV's order and meaning (k1, k2, p1, p2, k3).
struct Distortion {
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  double k3 = 0.0;

  bool IsZero() const {
    return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0;
  }
  // Applies the model to normalised undistorted coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // Inverts Distort() by Newton iteration to |residual| < 1e-12; returns false
  // when it does not converge (outside the model's invertible region).
  bool Undistort(const Eigen::Vector2d& distorted, Eigen::Vector2d* undistorted) const;
  // d Distort / d undistorted at `p`.
  Eigen::Matrix2d Jacobian(const Eigen::Vector2d& p) const;
};

struct CameraIntrinsics {
  int width = 640;     // pixels; default Kinect v1 RGB (TUM RGB-D)
  int height = 480;    // pixels
  double fx = 525.0;   // pixels
  double fy = 525.0;   // pixels
  double cx = 319.5;   // pixels
  double cy = 239.5;   // pixels
  Distortion distortion;  // default none

  Status Check() const;
  Eigen::Matrix3d K() const;
  // Projects a point in the camera optical frame (z > 0) to pixels,
  // distortion included.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_cam) const;
};

// Where the camera sits on the robot. Default: TurtleBot 1 Kinect, optical
// centre 0.30 m above the floor (REP-119), looking straight ahead.
struct CameraMount {
  double height = 0.30;     // metres, optical centre above the floor
  double forward = 0.0;     // metres, along base x
  double pitch = 0.0;       // radians, positive tilts the camera down
  double robot_radius = 0.18;  // metres, TurtleBot 1 footprint

  Status Check() const;
  // Camera optical frame expressed in the base frame (base at floor level).
  Eigen::Isometry3d BaseFromCamera() const;
};

// A planar robot pose in the world: position on the floor and heading.
struct Pose2 {
  double x = 0.0;    // metres
  double y = 0.0;    // metres
  double yaw = 0.0;  // radians, counter-clockwise from world x

  Eigen::Isometry3d WorldFromBase() const;
};

// world_from_camera for a robot at `base` carrying the camera on `mount`.
Eigen::Isometry3d WorldFromCamera(const Pose2& base, const CameraMount& mount);

}  // namespace monofrontier
