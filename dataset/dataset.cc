#include "dataset/dataset.h"

#include <yaml-cpp/yaml.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/files.h"
#include "core/text.h"
#include "core/yaml_fields.h"

namespace monofrontier::dataset {
namespace fs = std::filesystem;
namespace {

constexpr double kDegToRad = M_PI / 180.0;
// rgb.txt, depth.txt and pose files: 64 MiB is over 500 000 lines.
constexpr size_t kMaxListBytes = size_t{64} << 20;
constexpr size_t kMaxCalibrationBytes = size_t{1} << 20;
// edges.jsonl: every visible candidate edge of every frame.
constexpr size_t kMaxEdgesBytes = size_t{512} << 20;

std::string FormatDouble(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

// One value as PoseLine writes it and the reader parses it back.
double StoredValue(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9f", v);
  return std::strtod(buf, nullptr);
}

std::string PoseLine(const StampedPose& p) {
  const Eigen::Quaterniond q(p.pose.linear());
  const Eigen::Vector3d t = p.pose.translation();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", p.t, t.x(), t.y(),
                t.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

nlohmann::json EdgeJson(const EdgeRecord& e) {
  return nlohmann::json{{"id", e.id},
                        {"kind", EdgeKindName(e.kind)},
                        {"owner", e.owner},
                        {"image", {{e.image_bottom.x(), e.image_bottom.y()},
                                   {e.image_top.x(), e.image_top.y()}}},
                        {"label", e.frontier ? "frontier" : "non_frontier"},
                        {"distance_m", e.distance_m}};
}

// Lines of a "timestamp path" list (rgb.txt, depth.txt), comments skipped.
Status ReadFileList(const std::string& path, std::vector<double>* timestamps,
                    std::vector<std::string>* files) {
  MF_ASSIGN_OR_RETURN(auto text, ReadFile(path, kMaxListBytes));  // the error gives the system's reason
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t = 0.0;
    std::string stamp, file;
    if (!(ss >> stamp >> file) || !ParseDecimal(stamp, &t)) {
      return Error{path + ":" + std::to_string(number) + ": expected 'timestamp path', got '" +
                   line + "'"};
    }
    if (!timestamps->empty() && !(t > timestamps->back())) {
      return Error{path + ":" + std::to_string(number) + ": timestamp " + FormatDouble(t, 6) +
                   " is not after the previous one (" + FormatDouble(timestamps->back(), 6) +
                   "); frames must be in time order"};
    }
    timestamps->push_back(t);
    files->push_back(file);
  }
  return Status::Ok();
}

Result<cv::Mat> ReadImage(const std::string& path, int flags, int expected_type,
                          const CameraIntrinsics& camera) {
  MF_ASSIGN_OR_RETURN(cv::Mat image, ReadImageFile(path, flags));
  if (expected_type >= 0 && image.type() != expected_type) {
    return Error{"image " + path + " has the wrong pixel type for its folder"};
  }
  if (image.cols != camera.width || image.rows != camera.height) {
    return Error{"image " + path + " is " + std::to_string(image.cols) + "x" +
                 std::to_string(image.rows) + " but calibration.yaml says " +
                 std::to_string(camera.width) + "x" + std::to_string(camera.height)};
  }
  return image;
}

std::string SiblingImage(const std::string& dir, const std::string& folder, double t) {
  return (fs::path(dir) / folder / (TimestampName(t) + ".png")).string();
}

}  // namespace

std::string TimestampName(double timestamp) { return FormatDouble(timestamp, 6); }

std::string CalibrationYaml(const Calibration& c) {
  YAML::Emitter y;
  y.SetDoublePrecision(12);
  y << YAML::BeginMap;
  y << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "width" << YAML::Value << c.camera.width;
  y << YAML::Key << "height" << YAML::Value << c.camera.height;
  y << YAML::Key << "fx" << YAML::Value << c.camera.fx;
  y << YAML::Key << "fy" << YAML::Value << c.camera.fy;
  y << YAML::Key << "cx" << YAML::Value << c.camera.cx;
  y << YAML::Key << "cy" << YAML::Value << c.camera.cy;
  const Distortion& d = c.camera.distortion;
  y << YAML::Key << "distortion" << YAML::Value << YAML::Flow << YAML::BeginSeq << d.k1 << d.k2
    << d.p1 << d.p2 << d.k3 << YAML::EndSeq;
  y << YAML::EndMap;
  y << YAML::Key << "mount" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "height" << YAML::Value << c.mount.height;
  y << YAML::Key << "forward" << YAML::Value << c.mount.forward;
  y << YAML::Key << "pitch_deg" << YAML::Value << c.mount.pitch / kDegToRad;
  y << YAML::Key << "robot_radius" << YAML::Value << c.mount.robot_radius;
  y << YAML::EndMap;
  y << YAML::Key << "fps" << YAML::Value << c.fps;
  y << YAML::EndMap;
  return "# MonoFrontier calibration: pinhole + Brown distortion (k1 k2 p1 p2 k3,\n"
         "# OpenCV order), camera mount on the robot base (metres, degrees).\n" +
         std::string(y.c_str()) + "\n";
}

Result<Calibration> ReadCalibration(const std::string& path) {
  MF_ASSIGN_OR_RETURN(auto text, ReadFile(path, kMaxCalibrationBytes));
  MF_ASSIGN_OR_RETURN(const YAML::Node root,
                      yaml_fields::ParseSingleDocument(
                          text, path, kMaxCalibrationBytes,
                          "empty document (expected a map with 'camera')",
                          "more than one YAML document (a calibration file holds exactly one)"));
  if (!root.IsMap()) return Error{path + ":1:1: calibration: must be a map with 'camera'"};
  const yaml_fields::Source source(path);
  yaml_fields::MapFields top, camera, mount;
  MF_RETURN_IF_ERROR(yaml_fields::MapFields::Open(source, root, "", {"camera", "mount", "fps"},
                                                  &top));
  if (!top.Has("camera") || top.Value("camera").IsNull()) return top.Missing("camera");
  MF_RETURN_IF_ERROR(yaml_fields::MapFields::Open(
      source, top.Value("camera"), "camera",
      {"width", "height", "fx", "fy", "cx", "cy", "distortion"}, &camera, top.MarkOf("camera")));
  Calibration c;
  double width = c.camera.width, height = c.camera.height;
  constexpr bool kRequired = true;
  MF_RETURN_IF_ERROR(camera.Number("width", &width, yaml_fields::Bound::Any(), kRequired));
  MF_RETURN_IF_ERROR(camera.Number("height", &height, yaml_fields::Bound::Any(), kRequired));
  MF_RETURN_IF_ERROR(camera.Number("fx", &c.camera.fx, yaml_fields::Bound::Any(), kRequired));
  MF_RETURN_IF_ERROR(camera.Number("fy", &c.camera.fy, yaml_fields::Bound::Any(), kRequired));
  MF_RETURN_IF_ERROR(camera.Number("cx", &c.camera.cx, yaml_fields::Bound::Any(), kRequired));
  MF_RETURN_IF_ERROR(camera.Number("cy", &c.camera.cy, yaml_fields::Bound::Any(), kRequired));
  if (width != std::floor(width) || height != std::floor(height) || width < 1 || height < 1 ||
      width > 8192 || height > 8192) {
    return Error{yaml_fields::Position(source, camera.mark()) +
                 ": camera.width, camera.height: must be whole pixels in 1..8192"};
  }
  c.camera.width = static_cast<int>(width);
  c.camera.height = static_cast<int>(height);
  if (camera.Has("distortion")) {
    const YAML::Node& d = camera.Value("distortion");
    const std::string field = camera.Path("distortion");
    if (!d.IsSequence() || d.size() != 5) {
      return yaml_fields::MakeError(source, camera.MarkOf("distortion"), field,
                                    "must be a list of 5 numbers [k1, k2, p1, p2, k3]");
    }
    double k[5];
    for (size_t i = 0; i < 5; ++i) {
      MF_RETURN_IF_ERROR(
          yaml_fields::ReadNumber(source, d[i], field + "[" + std::to_string(i) + "]", &k[i]));
    }
    c.camera.distortion = Distortion{k[0], k[1], k[2], k[3], k[4]};
  }
  const Status camera_ok = c.camera.Check();
  if (!camera_ok.ok()) {
    return Error{yaml_fields::Position(source, camera.mark()) + ": " + camera_ok.error().message};
  }
  if (top.Has("mount")) {
    MF_RETURN_IF_ERROR(yaml_fields::MapFields::Open(
        source, top.Value("mount"), "mount", {"height", "forward", "pitch_deg", "robot_radius"},
        &mount, top.MarkOf("mount")));
    double pitch_deg = 0.0;
    MF_RETURN_IF_ERROR(mount.Number("height", &c.mount.height));
    MF_RETURN_IF_ERROR(mount.Number("forward", &c.mount.forward));
    MF_RETURN_IF_ERROR(mount.Number("pitch_deg", &pitch_deg));
    MF_RETURN_IF_ERROR(mount.Number("robot_radius", &c.mount.robot_radius));
    c.mount.pitch = pitch_deg * kDegToRad;
    const Status mount_ok = c.mount.Check();
    if (!mount_ok.ok()) {
      return Error{yaml_fields::Position(source, mount.mark()) + ": " + mount_ok.error().message};
    }
  }
  MF_RETURN_IF_ERROR(top.Number("fps", &c.fps, yaml_fields::Bound::Positive()));
  return c;
}

Eigen::Isometry3d AsStored(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d t = pose.translation();
  const Eigen::Quaterniond stored(StoredValue(q.w()), StoredValue(q.x()), StoredValue(q.y()),
                                  StoredValue(q.z()));
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = Eigen::Vector3d(StoredValue(t.x()), StoredValue(t.y()), StoredValue(t.z()));
  out.linear() = stored.normalized().toRotationMatrix();
  return out;
}

std::string TumTrajectoryText(const std::vector<StampedPose>& poses) {
  std::string out = "# timestamp tx ty tz qx qy qz qw\n";
  for (const StampedPose& p : poses) out += PoseLine(p);
  return out;
}

Result<std::vector<StampedPose>> ReadTumTrajectory(const std::string& path) {
  MF_ASSIGN_OR_RETURN(auto text, ReadFile(path, kMaxListBytes));
  std::istringstream in(text);
  std::vector<StampedPose> poses;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double v[8];
    std::string token;
    for (double& x : v) {
      if (!(ss >> token) || !ParseDecimal(token, &x)) {
        return Error{path + ":" + std::to_string(number) +
                     ": expected 'timestamp tx ty tz qx qy qz qw', got '" + line + "'"};
      }
    }
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      return Error{path + ":" + std::to_string(number) + ": quaternion is not unit (norm " +
                   FormatDouble(q.norm(), 6) + ")"};
    }
    if (!poses.empty() && !(v[0] > poses.back().t)) {
      return Error{path + ":" + std::to_string(number) + ": timestamp " + FormatDouble(v[0], 6) +
                   " is not after the previous one (" + FormatDouble(poses.back().t, 6) + ")"};
    }
    StampedPose p;
    p.t = v[0];
    p.pose.linear() = q.normalized().toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    poses.push_back(p);
  }
  if (poses.empty()) return Error{path + ": no poses"};
  return poses;
}

