#include "dataset/dataset.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tests/test_util.h"

namespace monofrontier::dataset {
namespace {

namespace fs = std::filesystem;

void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

Eigen::Isometry3d PoseAt(double x, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, 0.5, 0.3);
  return p;
}

FrameImages MakeImages(int w, int h, int seed) {
  FrameImages f;
  f.rgb = cv::Mat(h, w, CV_8UC3);
  cv::RNG rng(static_cast<uint64_t>(seed) + 1);
  rng.fill(f.rgb, cv::RNG::UNIFORM, 0, 256);
  f.depth = cv::Mat(h, w, CV_32FC1, cv::Scalar(1.2345f + seed));
  f.depth.at<float>(0, 0) = 0.0f;    // no return
  f.depth.at<float>(0, 1) = 20.0f;   // beyond TUM's range
  f.class_mask = cv::Mat(h, w, CV_8UC1, cv::Scalar(2));
  f.instance = cv::Mat(h, w, CV_16UC1, cv::Scalar(300 + seed));
  return f;
}

TEST(DatasetWriter, RoundTripsThroughTheReader) {
  testing::TempDir tmp;
  Calibration cal;
  cal.camera.width = 32;
  cal.camera.height = 24;
  cal.camera.fx = cal.camera.fy = 26.25;
  cal.camera.cx = 15.5;
  cal.camera.cy = 11.5;
  cal.camera.distortion.k1 = -0.1;
  cal.mount.pitch = 5.0 * M_PI / 180.0;
  const std::string run = tmp.File("runs/r0");
  auto writer = DatasetWriter::Begin(run, cal);
  ASSERT_TRUE(writer.ok()) << writer.error().message;
  EdgeRecord edge;
  edge.id = 7;
  edge.kind = EdgeKind::kConvexCorner;
  edge.owner = "walls[1]";
  edge.image_bottom = {10.25, 23.0};
  edge.image_top = {10.5, 1.0};
  edge.frontier = true;
  edge.distance_m = 2.5;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE((*writer)->AddFrame(i / 30.0, MakeImages(32, 24, i), PoseAt(i * 0.01, 0.1 * i),
                                    PoseAt(i * 0.011, 0.1 * i), i == 1 ? std::vector{edge}
                                                                        : std::vector<EdgeRecord>{})
                    .ok());
  }
  // Not visible before Finish: the run appears whole or not at all.
  EXPECT_FALSE(IsCompleteRun(run));
  EXPECT_TRUE(fs::exists(run + ".partial/rgb/0.033333.png"));
  ASSERT_TRUE((*writer)->Finish("name: r0\n", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3))).ok());
  EXPECT_TRUE(IsCompleteRun(run));
  EXPECT_FALSE(fs::exists(run + ".partial"));

  auto reader = DatasetReader::Open(run);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  ASSERT_EQ(reader->size(), 3u);
  EXPECT_DOUBLE_EQ(reader->timestamp(1), 0.033333);
  EXPECT_EQ(reader->calibration().camera.width, 32);
  EXPECT_DOUBLE_EQ(reader->calibration().camera.distortion.k1, -0.1);
  EXPECT_NEAR(reader->calibration().mount.pitch, 5.0 * M_PI / 180.0, 1e-12);
  const FrameImages expected = MakeImages(32, 24, 2);
  auto rgb = reader->ReadRgb(2);
  ASSERT_TRUE(rgb.ok()) << rgb.error().message;
  EXPECT_EQ(cv::norm(*rgb, expected.rgb, cv::NORM_INF), 0.0);
  auto depth = reader->ReadDepth(2);
  ASSERT_TRUE(depth.ok());
  EXPECT_NEAR(depth->at<float>(5, 5), 3.2345f, 1e-4);  // quantised to 0.2 mm
  EXPECT_EQ(depth->at<float>(0, 0), 0.0f);
  EXPECT_EQ(depth->at<float>(0, 1), 0.0f);
  EXPECT_EQ(reader->ReadInstance(2)->at<uint16_t>(3, 3), 302);
  EXPECT_EQ(reader->ReadClass(0)->at<uint8_t>(3, 3), 2);
  auto odom = reader->Odometry(2);
  ASSERT_TRUE(odom.ok());
  EXPECT_TRUE(odom->isApprox(PoseAt(0.022, 0.2), 1e-8));
  ASSERT_TRUE(reader->GroundTruth(1).has_value());
  EXPECT_TRUE(reader->GroundTruth(1)->isApprox(PoseAt(0.01, 0.1), 1e-8));
  ASSERT_EQ(reader->Edges(1).size(), 1u);
  EXPECT_EQ(reader->Edges(1)[0].id, 7);
  EXPECT_EQ(reader->Edges(1)[0].owner, "walls[1]");
  EXPECT_TRUE(reader->Edges(1)[0].frontier);
  EXPECT_DOUBLE_EQ(reader->Edges(1)[0].image_bottom.x(), 10.25);
  EXPECT_TRUE(reader->Edges(0).empty());
}

