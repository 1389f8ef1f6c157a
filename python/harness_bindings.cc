// monofrontier.run_suite: the harness (`monofrontier suite`) from Python.

#include <iostream>
#include <sstream>

#include <pybind11/stl.h>

#include "harness/harness.h"
#include "python/bindings.h"

namespace monofrontier::python {

void BindHarness(py::module_& m) {
  const harness::HarnessOptions defaults;
  m.def(
      "run_suite",
      [](const std::string& path, const std::vector<std::string>& methods, int jobs,
         const std::string& out, const std::vector<std::string>& runs, int max_frames,
         const std::string& model, const std::string& gl, int labels, int overlays,
         bool reports, bool log) {
        harness::HarnessOptions o;
        o.input = path;
        o.methods = methods;
        o.jobs = jobs;
        o.out = out;
        o.runs = runs;
        o.max_frames = max_frames;
        o.model = model;
        o.gl = Unwrap(renderer::ParseGlBackend(gl));
        o.label_version = labels;
        o.overlays = overlays;
        o.reports = reports;
        o.progress = false;
        std::ostringstream quiet;
        Result<harness::HarnessSummary> summary = [&] {
          py::gil_scoped_release release;
          return harness::RunHarness(o, log ? std::cerr : quiet);
        }();
        return FromJson(Unwrap(std::move(summary)).results);
      },
      py::arg("path"), py::arg("methods") = defaults.methods, py::arg("jobs") = defaults.jobs,
      py::arg("out") = "out/suite", py::arg("runs") = std::vector<std::string>{},
      py::arg("max_frames") = defaults.max_frames, py::arg("model") = defaults.model,
      py::arg("gl") = "osmesa", py::arg("labels") = defaults.label_version,
      py::arg("overlays") = defaults.overlays, py::arg("reports") = defaults.reports,
      py::arg("log") = false,
      "Runs a suite or scenario as `monofrontier suite PATH --out OUT ...` does (the "
      "output folder included) and returns what OUT/results.json holds. log: print the "
      "harness's lines on stderr");
}

}  // namespace monofrontier::python