Result<Eigen::Isometry3d> InterpolatePose(const std::vector<StampedPose>& poses, double t,
                                          double max_gap_s) {
  if (poses.empty()) return Error{"no odometry poses"};
  const auto after = std::lower_bound(poses.begin(), poses.end(), t,
                                      [](const StampedPose& p, double x) { return p.t < x; });
  if (after != poses.end() && after->t == t) return after->pose;
  if (after == poses.begin() || after == poses.end()) {
    return Error{"odometry does not cover time " + FormatDouble(t, 6) + " s (it spans " +
                 FormatDouble(poses.front().t, 6) + " to " + FormatDouble(poses.back().t, 6) +
                 " s)"};
  }
  const StampedPose& a = *(after - 1);
  const StampedPose& b = *after;
  if (b.t - a.t > max_gap_s + 1e-9) {  // 1 ns slack for decimal timestamps
    return Error{"odometry has a gap of " + FormatDouble(b.t - a.t, 3) + " s around time " +
                 FormatDouble(t, 6) + " s, more than the " + FormatDouble(max_gap_s, 3) +
                 " s that may be interpolated"};
  }
  const double s = (t - a.t) / (b.t - a.t);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(a.pose.linear())
                     .slerp(s, Eigen::Quaterniond(b.pose.linear()))
                     .toRotationMatrix();
  out.translation() = (1.0 - s) * a.pose.translation() + s * b.pose.translation();
  return out;
}