TEST(DatasetReader, RealFootageNeedsOnlyRgbOdometryAndCalibration) {
  testing::TempDir tmp;
  Calibration cal;
  cal.camera.width = 4;
  cal.camera.height = 3;
  cal.camera.cx = 1.5;
  cal.camera.cy = 1.0;
  WriteText(tmp.File("d/calibration.yaml"), CalibrationYaml(cal));
  WriteText(tmp.File("d/rgb.txt"), "# real camera\n10.0 img/a.png\n10.5 img/b.png\n");
  WriteText(tmp.File("d/odometry.txt"),
            "10.0 0 0 0 0 0 0 1\n10.45 1 0 0 0 0 0 1\n10.55 2 0 0 0 0 0 1\n");
  fs::create_directories(tmp.File("d/img"));
  cv::imwrite(tmp.File("d/img/a.png"), cv::Mat(3, 4, CV_8UC3, cv::Scalar(9, 9, 9)));
  cv::imwrite(tmp.File("d/img/b.png"), cv::Mat(5, 4, CV_8UC3));
  auto reader = DatasetReader::Open(tmp.File("d"));
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  EXPECT_EQ(reader->size(), 2u);
  EXPECT_FALSE(reader->has_edges());
  EXPECT_FALSE(reader->GroundTruth(0).has_value());
  // 10.5 s lies midway between 10.45 and 10.55: interpolated x = 1.5.
  EXPECT_NEAR(reader->Odometry(1)->translation().x(), 1.5, 1e-12);
  EXPECT_TRUE(reader->ReadRgb(0).ok());
  EXPECT_EQ(reader->ReadRgb(1).error().message,
            "image " + tmp.File("d/img/b.png") + " is 4x5 but calibration.yaml says 4x3");
  EXPECT_EQ(reader->ReadDepth(0).error().message,
            "cannot read image " + tmp.File("d/depth/10.000000.png") + " (missing or not an image)");
}

TEST(DatasetReader, BadInputsAreClearErrors) {
  testing::TempDir tmp;
  Calibration cal;
  WriteText(tmp.File("d/calibration.yaml"), CalibrationYaml(cal));
  WriteText(tmp.File("d/rgb.txt"), "1.0 a.png\n0.5 b.png\n");
  WriteText(tmp.File("d/odometry.txt"), "1.0 0 0 0 0 0 0 1\n");
  EXPECT_EQ(DatasetReader::Open(tmp.File("d")).error().message,
            tmp.File("d/rgb.txt") +
                ":2: timestamp 0.500000 is not after the previous one (1.000000); frames must be "
                "in time order");
  WriteText(tmp.File("d/rgb.txt"), "1.0 a.png\n2.0 b.png\n");
  auto reader = DatasetReader::Open(tmp.File("d"));
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->Odometry(1).error().message,
            tmp.File("d/b.png") +
                ": odometry does not cover time 2.000000 s (it spans 1.000000 to 1.000000 s)");
  WriteText(tmp.File("d/odometry.txt"), "1.0 0 0 0 0 0 0 1\n2.5 0 0 0 0 0 0 1\n");
  reader = DatasetReader::Open(tmp.File("d"));
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->Odometry(1).error().message,
            tmp.File("d/b.png") +
                ": odometry has a gap of 1.500 s around time 2.000000 s, more than the 0.100 s "
                "that may be interpolated");
  WriteText(tmp.File("d/odometry.txt"), "1.0 0 0 0 0 0 0 1\n2.0 0 0 zero 0 0 0 1\n");
  EXPECT_EQ(DatasetReader::Open(tmp.File("d")).error().message,
            tmp.File("d/odometry.txt") +
                ":2: expected 'timestamp tx ty tz qx qy qz qw', got '2.0 0 0 zero 0 0 0 1'");
  WriteText(tmp.File("d/odometry.txt"), "1.0 0 0 0 0 0 0 2\n");
  EXPECT_EQ(DatasetReader::Open(tmp.File("d")).error().message,
            tmp.File("d/odometry.txt") + ":1: quaternion is not unit (norm 2.000000)");
  EXPECT_EQ(DatasetReader::Open(tmp.File("nothing")).error().message,
            "dataset " + tmp.File("nothing") + ": not a directory");
}

