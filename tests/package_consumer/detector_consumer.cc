// Runs the installed detector (monofrontier::detector) on synthetic frames:
// a camera driving 2 cm per frame towards a wall of vertical stripes.
// Usage: detector_consumer MODEL.yaml. Prints what it did; exit status 0
// when the library behaved as documented (located errors included).
#include <cstdio>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/status.h"
#include "detector/crf_model.h"
#include "detector/detector.h"

namespace mf = monofrontier;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: detector_consumer MODEL.yaml\n");
    return 2;
  }
  // The error policy reaches the package's users: a located message.
  mf::detector::DetectorOptions bad;
  bad.frontier_threshold = 0.0;
  const mf::Status check = bad.Check();
  std::printf("options error: %s\n", check.ok() ? "none" : check.error().message.c_str());

  mf::Result<mf::detector::CrfModel> model = mf::detector::LoadCrfModel(argv[1]);
  if (!model.ok()) {
    std::fprintf(stderr, "error: %s\n", model.error().message.c_str());
    return 1;
  }
  const mf::CameraIntrinsics camera;
  const mf::CameraMount mount;
  auto detector = mf::detector::Detector::Create(mf::detector::DetectorOptions{}, *model, camera,
                                                 mount);
  if (!detector.ok()) {
    std::fprintf(stderr, "error: %s\n", detector.error().message.c_str());
    return 1;
  }
  const int frames = 8;
  for (int i = 0; i < frames; ++i) {
    cv::Mat image(camera.height, camera.width, CV_8UC3, cv::Scalar(200, 200, 200));
    const int shift = 3 * i;  // stripes drift outwards as the camera closes in
    for (int x = 40; x + 40 < camera.width; x += 120) {
      const int left = x + (x < camera.width / 2 ? -shift : shift);
      image(cv::Rect(left, 0, 40, camera.height / 2)).setTo(cv::Scalar(60, 50, 40));
    }
    mf::Pose2 pose;
    pose.x = 0.02 * i;
    const auto result =
        (*detector)->Process(image, mf::WorldFromCamera(pose, mount), i / 30.0);
    if (!result.ok()) {
      std::fprintf(stderr, "error: %s\n", result.error().message.c_str());
      return 1;
    }
  }
  const auto tracks = (*detector)->Finish();
  std::printf("processed %d frames, %zu tracks reported\n", frames, tracks.size());
  return check.ok() ? 1 : 0;
}