cv::Mat DepthToTum(const cv::Mat& depth) {
  cv::Mat out(depth.size(), CV_16UC1);
  for (int r = 0; r < depth.rows; ++r) {
    const float* in = depth.ptr<float>(r);
    uint16_t* o = out.ptr<uint16_t>(r);
    for (int c = 0; c < depth.cols; ++c) {
      const double scaled = std::round(static_cast<double>(in[c]) * 5000.0);
      o[c] = (scaled <= 0.0 || scaled > 65535.0) ? 0 : static_cast<uint16_t>(scaled);
    }
  }
  return out;
}

cv::Mat DepthFromTum(const cv::Mat& depth_tum) {
  cv::Mat out;
  depth_tum.convertTo(out, CV_32FC1, 1.0 / 5000.0);
  return out;
}

Result<std::unique_ptr<DatasetWriter>> DatasetWriter::Begin(const std::string& run_dir,
                                                            const Calibration& calibration,
                                                            DatasetContent content) {
  std::unique_ptr<DatasetWriter> w(new DatasetWriter());
  w->run_dir_ = run_dir;
  w->partial_dir_ = run_dir + ".partial";
  w->calibration_ = calibration;
  w->content_ = content;
  std::error_code ec;
  fs::remove_all(w->partial_dir_, ec);
  const bool full = content == DatasetContent::kFull;
  for (const char* sub : {"rgb", "depth", "class", "instance"}) {
    if (!full && std::string(sub) != "rgb") continue;
    MF_RETURN_IF_ERROR(MakeDirs((fs::path(w->partial_dir_) / sub).string()));
  }
  w->rgb_txt_ = "# color images\n# timestamp filename\n";
  w->depth_txt_ = "# depth maps, uint16 metres x 5000\n# timestamp filename\n";
  return w;
}

