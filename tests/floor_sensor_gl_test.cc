// The floor segmenter on frames of the kinect_v1 sensor model (vignetting,
// auto-exposure and white balance settling over the first second, Bayer
// demosaicing, correlated noise; DESIGN §3.7), rendered from a realistic
// world by the real renderer: step 1b of detector/floor_segmentation.h
// (shading normalisation) is what keeps the carpet found. Driver: Mesa 22.3
// llvmpipe (OSMesa), Debian 12.

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "dataset/dataset.h"
#include "detector/floor_segmentation.h"
#include "tests/test_util.h"
#include "tools/dataset_command.h"
#include "worlds/world.h"

namespace monofrontier::detector {
namespace {

// Mean floor IoU (P(floor) > 0.5 against the rendered class mask) over the
// run's last 15 frames.
double FloorIou(const dataset::DatasetReader& reader, const FloorSegmentationOptions& options) {
  auto seg = FloorSegmenter::Create(options, reader.calibration().camera, reader.calibration().mount);
  EXPECT_TRUE(seg.ok()) << seg.error().message;
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < reader.size(); ++i) {
    auto rgb = reader.ReadRgb(i);
    auto pose = reader.Odometry(i);
    EXPECT_TRUE(rgb.ok() && pose.ok());
    const Status s = seg->Update(*rgb, cv::Mat(), *pose);
    EXPECT_TRUE(s.ok()) << s.error().message;
    if (i + 15 < reader.size()) continue;
    auto cls = reader.ReadClass(i);
    EXPECT_TRUE(cls.ok());
    const cv::Mat est = seg->FloorProbability() > 0.5f;
    const cv::Mat truth = *cls == static_cast<int>(worlds::ClassId::kFloor);
    const double inter = cv::countNonZero(est & truth), uni = cv::countNonZero(est | truth);
    sum += uni > 0 ? inter / uni : 1.0;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

TEST(FloorSegmenterGl, KinectFramesOfTheCarpetedDeskRoom) {
  testing::TempDir tmp;
  const std::string scenario = tmp.File("desk_kinect.yaml");
  {
    std::ofstream f(scenario);
    f << "name: desk_kinect\n"
         "world: \"" << testing::SourcePath("worlds/realistic/desk.yaml") << "\"\n"
         "frontier_type: desk\n"
         "seed: 10002\n"
         "fps: 15\n"
         "sensor: kinect_v1\n"
         "trajectory:\n"
         "  approach:\n"
         "    target: {kind: desk_edge, owner: desk_right, near: [6, 2]}\n"
         "    angle_deg: 30\n"
         "    distance: 2\n"
         "    speed: 0.3\n"
         "    stop_distance: 0.6\n"
         "    lateral_offset: 0.4\n";
  }
  tools::DatasetCommandOptions o;
  o.input = scenario;
  o.out = tmp.File("out");
  o.max_frames = 45;  // 3 s: past the white balance's settling
  std::ostringstream log;
  auto r = tools::RunDataset(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  auto reader = dataset::DatasetReader::Open(tmp.File("out/desk_kinect"));
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  ASSERT_EQ(reader->size(), 45u);

  const FloorSegmentationOptions defaults;
  ASSERT_GT(defaults.shading_normalisation_sigma, 0.0);
  FloorSegmentationOptions off;
  off.shading_normalisation_sigma = 0.0;
  const double with = FloorIou(*reader, defaults), without = FloorIou(*reader, off);
  std::printf("[ floor ] kinect_v1 desk room: IoU %.3f normalised, %.3f not\n", with, without);
  // Measured 0.895 and 0.882: with the non-floor evidence not carried from
  // frame to frame (the default, DESIGN §2.3) the evidence that the
  // unnormalised image gets wrong no longer sums up over the frames.
  EXPECT_GT(with, 0.85);
  EXPECT_GT(with, without - 0.03);
  // Carried (nonfloor_retention 0.95, the default before), it does: measured
  // 0.900 and 0.650.
  FloorSegmentationOptions carried = defaults, carried_off = off;
  carried.nonfloor_retention = carried_off.nonfloor_retention = carried.retention;
  const double with_c = FloorIou(*reader, carried), without_c = FloorIou(*reader, carried_off);
  std::printf("[ floor ] non-floor evidence carried: IoU %.3f normalised, %.3f not\n", with_c,
              without_c);
  EXPECT_GT(with_c, 0.85);
  EXPECT_GT(with_c, without_c + 0.15);
  // With the segment support on, the floor seeds that the unnormalised
  // image loses take the carpet's whole segment with them: measured 0.89
  // and 0.07.
  FloorSegmentationOptions segments = defaults, segments_off = off;
  segments.segment_support_log_odds = segments_off.segment_support_log_odds = 1.0;
  const double with_s = FloorIou(*reader, segments), without_s = FloorIou(*reader, segments_off);
  std::printf("[ floor ] the same with segment support: IoU %.3f normalised, %.3f not\n", with_s,
              without_s);
  EXPECT_GT(with_s, 0.75);
  EXPECT_GT(with_s, without_s + 0.2);
}

}  // namespace
}  // namespace monofrontier::detector
