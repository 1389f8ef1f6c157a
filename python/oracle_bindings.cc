// monofrontier.Oracle: the ground-truth frontier labels (DESIGN §4).

#include <memory>

#include <pybind11/stl.h>

#include "core/edge_kind.h"
#include "oracle/oracle.h"
#include "python/bindings.h"

namespace monofrontier::python {
namespace {

// A copy of a CV_8UC1 grid mask (rows = y index, row 0 = smallest y).
py::array_t<uint8_t> MaskArray(const cv::Mat& mask) {
  py::array_t<uint8_t> out(
      {static_cast<py::ssize_t>(mask.rows), static_cast<py::ssize_t>(mask.cols)});
  for (int r = 0; r < mask.rows; ++r) {
    std::copy(mask.ptr<uint8_t>(r), mask.ptr<uint8_t>(r) + mask.cols,
              out.mutable_data() + static_cast<size_t>(r) * mask.cols);
  }
  return out;
}

py::tuple Point(const Eigen::Vector2d& p) { return py::make_tuple(p.x(), p.y()); }

// What candidate edges and visible edges share.
py::dict EdgeDict(int id, EdgeKind kind, const std::string& owner, const Eigen::Vector2d& base) {
  py::dict d;
  d["id"] = id;
  d["kind"] = EdgeKindName(kind);
  d["owner"] = owner;
  d["base"] = Point(base);
  return d;
}

py::dict EdgeDict(const oracle::EdgeTruth& e) {
  py::dict d = EdgeDict(e.id, e.kind, e.owner, e.base);
  d["frontier"] = e.frontier;
  d["frontier_v1"] = e.frontier_v1;
  d["frontier_v2"] = e.frontier_v2;
  d["silhouette"] = e.silhouette;
  d["distance_m"] = e.distance_m;
  d["image_bottom"] = Point(e.image_bottom);
  d["image_top"] = Point(e.image_top);
  return d;
}

class Oracle {
 public:
  Oracle(std::shared_ptr<worlds::World> world, const CameraIntrinsics& camera,
         const CameraMount& mount, const oracle::OracleOptions& options)
      : world_(std::move(world)),
        oracle_(std::make_unique<oracle::Oracle>(
            Unwrap(oracle::Oracle::Create(*world_, camera, mount, options)))) {}

  py::dict Observe(const py::handle& pose) {
    const Pose2 base = BasePoseArg(pose, "pose");
    oracle::FrameTruth truth;
    {
      py::gil_scoped_release release;
      truth = oracle_->Observe(base);
    }
    py::dict out;
    out["frame"] = truth.frame;
    out["frontier_cells"] = truth.frontier_cells;
    out["known_cells"] = truth.known_cells;
    py::list edges;
    for (const oracle::EdgeTruth& e : truth.visible_edges) edges.append(EdgeDict(e));
    out["edges"] = edges;
    return out;
  }

  oracle::Oracle& get() { return *oracle_; }

 private:
  std::shared_ptr<worlds::World> world_;
  std::unique_ptr<oracle::Oracle> oracle_;
};

}  // namespace

void BindOracle(py::module_& m) {
  const oracle::OracleOptions defaults;
  py::class_<Oracle>(m, "Oracle",
                     "Ground-truth frontier labels of the candidate edges for an observer "
                     "riding a trajectory (DESIGN §4)")
      .def(py::init([](std::shared_ptr<worlds::World> world, const CameraIntrinsics& camera,
                       const CameraMount& mount, double cell_m, double range_m,
                       double frontier_radius_m, double robot_height_m, int label_version,
                       double occlusion_radius_m, bool include_window_frames) {
             oracle::OracleOptions o;
             o.cell_m = cell_m;
             o.range_m = range_m;
             o.frontier_radius_m = frontier_radius_m;
             o.robot_radius_m = mount.robot_radius;
             o.robot_height_m = robot_height_m;
             o.label_version = label_version;
             o.occlusion_radius_m = occlusion_radius_m;
             o.include_window_frames = include_window_frames;
             return std::make_unique<Oracle>(std::move(world), camera, mount, o);
           }),
           py::arg("world"), py::arg("camera") = CameraIntrinsics(),
           py::arg("mount") = CameraMount(), py::arg("cell_m") = defaults.cell_m,
           py::arg("range_m") = defaults.range_m,
           py::arg("frontier_radius_m") = defaults.frontier_radius_m,
           py::arg("robot_height_m") = defaults.robot_height_m,
           py::arg("label_version") = defaults.label_version,
           py::arg("occlusion_radius_m") = defaults.occlusion_radius_m,
           py::arg("include_window_frames") = defaults.include_window_frames,
           "The robot radius is the mount's (Mount.robot_radius)")
      .def("observe", &Oracle::Observe, py::arg("pose"),
           "Adds the view from the base pose (x, y, yaw_deg) to the known space and labels "
           "the visible candidate edges: {'frame', 'frontier_cells', 'known_cells', 'edges': "
           "[{'id', 'kind', 'owner', 'base', 'frontier', 'frontier_v1', 'frontier_v2', 'silhouette', "
           "'distance_m', 'image_bottom', 'image_top'}]}")
      .def("reset", [](Oracle& o) { o.get().Reset(); }, "Forgets all known space")
      .def_property_readonly("cell_m", [](Oracle& o) { return o.get().cell_m(); })
      .def_property_readonly("grid_origin", [](Oracle& o) { return Point(o.get().grid_origin()); },
                             "Metres, the corner of cell (0, 0)")
      .def_property_readonly("occupancy", [](Oracle& o) { return MaskArray(o.get().occupancy()); },
                             "uint8 rows x cols: 0 free, 255 occupied, 128 outside")
      .def_property_readonly("traversable",
                             [](Oracle& o) { return MaskArray(o.get().traversable()); })
      .def_property_readonly("known", [](Oracle& o) { return MaskArray(o.get().known()); })
      .def_property_readonly("frontier_mask",
                             [](Oracle& o) { return MaskArray(o.get().FrontierMask()); })
      .def_property_readonly("frames_observed", [](Oracle& o) { return o.get().frames_observed(); })
      .def_property_readonly("candidate_edges", [](Oracle& o) {
        py::list out;
        for (const worlds::VerticalEdge& e : o.get().candidate_edges()) {
          py::dict d = EdgeDict(e.id, e.kind, e.owner, e.base);
          d["z_bottom"] = e.z_bottom;
          d["height"] = e.height;
          out.append(d);
        }
        return out;
      });
}

}  // namespace monofrontier::python
