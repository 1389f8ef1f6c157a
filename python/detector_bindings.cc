// monofrontier.Detector: the CRF frontier detector (DESIGN §2) on frames
// given as NumPy arrays; tracks come back as the tracks.jsonl objects
// (scoring/tracks_file.h, DESIGN §5.9), as plain Python values.

#include <memory>
#include <sstream>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <pybind11/stl.h>

#include "detector/detector.h"
#include "harness/harness.h"
#include "python/bindings.h"
#include "scoring/tracks_file.h"

namespace monofrontier::python {
namespace {

std::string ArrayText(const py::array& a) {
  std::ostringstream out;
  out << std::string(py::str(a.dtype())) << " (";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out << (i ? ", " : "") << a.shape(i);
  out << (a.ndim() == 1 ? ",)" : ")");
  return out.str();
}

// The detector's input image, CV_8UC3 BGR or CV_8UC1, from an RGB (H, W, 3)
// or grey (H, W) uint8 array. The RGB view Renderer.render returns
// (channel stride -1 over BGR pixels) is wrapped without a copy; other RGB
// arrays are converted. `keep` holds whatever the Mat points into.
cv::Mat ImageArg(const py::handle& image, py::object* keep) {
  if (!py::isinstance<py::array>(image)) {
    Raise(Error{"image: expected a uint8 NumPy array (H, W, 3) RGB or (H, W) grey, got " +
                std::string(py::str(py::type::of(image).attr("__name__")))});
  }
  py::array a = py::reinterpret_borrow<py::array>(image);
  const bool rgb = a.ndim() == 3 && a.shape(2) == 3;
  if (!py::isinstance<py::array_t<uint8_t>>(a) || !(a.ndim() == 2 || rgb)) {
    Raise(Error{"image: expected a uint8 NumPy array (H, W, 3) RGB or (H, W) grey, got " +
                ArrayText(a)});
  }
  const int h = static_cast<int>(a.shape(0)), w = static_cast<int>(a.shape(1));
  if (rgb && a.strides(2) == -1 && a.strides(1) == 3 && a.strides(0) > 0) {
    *keep = a;
    auto* bgr = static_cast<uint8_t*>(const_cast<void*>(a.data())) - 2;
    return cv::Mat(h, w, CV_8UC3, bgr, static_cast<size_t>(a.strides(0)));
  }
  auto contiguous = py::array_t<uint8_t, py::array::c_style>::ensure(a);
  *keep = contiguous;
  cv::Mat view(h, w, rgb ? CV_8UC3 : CV_8UC1, const_cast<uint8_t*>(contiguous.data()));
  if (!rgb) return view;
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

class Detector {
 public:
  Detector(const std::optional<std::string>& model, const CameraIntrinsics& camera,
           const CameraMount& mount, const std::string& flow)
      : mount_(mount) {
    detector::DetectorOptions options;
    options.flow.method = Unwrap(detector::ParseFlowMethod(flow));
    const detector::CrfModel crf =
        Unwrap(detector::LoadCrfModel(model ? *model : harness::DefaultModelPath()));
    detector_ = Unwrap(detector::Detector::Create(options, crf, camera, mount));
  }

  py::dict Process(const py::handle& image, const py::handle& camera_pose, double t) {
    if (finished_) {
      Raise(Error{"Detector.process: finish() was called; make a new Detector"});
    }
    const Eigen::Isometry3d world_from_camera = CameraPoseArg(camera_pose, mount_, "camera_pose");
    py::object keep;
    const cv::Mat frame = ImageArg(image, &keep);
    const int index = frames_;
    nlohmann::json out = {{"frame", index}, {"timestamp", t}};
    Status status;
    {
      py::gil_scoped_release release;
      Result<detector::FrameResult> r = detector_->Process(frame, world_from_camera, t);
      if (r.ok()) {
        nlohmann::json tracks = nlohmann::json::array(), ended = nlohmann::json::array();
        for (const detector::TrackState& s : r->tracks) {
          tracks.push_back(scoring::FrameTrackJson(index, t, s));
        }
        for (const detector::TrackHistory& h : r->ended) {
          ended.push_back(scoring::EndedTrackJson(h));
          reported_.push_back(ended.back());
        }
        out["tracks"] = std::move(tracks);
        out["ended"] = std::move(ended);
      } else {
        status = r.error();
      }
    }
    Unwrap(status);
    ++frames_;
    return FromJson(out);
  }

  py::object Finish() {
    if (!finished_) {
      py::gil_scoped_release release;
      for (const detector::TrackHistory& h : detector_->Finish()) {
        reported_.push_back(scoring::EndedTrackJson(h));
      }
      finished_ = true;
    }
    return FromJson(reported_);
  }

  int frames() const { return frames_; }

 private:
  CameraMount mount_;
  std::unique_ptr<detector::Detector> detector_;
  nlohmann::json reported_ = nlohmann::json::array();
  int frames_ = 0;
  bool finished_ = false;
};

}  // namespace

void BindDetector(py::module_& m) {
  py::class_<Detector>(m, "Detector",
                       "The CRF frontier detector on a stream of frames and odometry poses")
      .def(py::init<const std::optional<std::string>&, const CameraIntrinsics&,
                    const CameraMount&, const std::string&>(),
           py::arg("model") = py::none(), py::arg("camera") = CameraIntrinsics(),
           py::arg("mount") = CameraMount(), py::arg("flow") = "dis",
           "model: a CRF model YAML, None = the shipped detector/models/default.yaml; flow: "
           "dis, deepflow, dualtvl1 or farneback")
      .def("process", &Detector::Process, py::arg("image"), py::arg("camera_pose"),
           py::arg("t"),
           "One frame: image uint8 (H, W, 3) RGB or (H, W) grey; camera_pose the odometry's "
           "(x, y, yaw_deg) on the mount or a 4x4 world_from_camera; t seconds, increasing. "
           "Returns {'frame', 'timestamp', 'tracks': [tracks.jsonl frame objects of the live "
           "tracks], 'ended': [track objects of the tracks that ended]}")
      .def("finish", &Detector::Finish,
           "Ends the remaining tracks; returns every track reported over the stream (the "
           "'ended' ones of process() first), as tracks.jsonl track objects: {'track', "
           "'frames', 'p_filtered', 'p_smoothed'}")
      .def_property_readonly("frames", &Detector::frames, "Frames processed so far");
}

}  // namespace monofrontier::python