DatasetWriter::~DatasetWriter() = default;

Status DatasetWriter::AddFrame(double timestamp, const FrameImages& images,
                               const Eigen::Isometry3d& truth, const Eigen::Isometry3d& odometry,
                               const std::vector<EdgeRecord>& edges) {
  if (!truth_.empty() && !(timestamp > truth_.back().t)) {
    return Error{"dataset: frame timestamps must increase"};
  }
  const std::string name = TimestampName(timestamp) + ".png";
  const fs::path dir(partial_dir_);
  MF_RETURN_IF_ERROR(WriteImageAtomic((dir / "rgb" / name).string(), images.rgb));
  rgb_txt_ += TimestampName(timestamp) + " rgb/" + name + "\n";
  odometry_.push_back({timestamp, odometry});
  if (content_ == DatasetContent::kRobot) {
    truth_.push_back({timestamp, truth});  // counts the frames; never written
    return Status::Ok();
  }
  MF_RETURN_IF_ERROR(WriteImageAtomic((dir / "depth" / name).string(), DepthToTum(images.depth)));
  MF_RETURN_IF_ERROR(WriteImageAtomic((dir / "class" / name).string(), images.class_mask));
  MF_RETURN_IF_ERROR(WriteImageAtomic((dir / "instance" / name).string(), images.instance));
  depth_txt_ += TimestampName(timestamp) + " depth/" + name + "\n";
  nlohmann::json line{{"frame", static_cast<int>(truth_.size())},
                      {"timestamp", std::stod(TimestampName(timestamp))}};
  nlohmann::json list = nlohmann::json::array();
  for (const EdgeRecord& e : edges) list.push_back(EdgeJson(e));
  line["edges"] = std::move(list);
  edges_jsonl_ += line.dump() + "\n";
  truth_.push_back({timestamp, truth});
  return Status::Ok();
}

