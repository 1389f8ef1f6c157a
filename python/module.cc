// The Python module `monofrontier` (README "Python"): the core types,
// the shared argument conversions and the module definition.

#include <cmath>
#include <sstream>

#include <pybind11/stl.h>

#include "python/bindings.h"

namespace monofrontier::python {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

std::string ShapeText(const py::array& a) {
  std::ostringstream out;
  out << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out << (i ? ", " : "") << a.shape(i);
  out << (a.ndim() == 1 ? ",)" : ")");
  return out.str();
}

// `value` as a float64 array, or an error naming its Python type.
py::array_t<double> NumbersArg(const py::handle& value, const std::string& what,
                               const std::string& expected) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) {
    PyErr_Clear();
    Raise(Error{what + ": expected " + expected + ", got " +
                std::string(py::str(py::type::of(value).attr("__name__")))});
  }
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a.data()[i])) {
      Raise(Error{what + ": must be finite, got " + FormatOptionValue(a.data()[i])});
    }
  }
  return a;
}

constexpr const char* kPoseShapes = "(x, y, yaw_deg) or a 4x4 world_from_camera";

}  // namespace

Pose2 BasePoseArg(const py::handle& pose, const std::string& what) {
  const py::array_t<double> a = NumbersArg(pose, what, "(x, y, yaw_deg)");
  if (a.ndim() != 1 || a.shape(0) != 3) {
    Raise(Error{what + ": expected (x, y, yaw_deg), got shape " + ShapeText(a)});
  }
  Pose2 p;
  p.x = a.data()[0];
  p.y = a.data()[1];
  p.yaw = a.data()[2] * kDegToRad;
  return p;
}

Eigen::Isometry3d CameraPoseArg(const py::handle& pose, const CameraMount& mount,
                                const std::string& what) {
  const py::array_t<double> a = NumbersArg(pose, what, kPoseShapes);
  if (a.ndim() == 1 && a.shape(0) == 3) return WorldFromCamera(BasePoseArg(pose, what), mount);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) {
    Raise(Error{what + ": expected " + kPoseShapes + ", got shape " + ShapeText(a)});
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = a.data()[4 * r + c];
  }
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  const double orthogonality = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity())
                                   .cwiseAbs().maxCoeff();
  const bool last_row = m(3, 0) == 0.0 && m(3, 1) == 0.0 && m(3, 2) == 0.0 && m(3, 3) == 1.0;
  if (orthogonality > 1e-6 || rotation.determinant() < 0.0 || !last_row) {
    Raise(Error{what + ": a 4x4 world_from_camera must be a rigid transform (orthonormal "
                       "rotation with determinant 1, last row 0 0 0 1)"});
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rotation;
  out.translation() = m.topRightCorner<3, 1>();
  return out;
}

py::tuple PoseTuple(const Pose2& pose) {
  return py::make_tuple(pose.x, pose.y, pose.yaw / kDegToRad);
}

py::array_t<double> MatrixArray(const Eigen::Isometry3d& transform) {
  py::array_t<double> out({4, 4});
  auto view = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) view(r, c) = transform.matrix()(r, c);
  }
  return out;
}

