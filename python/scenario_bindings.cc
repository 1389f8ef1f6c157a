// monofrontier.load_scenario, Scenario and ResolvedScenario.

#include <cmath>
#include <memory>

#include <pybind11/stl.h>

#include "harness/simulation.h"
#include "python/bindings.h"
#include "scenarios/scenario.h"

namespace monofrontier::python {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// A resolved scenario with the arrays of its run: what the harness drives
// (the ground-truth base poses at the frame times) and what the robot's
// odometry reports on the way (harness::OdometryModelFor, as in a run).
struct Resolved {
  scenarios::ResolvedScenario resolved;
  std::shared_ptr<worlds::World> world;
  py::array_t<double> timestamps, poses, odometry;
};

py::array_t<double> PoseArray(const std::vector<Pose2>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t{3}});
  auto view = out.mutable_unchecked<2>();
  for (size_t i = 0; i < poses.size(); ++i) {
    view(i, 0) = poses[i].x;
    view(i, 1) = poses[i].y;
    view(i, 2) = poses[i].yaw * kRadToDeg;
  }
  return out;
}

std::unique_ptr<Resolved> Resolve(const scenarios::Scenario& scenario) {
  auto out = std::make_unique<Resolved>();
  out->resolved = Unwrap([&scenario] {
    py::gil_scoped_release release;
    return scenarios::ResolveScenario(scenario);
  }());
  const scenarios::ResolvedScenario& r = out->resolved;
  out->world = std::make_shared<worlds::World>(r.world);
  std::vector<Pose2> truth, odometry;
  out->timestamps = py::array_t<double>(static_cast<py::ssize_t>(r.poses.size()));
  scenarios::OdometryModel model = harness::OdometryModelFor(r.scenario);
  double previous_t = 0.0;
  for (size_t i = 0; i < r.poses.size(); ++i) {
    out->timestamps.mutable_data()[i] = r.poses[i].t;
    truth.push_back(r.poses[i].pose);
    odometry.push_back(model.Step(r.poses[i].pose, i == 0 ? 0.0 : r.poses[i].t - previous_t));
    previous_t = r.poses[i].t;
  }
  out->poses = PoseArray(truth);
  out->odometry = PoseArray(odometry);
  return out;
}

py::object OptionalNumber(double value) {
  return std::isnan(value) ? py::object(py::none()) : py::object(py::float_(value));
}

}  // namespace

void BindScenarios(py::module_& m) {
  py::class_<scenarios::Scenario>(m, "Scenario", "A scenario file (scenarios/README.md)")
      .def_readonly("name", &scenarios::Scenario::name)
      .def_readonly("world", &scenarios::Scenario::world, "The world file")
      .def_readonly("fps", &scenarios::Scenario::fps)
      .def_readonly("seed", &scenarios::Scenario::seed)
      .def_readonly("sensor", &scenarios::Scenario::sensor)
      .def_readonly("camera", &scenarios::Scenario::camera)
      .def_readonly("mount", &scenarios::Scenario::mount)
      .def_property_readonly("frontier_type",
                             [](const scenarios::Scenario& s) {
                               return scenarios::FrontierTypeName(s.frontier_type);
                             })
      .def("resolve", &Resolve,
           "Opens the world, draws the jitter, computes and collision-checks the trajectory")
      .def("__repr__",
           [](const scenarios::Scenario& s) { return "Scenario('" + s.name + "')"; });

  py::class_<Resolved>(m, "ResolvedScenario",
                       "A scenario with its world, trajectory and per-frame arrays")
      .def_readonly("timestamps", &Resolved::timestamps, "float64 (N,), seconds from the start")
      .def_readonly("poses", &Resolved::poses,
                    "float64 (N, 3): ground-truth base poses x, y (metres), yaw (degrees)")
      .def_readonly("odometry", &Resolved::odometry,
                    "float64 (N, 3): the noisy odometry the run reports, same columns")
      .def_readonly("world", &Resolved::world, "The world, parameters and jitter applied")
      .def_property_readonly("scenario", [](const Resolved& r) { return r.resolved.scenario; })
      .def_property_readonly("name", [](const Resolved& r) { return r.resolved.scenario.name; })
      .def_property_readonly("fps", [](const Resolved& r) { return r.resolved.scenario.fps; })
      .def_property_readonly("camera",
                             [](const Resolved& r) { return r.resolved.scenario.camera; })
      .def_property_readonly("mount", [](const Resolved& r) { return r.resolved.scenario.mount; })
      .def_property_readonly(
          "texture_seed",
          [](const Resolved& r) { return harness::RendererOptionsFor(r.resolved.scenario).seed; },
          "The Renderer seed a run of this scenario uses")
      .def_property_readonly("target_edge",
                             [](const Resolved& r) -> py::object {
                               if (!r.resolved.target) return py::none();
                               return py::int_(r.resolved.target->id);
                             })
      .def_property_readonly("approach_angle_deg",
                             [](const Resolved& r) {
                               return OptionalNumber(r.resolved.approach_angle_rad * kRadToDeg);
                             })
      .def_property_readonly("initial_distance_m",
                             [](const Resolved& r) {
                               return OptionalNumber(r.resolved.initial_distance_m);
                             })
      .def_property_readonly("stop_reason",
                             [](const Resolved& r) { return r.resolved.stop_reason; })
      .def("__len__", [](const Resolved& r) { return r.resolved.poses.size(); });

  m.def(
      "load_scenario",
      [](const std::string& path) { return Unwrap(scenarios::LoadScenario(path)); },
      py::arg("path"), "Loads and checks a scenario YAML file");
}

}  // namespace monofrontier::python