Status DatasetWriter::Finish(const std::string& scenario_yaml, const cv::Mat& topdown) {
  const fs::path dir(partial_dir_);
  MF_RETURN_IF_ERROR(WriteFileAtomic((dir / "rgb.txt").string(), rgb_txt_));
  if (content_ == DatasetContent::kRobot) {
    MF_RETURN_IF_ERROR(
        WriteFileAtomic((dir / "odometry.txt").string(), TumTrajectoryText(odometry_)));
    MF_RETURN_IF_ERROR(
        WriteFileAtomic((dir / "calibration.yaml").string(), CalibrationYaml(calibration_)));
    return MoveIntoPlace();
  }
  MF_RETURN_IF_ERROR(WriteFileAtomic((dir / "depth.txt").string(), depth_txt_));
  MF_RETURN_IF_ERROR(WriteFileAtomic((dir / "groundtruth.txt").string(), TumTrajectoryText(truth_)));
  MF_RETURN_IF_ERROR(WriteFileAtomic((dir / "odometry.txt").string(), TumTrajectoryText(odometry_)));
  MF_RETURN_IF_ERROR(WriteFileAtomic((dir / "edges.jsonl").string(), edges_jsonl_));
  MF_RETURN_IF_ERROR(
      WriteFileAtomic((dir / "calibration.yaml").string(), CalibrationYaml(calibration_)));
  if (!topdown.empty()) MF_RETURN_IF_ERROR(WriteImageAtomic((dir / "topdown.png").string(), topdown));
  MF_RETURN_IF_ERROR(WriteFileAtomic((dir / "scenario.yaml").string(), scenario_yaml));
  return MoveIntoPlace();
}

Status DatasetWriter::MoveIntoPlace() {
  std::error_code ec;
  fs::remove_all(run_dir_, ec);  // an older complete run being regenerated
  fs::rename(partial_dir_, run_dir_, ec);
  if (ec) return Error{"cannot move " + partial_dir_ + " to " + run_dir_ + ": " + ec.message()};
  return Status::Ok();
}

bool IsCompleteRun(const std::string& run_dir) {
  std::error_code ec;
  return fs::is_directory(run_dir, ec) && fs::exists(fs::path(run_dir) / "scenario.yaml", ec);
}

Status ReaderOptions::Check() const {
  if (odometry_file.empty()) return Error{"odometry file: must not be empty"};
  if (!(max_odometry_gap_s > 0.0)) return Error{"max odometry gap: must be > 0 s"};
  return Status::Ok();
}

