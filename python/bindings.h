#pragma once

// Shared pieces of the Python module `monofrontier` (python/module.cc):
// the one exception type, poses given as (x, y, yaw_deg) or 4x4 matrices,
// and JSON values handed to Python as plain objects.
//
// Conventions of the module (README "Python"): metres, degrees for the
// yaw of a base pose (as `render --pose`), world z up (DESIGN §3). Every
// library error is raised as monofrontier.Error whose text is the
// library's message, the one the CLI prints after "error: ".

#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "core/camera.h"
#include "core/status.h"

namespace monofrontier::python {

namespace py = pybind11;

// Thrown by the bindings, translated into monofrontier.Error.
class PyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] inline void Raise(const Error& error) { throw PyError(error.message); }
inline void Unwrap(const Status& status) {
  if (!status.ok()) Raise(status.error());
}
template <typename T>
T Unwrap(Result<T> result) {
  if (!result.ok()) Raise(result.error());
  return std::move(result).value();
}

// A base pose `(x, y, yaw_deg)` (any sequence of three finite numbers).
// Errors name `what`: "pose: expected (x, y, yaw_deg) ...".
Pose2 BasePoseArg(const py::handle& pose, const std::string& what);
// A camera pose: a base pose `(x, y, yaw_deg)` carried on `mount`, or a 4x4
// world_from_camera (camera optical frame in the world, a rigid transform).
Eigen::Isometry3d CameraPoseArg(const py::handle& pose, const CameraMount& mount,
                                const std::string& what);
// (x, y, yaw_deg).
py::tuple PoseTuple(const Pose2& pose);
// A 4x4 float64 array.
py::array_t<double> MatrixArray(const Eigen::Isometry3d& transform);
// The JSON value as Python objects (dict, list, str, float, int, bool,
// None): the library's own JSON writers decide the content.
py::object FromJson(const nlohmann::json& value);

// The parts of the module, one per library they bind (python/*.cc).
void BindCore(py::module_& m);       // Error, Camera, Mount, world_from_camera
void BindWorlds(py::module_& m);     // World, load_world, CLASS_NAMES
void BindRenderer(py::module_& m);   // Renderer
void BindScenarios(py::module_& m);  // Scenario, ResolvedScenario, load_scenario
void BindOracle(py::module_& m);     // Oracle
void BindDetector(py::module_& m);   // Detector
void BindHarness(py::module_& m);    // run_suite

}  // namespace monofrontier::python