py::object FromJson(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

void BindCore(py::module_& m) {
  py::register_exception<PyError>(m, "Error");

  py::class_<CameraIntrinsics>(m, "Camera",
                               "Pinhole intrinsics with Brown distortion (pixels); default "
                               "Kinect v1 RGB, 640x480")
      .def(py::init([](int width, int height, double fx, double fy, double cx, double cy,
                       std::array<double, 5> distortion) {
             CameraIntrinsics c;
             c.width = width;
             c.height = height;
             c.fx = fx;
             c.fy = fy;
             c.cx = cx;
             c.cy = cy;
             c.distortion = {distortion[0], distortion[1], distortion[2], distortion[3],
                             distortion[4]};
             return c;
           }),
           py::arg("width") = 640, py::arg("height") = 480, py::arg("fx") = 525.0,
           py::arg("fy") = 525.0, py::arg("cx") = 319.5, py::arg("cy") = 239.5,
           py::arg("distortion") = std::array<double, 5>{0, 0, 0, 0, 0})
      .def_readwrite("width", &CameraIntrinsics::width)
      .def_readwrite("height", &CameraIntrinsics::height)
      .def_readwrite("fx", &CameraIntrinsics::fx)
      .def_readwrite("fy", &CameraIntrinsics::fy)
      .def_readwrite("cx", &CameraIntrinsics::cx)
      .def_readwrite("cy", &CameraIntrinsics::cy)
      .def_property(
          "distortion",
          [](const CameraIntrinsics& c) {
            const Distortion& d = c.distortion;
            return std::array<double, 5>{d.k1, d.k2, d.p1, d.p2, d.k3};
          },
          [](CameraIntrinsics& c, std::array<double, 5> d) {
            c.distortion = {d[0], d[1], d[2], d[3], d[4]};
          },
          "Brown (k1, k2, p1, p2, k3), OpenCV's order")
      .def("check", [](const CameraIntrinsics& c) { Unwrap(c.Check()); },
           "Raises monofrontier.Error when the intrinsics are invalid")
      .def("__repr__", [](const CameraIntrinsics& c) {
        std::ostringstream out;
        out << "Camera(width=" << c.width << ", height=" << c.height << ", fx=" << c.fx
            << ", fy=" << c.fy << ", cx=" << c.cx << ", cy=" << c.cy << ")";
        return out.str();
      });

  py::class_<CameraMount>(m, "Mount",
                          "The camera on the robot; default TurtleBot 1 Kinect (0.30 m high, "
                          "level)")
      .def(py::init([](double height, double forward, double pitch_deg, double robot_radius) {
             CameraMount mount;
             mount.height = height;
             mount.forward = forward;
             mount.pitch = pitch_deg * kDegToRad;
             mount.robot_radius = robot_radius;
             return mount;
           }),
           py::arg("height") = 0.30, py::arg("forward") = 0.0, py::arg("pitch_deg") = 0.0,
           py::arg("robot_radius") = 0.18)
      .def_readwrite("height", &CameraMount::height)
      .def_readwrite("forward", &CameraMount::forward)
      .def_property(
          "pitch_deg", [](const CameraMount& mount) { return mount.pitch / kDegToRad; },
          [](CameraMount& mount, double deg) { mount.pitch = deg * kDegToRad; })
      .def_readwrite("robot_radius", &CameraMount::robot_radius)
      .def("check", [](const CameraMount& mount) { Unwrap(mount.Check()); })
      .def("__repr__", [](const CameraMount& mount) {
        std::ostringstream out;
        out << "Mount(height=" << mount.height << ", forward=" << mount.forward
            << ", pitch_deg=" << mount.pitch / kDegToRad << ", robot_radius="
            << mount.robot_radius << ")";
        return out.str();
      });

  m.def(
      "world_from_camera",
      [](py::handle pose, const CameraMount& mount) {
        return MatrixArray(WorldFromCamera(BasePoseArg(pose, "pose"), mount));
      },
      py::arg("pose"), py::arg("mount") = CameraMount(),
      "The 4x4 camera optical frame in the world for a robot at (x, y, yaw_deg)");
}

}  // namespace monofrontier::python

PYBIND11_MODULE(monofrontier, m) {
  namespace mp = monofrontier::python;
  m.doc() = "MonoFrontier: worlds, the off-screen renderer, scenarios, the oracle, the CRF "
            "frontier detector and the harness, with NumPy arrays (README \"Python\")";
  m.attr("__version__") = MONOFRONTIER_VERSION;
  mp::BindCore(m);
  mp::BindWorlds(m);
  mp::BindRenderer(m);
  mp::BindScenarios(m);
  mp::BindOracle(m);
  mp::BindDetector(m);
  mp::BindHarness(m);
}
