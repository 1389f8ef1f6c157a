#pragma once

// The dataset layout MonoFrontier writes and reads: TUM RGB-D's, extended.
//
//   <run>/rgb/<timestamp>.png       8-bit colour
//   <run>/depth/<timestamp>.png     uint16, metres x 5000, 0 = no return
//   <run>/class/<timestamp>.png     uint8 class ids (README "Class ids")
//   <run>/instance/<timestamp>.png  uint16 instance ids
//   <run>/rgb.txt, depth.txt        "timestamp path" per frame, '#' comments
//   <run>/groundtruth.txt           "timestamp tx ty tz qx qy qz qw": camera
//                                   optical frame in the world (TUM)
//   <run>/odometry.txt              the noisy odometry, same format
//   <run>/edges.jsonl               per frame: every visible candidate edge
//   <run>/calibration.yaml          intrinsics, distortion, mount, fps
//   <run>/scenario.yaml             the fully resolved scenario (last file)
//   <run>/topdown.png               the run's plan picture
//
// Timestamps are seconds, written with 6 decimals; file names are the
// timestamp ("0.033333.png"). A run is written into "<run>.partial/" and
// renamed into place when complete: a run directory that exists is whole.
// The reader reads any folder in this layout, including real footage that
// has only rgb.txt, an odometry file and calibration.yaml.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/edge_kind.h"
#include "core/status.h"

namespace monofrontier::dataset {

struct Calibration {
  CameraIntrinsics camera;
  CameraMount mount;
  double fps = 30.0;  // nominal frame rate, Hz
};
std::string CalibrationYaml(const Calibration& calibration);
// Errors say "<path>:<line>:<col>: <field>: ..." like the world loader.
Result<Calibration> ReadCalibration(const std::string& path);

struct StampedPose {
  double t = 0.0;  // seconds
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};
// TUM trajectory text, one "t tx ty tz qx qy qz qw" line per pose.
std::string TumTrajectoryText(const std::vector<StampedPose>& poses);
// `pose` as a TUM trajectory file stores and ReadTumTrajectory reads it back
// (translation and quaternion to 9 decimals, the quaternion normalised): what
// a program reading the written odometry sees. The harness feeds its methods
// this, so that a method run on the exported dataset (`detect`, an external
// method) sees the very poses the built-in one did.
Eigen::Isometry3d AsStored(const Eigen::Isometry3d& pose);
// Parses a TUM trajectory file; errors name "<path>:<line>"; timestamps must
// increase strictly.
Result<std::vector<StampedPose>> ReadTumTrajectory(const std::string& path);
// The pose at time t: exact at a sample, else linear in translation and
// slerp in rotation between the neighbours, when they are at most
// `max_gap_s` apart. The error names the time and the gap.
Result<Eigen::Isometry3d> InterpolatePose(const std::vector<StampedPose>& poses, double t,
                                          double max_gap_s);

// One visible candidate edge of a frame (from the oracle).
struct EdgeRecord {
  int id = 0;
  EdgeKind kind = EdgeKind::kConvexCorner;  // "kind" in edges.jsonl: EdgeKindName
  std::string owner;
  Eigen::Vector2d image_bottom{0, 0};  // pixels
  Eigen::Vector2d image_top{0, 0};     // pixels
  bool frontier = false;
  // The label under the oracle's other label version (oracle::EdgeTruth):
  // scoring counts how many track labels the version changes. Not written
  // to the dataset files (read back as `frontier`).
  bool frontier_alt = false;
  double distance_m = 0.0;             // camera to the edge base on the floor
};

// The buffers of one frame, as the renderer produces them.
struct FrameImages {
  cv::Mat rgb;         // CV_8UC3 BGR
  cv::Mat depth;       // CV_32FC1 metres, 0 = no return
  cv::Mat class_mask;  // CV_8UC1
  cv::Mat instance;    // CV_16UC1
};

// TUM depth: uint16, metres x 5000, 0 = no return (and beyond 13.107 m).
cv::Mat DepthToTum(const cv::Mat& depth_m);
cv::Mat DepthFromTum(const cv::Mat& depth_tum);

// What a DatasetWriter writes.
enum class DatasetContent {
  kFull,   // every file of the layout above
  kRobot,  // only what a robot has: rgb/, rgb.txt, odometry.txt, calibration.yaml
           // (no depth, class, instance, ground truth, edges, plan or scenario)
};

class DatasetWriter {
 public:
  // Starts a run in "<run_dir>.partial" (a stale partial is removed).
  static Result<std::unique_ptr<DatasetWriter>> Begin(const std::string& run_dir,
                                                      const Calibration& calibration,
                                                      DatasetContent content = DatasetContent::kFull);
  ~DatasetWriter();  // an unfinished run's partial directory is left for --resume to redo