Result<DatasetReader> DatasetReader::Open(const std::string& dir, const ReaderOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  DatasetReader r;
  r.dir_ = dir;
  r.options_ = options;
  const fs::path root(dir);
  if (!fs::is_directory(root)) return Error{"dataset " + dir + ": not a directory"};
  MF_ASSIGN_OR_RETURN(auto calibration, ReadCalibration((root / "calibration.yaml").string()));
  r.calibration_ = calibration;
  std::vector<std::string> files;
  MF_RETURN_IF_ERROR(ReadFileList((root / "rgb.txt").string(), &r.timestamps_, &files));
  if (r.timestamps_.empty()) return Error{(root / "rgb.txt").string() + ": no frames"};
  for (const std::string& f : files) r.rgb_paths_.push_back((root / f).string());
  const fs::path odometry_path = root / options.odometry_file;
  MF_ASSIGN_OR_RETURN(auto odometry, ReadTumTrajectory(odometry_path.string()));
  r.odometry_ = odometry;
  if (fs::exists(root / "groundtruth.txt")) {
    MF_ASSIGN_OR_RETURN(auto truth, ReadTumTrajectory((root / "groundtruth.txt").string()));
    r.truth_ = truth;
  }
  if (fs::exists(root / "edges.jsonl")) {
    MF_ASSIGN_OR_RETURN(const std::string edges_text,
                        ReadFile((root / "edges.jsonl").string(), kMaxEdgesBytes));
    std::istringstream in(edges_text);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.empty()) continue;
      MF_RETURN_IF_ERROR(
          CheckJsonDepth(line, (root / "edges.jsonl").string() + ":" + std::to_string(number)));
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.contains("edges") || !j["edges"].is_array()) {
        return Error{(root / "edges.jsonl").string() + ":" + std::to_string(number) +
                     ": not a JSON object with an 'edges' list"};
      }
      std::vector<EdgeRecord> edges;
      for (const nlohmann::json& e : j["edges"]) {
        try {
          EdgeRecord rec;
          rec.id = e.at("id").get<int>();
          const std::string kind = e.at("kind").get<std::string>();
          const std::optional<EdgeKind> parsed = ParseEdgeKind(kind);
          if (!parsed) {
            return Error{(root / "edges.jsonl").string() + ":" + std::to_string(number) +
                         ": malformed edge: unknown kind \"" + kind + "\""};
          }
          rec.kind = *parsed;
          rec.owner = e.value("owner", "");
          rec.image_bottom = {e.at("image")[0][0].get<double>(), e.at("image")[0][1].get<double>()};
          rec.image_top = {e.at("image")[1][0].get<double>(), e.at("image")[1][1].get<double>()};
          rec.frontier = e.at("label").get<std::string>() == "frontier";
          rec.distance_m = e.at("distance_m").get<double>();
          edges.push_back(rec);
        } catch (const nlohmann::json::exception& ex) {
          return Error{(root / "edges.jsonl").string() + ":" + std::to_string(number) +
                       ": malformed edge: " + ex.what()};
        }
      }
      r.edges_.push_back(std::move(edges));
    }
    if (r.edges_.size() != r.timestamps_.size()) {
      return Error{(root / "edges.jsonl").string() + ": " + std::to_string(r.edges_.size()) +
                   " frames but rgb.txt lists " + std::to_string(r.timestamps_.size())};
    }
  }
  return r;
}

Result<cv::Mat> DatasetReader::ReadRgb(size_t i) const {
  return ReadImage(rgb_paths_.at(i), cv::IMREAD_COLOR, CV_8UC3, calibration_.camera);
}

Result<cv::Mat> DatasetReader::ReadDepth(size_t i) const {
  MF_ASSIGN_OR_RETURN(auto d, ReadImage(SiblingImage(dir_, "depth", timestamps_.at(i)),
                                        cv::IMREAD_UNCHANGED, CV_16UC1, calibration_.camera));
  return DepthFromTum(d);
}

Result<cv::Mat> DatasetReader::ReadClass(size_t i) const {
  return ReadImage(SiblingImage(dir_, "class", timestamps_.at(i)), cv::IMREAD_UNCHANGED, CV_8UC1,
                   calibration_.camera);
}

Result<cv::Mat> DatasetReader::ReadInstance(size_t i) const {
  return ReadImage(SiblingImage(dir_, "instance", timestamps_.at(i)), cv::IMREAD_UNCHANGED,
                   CV_16UC1, calibration_.camera);
}

Result<Eigen::Isometry3d> DatasetReader::Odometry(size_t i) const {
  auto pose = InterpolatePose(odometry_, timestamps_.at(i), options_.max_odometry_gap_s);
  if (!pose.ok()) {
    return Error{rgb_paths_[i] + ": " + pose.error().message};
  }
  return pose;
}

std::optional<Eigen::Isometry3d> DatasetReader::GroundTruth(size_t i) const {
  if (truth_.empty()) return std::nullopt;
  auto pose = InterpolatePose(truth_, timestamps_.at(i), options_.max_odometry_gap_s);
  if (!pose.ok()) return std::nullopt;
  return *pose;
}

const std::vector<EdgeRecord>& DatasetReader::Edges(size_t i) const {
  static const std::vector<EdgeRecord> kNone;
  return edges_.empty() ? kNone : edges_.at(i);
}

}  // namespace monofrontier::dataset