// Each file error gives the system's reason (errno), not "No such file or
// directory" for every failure.
TEST(DatasetReader, FileErrorsGiveTheSystemsReason) {
  testing::TempDir tmp;
  WriteText(tmp.File("plain.txt"), "a regular file\n");
  const std::string under_file = tmp.File("plain.txt") + "/odometry.txt";  // ENOTDIR
  EXPECT_EQ(ReadTumTrajectory(under_file).error().message,
            "cannot read " + under_file + ": Not a directory");
  EXPECT_EQ(ReadCalibration(tmp.File("plain.txt") + "/calibration.yaml").error().message,
            "cannot read " + tmp.File("plain.txt") + "/calibration.yaml: Not a directory");
  EXPECT_EQ(ReadTumTrajectory(tmp.File("missing.txt")).error().message,
            "cannot read " + tmp.File("missing.txt") + ": No such file or directory");
  EXPECT_EQ(ReadCalibration(tmp.path()).error().message,
            "cannot read " + tmp.path() + ": Is a directory");
  // A directory where the frame list belongs.
  WriteText(tmp.File("d/calibration.yaml"), CalibrationYaml(Calibration{}));
  fs::create_directories(tmp.File("d/rgb.txt"));
  EXPECT_EQ(DatasetReader::Open(tmp.File("d")).error().message,
            "cannot read " + tmp.File("d/rgb.txt") + ": Is a directory");
}

TEST(ReadCalibration, ErrorsNameLineAndField) {
  testing::TempDir tmp;
  const std::string size = "  width: 640\n  height: 480\n";
  const std::string centre = "  cx: 320\n  cy: 240\n";
  WriteText(tmp.File("c.yaml"), "camera:\n  width: 640\n  fx: abc\n");
  EXPECT_EQ(ReadCalibration(tmp.File("c.yaml")).error().message,
            tmp.File("c.yaml") + ":2:3: camera.height: missing (required)");
  WriteText(tmp.File("c.yaml"), "camera:\n" + size + "  fx: abc\n  fy: 525\n" + centre);
  EXPECT_EQ(ReadCalibration(tmp.File("c.yaml")).error().message,
            tmp.File("c.yaml") + ":4:7: camera.fx: must be a number, got 'abc'");
  WriteText(tmp.File("c.yaml"), "camera:\n" + size + "  fx: -5\n  fy: 525\n" + centre);
  EXPECT_EQ(ReadCalibration(tmp.File("c.yaml")).error().message,
            tmp.File("c.yaml") + ":2:3: camera focal length: fx and fy must be > 0, got -5, 525");
  WriteText(tmp.File("c.yaml"),
            "camera:\n  distortion: [1, 2]\n" + size + "  fx: 5\n  fy: 525\n" + centre);
  EXPECT_EQ(ReadCalibration(tmp.File("c.yaml")).error().message,
            tmp.File("c.yaml") +
                ":2:15: camera.distortion: must be a list of 5 numbers [k1, k2, p1, p2, k3]");
  WriteText(tmp.File("c.yaml"), "mount: {}\n");
  EXPECT_EQ(ReadCalibration(tmp.File("c.yaml")).error().message,
            tmp.File("c.yaml") + ":1:1: camera: missing (required)");
}

TEST(InterpolatePose, SlerpsRotationBetweenSamples) {
  std::vector<StampedPose> poses = {{0.0, PoseAt(0, 0)}, {1.0, PoseAt(1, 1.0)}};
  auto mid = InterpolatePose(poses, 0.25, 2.0);
  ASSERT_TRUE(mid.ok());
  EXPECT_NEAR(Eigen::AngleAxisd(mid->linear()).angle(), 0.25, 1e-12);
  EXPECT_NEAR(mid->translation().x(), 0.25, 1e-12);
  // Degenerate: exactly on a sample needs no neighbour.
  EXPECT_TRUE(InterpolatePose({{3.0, PoseAt(0, 0)}}, 3.0, 0.1).ok());
}

TEST(DepthToTum, QuantisesAndClamps) {
  cv::Mat d(1, 4, CV_32FC1);
  d.at<float>(0) = 1.0f;
  d.at<float>(1) = 0.0f;
  d.at<float>(2) = 13.107f;
  d.at<float>(3) = 13.2f;
  const cv::Mat t = DepthToTum(d);
  EXPECT_EQ(t.at<uint16_t>(0), 5000);
  EXPECT_EQ(t.at<uint16_t>(1), 0);
  EXPECT_EQ(t.at<uint16_t>(2), 65535);
  EXPECT_EQ(t.at<uint16_t>(3), 0);
}

}  // namespace
}  // namespace monofrontier::dataset