  Status AddFrame(double timestamp, const FrameImages& images,
                  const Eigen::Isometry3d& world_from_camera_truth,
                  const Eigen::Isometry3d& world_from_camera_odometry,
                  const std::vector<EdgeRecord>& edges);
  // Writes the text files, topdown.png and scenario.yaml (kFull only), then
  // renames the partial directory to run_dir.
  Status Finish(const std::string& scenario_yaml, const cv::Mat& topdown);

  int frames() const { return static_cast<int>(truth_.size()); }

 private:
  DatasetWriter() = default;
  Status MoveIntoPlace();  // partial directory -> run_dir
  std::string run_dir_, partial_dir_;
  std::vector<StampedPose> truth_, odometry_;
  std::string rgb_txt_, depth_txt_, edges_jsonl_;
  Calibration calibration_;
  DatasetContent content_ = DatasetContent::kFull;
};

// True when `run_dir` is a finished run (it exists: runs are renamed into
// place only when complete).
bool IsCompleteRun(const std::string& run_dir);
std::string TimestampName(double timestamp);  // "0.033333"

struct ReaderOptions {
  // Pose file for the detector's motion, relative to the dataset folder.
  std::string odometry_file = "odometry.txt";
  // Largest gap between odometry samples to interpolate across, seconds.
  double max_odometry_gap_s = 0.1;
  Status Check() const;
};

class DatasetReader {
 public:
  static Result<DatasetReader> Open(const std::string& dir, const ReaderOptions& options = {});

  const Calibration& calibration() const { return calibration_; }
  size_t size() const { return timestamps_.size(); }
  double timestamp(size_t i) const { return timestamps_[i]; }
  const std::string& rgb_path(size_t i) const { return rgb_paths_[i]; }

  // Images; errors name the file. Missing depth/class/instance (real
  // footage) is an error only when asked for.
  Result<cv::Mat> ReadRgb(size_t i) const;
  Result<cv::Mat> ReadDepth(size_t i) const;  // CV_32FC1 metres
  Result<cv::Mat> ReadClass(size_t i) const;
  Result<cv::Mat> ReadInstance(size_t i) const;
  // world_from_camera of the odometry at frame i's timestamp (interpolated).
  Result<Eigen::Isometry3d> Odometry(size_t i) const;
  // Ground truth at frame i when groundtruth.txt exists.
  std::optional<Eigen::Isometry3d> GroundTruth(size_t i) const;
  // The oracle's edges of frame i (empty without edges.jsonl).
  const std::vector<EdgeRecord>& Edges(size_t i) const;
  bool has_edges() const { return !edges_.empty(); }

 private:
  std::string dir_;
  ReaderOptions options_;
  Calibration calibration_;
  std::vector<double> timestamps_;
  std::vector<std::string> rgb_paths_, depth_paths_;  // absolute
  std::vector<StampedPose> odometry_, truth_;
  std::vector<std::vector<EdgeRecord>> edges_;
};

}  // namespace monofrontier::dataset
