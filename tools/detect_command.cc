#include "tools/detect_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <numeric>
#include <nlohmann/json.hpp>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/files.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "dataset/dataset.h"
#include "detector/crf.h"
#include "detector/crf_model.h"
#include "detector/crf_training.h"
#include "detector/observations.h"
#include "detector/overlay.h"
#include "harness/harness.h"
#include "scenarios/scenario.h"
#include "scoring/tracks_file.h"
#include "tools/dataset_command.h"
#include "training/training.h"

namespace monofrontier::tools {
namespace fs = std::filesystem;
namespace {

// Frames from any of the three sources, with their odometry.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual size_t size() const = 0;
  virtual double timestamp(size_t i) const = 0;
  virtual Result<cv::Mat> Image(size_t i) = 0;
  virtual Result<Eigen::Isometry3d> Pose(size_t i) const = 0;
  virtual std::string Name(size_t i) const = 0;
  dataset::Calibration calibration;
};

class DatasetSource final : public FrameSource {
 public:
  explicit DatasetSource(dataset::DatasetReader reader) : reader_(std::move(reader)) {
    calibration = reader_.calibration();
  }
  size_t size() const override { return reader_.size(); }
  double timestamp(size_t i) const override { return reader_.timestamp(i); }
  Result<cv::Mat> Image(size_t i) override { return reader_.ReadRgb(i); }
  Result<Eigen::Isometry3d> Pose(size_t i) const override { return reader_.Odometry(i); }
  std::string Name(size_t i) const override { return reader_.rgb_path(i); }
  const dataset::DatasetReader& reader() const { return reader_; }

 private:
  dataset::DatasetReader reader_;
};

// Video files and image lists share the odometry file and calibration.
class StreamSource final : public FrameSource {
 public:
  static Result<std::unique_ptr<StreamSource>> Open(const DetectCommandOptions& o) {
    std::unique_ptr<StreamSource> s(new StreamSource());
    MF_ASSIGN_OR_RETURN(auto calibration, dataset::ReadCalibration(o.calibration));
    s->calibration = calibration;
    MF_ASSIGN_OR_RETURN(auto poses, dataset::ReadTumTrajectory(o.odometry));
    s->poses_ = poses;
    s->max_gap_ = o.max_odometry_gap_s;
    const double fps = o.fps > 0 ? o.fps : s->calibration.fps;
    if (!o.video.empty()) {
      s->video_.open(o.video);
      if (!s->video_.isOpened()) return Error{"cannot open video " + o.video};
      const double count = s->video_.get(cv::CAP_PROP_FRAME_COUNT);
      if (!(count >= 1)) return Error{"video " + o.video + ": no frames"};
      if (count > static_cast<double>(scenarios::kDefaultMaxFramesPerRun)) {
        return Error{"video " + o.video + ": " + FormatOptionValue(count) +
                     " frames, more than the limit of " +
                     std::to_string(scenarios::kDefaultMaxFramesPerRun) + " per run"};
      }
      const int n = static_cast<int>(count);
      for (int i = 0; i < n; ++i) {
        s->timestamps_.push_back(s->poses_.front().t + i / fps);
        s->names_.push_back(o.video + "#" + std::to_string(i));
      }
    } else {
      std::vector<cv::String> files;
      const fs::path folder = fs::path(o.images).parent_path();
      std::error_code ec;
      if (!folder.empty() && !fs::is_directory(folder, ec)) {
        return Error{"--images " + o.images + ": no folder " + folder.string()};
      }
      try {
        cv::glob(o.images, files, false);
      } catch (const cv::Exception& e) {
        return Error{"--images " + o.images + ": " + e.err};
      }
      if (files.empty()) return Error{"--images " + o.images + ": no files match"};
      if (files.size() > static_cast<size_t>(scenarios::kDefaultMaxFramesPerRun)) {
        return Error{"--images " + o.images + ": " + std::to_string(files.size()) +
                     " files, more than the limit of " +
                     std::to_string(scenarios::kDefaultMaxFramesPerRun) + " per run"};
      }
      std::sort(files.begin(), files.end());
      // Timestamps from TUM-style names ("1305031102.175304.png"), else fps.
      bool named = true;
      std::vector<double> from_names;
      for (const cv::String& f : files) {
        const std::string stem = fs::path(f).stem().string();
        try {
          size_t used = 0;
          const double t = std::stod(stem, &used);
          if (used != stem.size()) named = false;
          from_names.push_back(t);
        } catch (const std::exception&) {
          named = false;
        }
      }
      for (size_t i = 0; i < files.size(); ++i) {
        s->timestamps_.push_back(named ? from_names[i] : s->poses_.front().t + i / fps);
        s->names_.push_back(files[i]);
        if (i > 0 && !(s->timestamps_[i] > s->timestamps_[i - 1])) {
          return Error{files[i] + ": timestamp " + std::to_string(s->timestamps_[i]) +
                       " is not after the previous frame's; frames must be in time order"};
        }
      }
    }
    return s;
  }
  size_t size() const override { return timestamps_.size(); }
  double timestamp(size_t i) const override { return timestamps_[i]; }
  Result<cv::Mat> Image(size_t i) override {
    cv::Mat image;
    if (video_.isOpened()) {
      if (!video_.read(image) || image.empty()) return Error{names_[i] + ": cannot decode frame"};
    } else {
      MF_ASSIGN_OR_RETURN(image, ReadImageFile(names_[i], cv::IMREAD_COLOR));
    }
    if (image.cols != calibration.camera.width || image.rows != calibration.camera.height) {
      return Error{names_[i] + " is " + std::to_string(image.cols) + "x" +
                   std::to_string(image.rows) + " but the calibration says " +
                   std::to_string(calibration.camera.width) + "x" +
                   std::to_string(calibration.camera.height)};
    }
    return image;
  }
  Result<Eigen::Isometry3d> Pose(size_t i) const override {
    auto p = dataset::InterpolatePose(poses_, timestamps_[i], max_gap_);
    if (!p.ok()) return Error{names_[i] + ": " + p.error().message};
    return p;
  }
  std::string Name(size_t i) const override { return names_[i]; }

 private:
  StreamSource() = default;
  cv::VideoCapture video_;
  std::vector<double> timestamps_;
  std::vector<std::string> names_;
  std::vector<dataset::StampedPose> poses_;
  double max_gap_ = 0.1;
};

Result<std::unique_ptr<FrameSource>> OpenSource(const DetectCommandOptions& o) {
  if (!o.dataset.empty()) {
    dataset::ReaderOptions ro;
    if (!o.odometry.empty()) ro.odometry_file = o.odometry;
    ro.max_odometry_gap_s = o.max_odometry_gap_s;
    MF_ASSIGN_OR_RETURN(auto reader, dataset::DatasetReader::Open(o.dataset, ro));
    return std::unique_ptr<FrameSource>(new DatasetSource(std::move(reader)));
  }
  MF_ASSIGN_OR_RETURN(auto s, StreamSource::Open(o));
  return std::unique_ptr<FrameSource>(std::move(s));
}

Result<detector::DetectorOptions> OptionsWithFlow(const std::string& flow,
                                                  bool base_triangulation = false,
                                                  bool clip_windows = false,
                                                  bool faint_lines = false) {
  detector::DetectorOptions options;
  // The faint-edge pass at the setting measured in DESIGN §2.1.
  if (faint_lines) options.lines.vedge_faint_rows = 4;
  MF_ASSIGN_OR_RETURN(auto method, detector::ParseFlowMethod(flow));
  options.flow.method = method;
  options.base.enabled = base_triangulation;
  // The parallax's depth then comes from the triangulated base too.
  options.observations.parallax_depth_from_current = base_triangulation;
  options.observations.clip_at_neighbours = clip_windows;
  MF_RETURN_IF_ERROR(options.Check());
  return options;
}

Result<detector::CrfModel> LoadModel(const std::string& path) {
  return detector::LoadCrfModel(path.empty() ? DefaultModelPath() : path);
}

// Resident set size of this process from /proc/self/status, megabytes.
double ResidentMegabytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

// Open file descriptors of this process (entries of /proc/self/fd, less
// the one the listing itself holds).
int OpenFileDescriptors() {
  std::error_code ec;
  int n = 0;
  for (fs::directory_iterator it("/proc/self/fd", ec), end; !ec && it != end; it.increment(ec)) {
    ++n;
  }
  return std::max(0, n - 1);
}

// What the detector benchmarks share: the dataset, its first `frames`
// frames (0 = all) decoded with their odometry (the benchmarks time the
// detector, not PNG), and one detector on one OpenCV thread (DESIGN §7).
struct BenchSetup {
  dataset::DatasetReader reader;
  std::vector<cv::Mat> images;
  std::vector<Eigen::Isometry3d> poses;
  std::unique_ptr<detector::Detector> detector;
};
Result<BenchSetup> PrepareBench(const std::string& dataset_dir, const std::string& flow,
                                const std::string& model_path, size_t frames);

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::vector<std::string> RunDirsUnder(const std::string& root) {
  std::vector<std::string> runs;
  if (fs::exists(fs::path(root) / "rgb.txt")) return {root};
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file() && entry.path().filename() == "rgb.txt" &&
        entry.path().parent_path().extension() != ".partial") {
      runs.push_back(entry.path().parent_path().string());
    }
  }
  std::sort(runs.begin(), runs.end());
  return runs;
}

}  // namespace

std::string DefaultModelPath() { return harness::DefaultModelPath(); }

Status DetectCommandOptions::Check() const {
  const int inputs = !dataset.empty() + !video.empty() + !images.empty();
  if (inputs != 1) {
    return Error{"detect: give exactly one of --dataset DIR, --video FILE, --images GLOB"};
  }
  if (dataset.empty() && (odometry.empty() || calibration.empty())) {
    return Error{"detect: --video and --images need --odometry FILE and --calibration FILE"};
  }
  if (out.empty()) return Error{"detect: --out must not be empty"};
  if (!(fps >= 0) || !std::isfinite(fps)) {
    return Error{"detect: --fps must be a finite number >= 0 (0 = the calibration's), got " +
                 FormatOptionValue(fps)};
  }
  if (max_frames < 0) {
    return Error{"detect: --max-frames must be >= 0 (0 = all), got " +
                 std::to_string(max_frames)};
  }
  if (!(max_odometry_gap_s > 0)) return Error{"detect: --max-odometry-gap must be > 0 s"};
  if (opencv_threads < 0) {
    return Error{"detect: --threads must be >= 0, got " + std::to_string(opencv_threads)};
  }
  return Status::Ok();
}

Result<DetectSummary> RunDetect(const DetectCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  const ScopedOpenCvThreads threads(options.opencv_threads);
  MF_ASSIGN_OR_RETURN(auto detector_options,
                      OptionsWithFlow(options.flow, options.base_triangulation, options.clip_windows,
                                      options.faint_lines));
  MF_ASSIGN_OR_RETURN(auto model, LoadModel(options.model));
  MF_ASSIGN_OR_RETURN(auto source, OpenSource(options));
  FrameSource& frames = *source;
  MF_ASSIGN_OR_RETURN(auto detector,
                      detector::Detector::Create(detector_options, model, frames.calibration.camera,
                                                 frames.calibration.mount));
  MF_RETURN_IF_ERROR(MakeDirs(options.out));
  if (options.overlays) MF_RETURN_IF_ERROR(MakeDirs((fs::path(options.out) / "overlay").string()));
  if (options.show_floor) {
    MF_RETURN_IF_ERROR(MakeDirs((fs::path(options.out) / "floor").string()));
  }

  const size_t n = options.max_frames > 0 ? std::min<size_t>(frames.size(), options.max_frames)
                                          : frames.size();
  std::string jsonl = scoring::TracksHeaderJson().dump() + "\n";
  DetectSummary summary;
  std::vector<double> totals;
  cv::VideoWriter video;
  const std::string video_tmp = (fs::path(options.out) / "overlay.tmp.avi").string();
  Progress progress("detect", static_cast<long>(n), "frames");
  auto record_ended = [&](const std::vector<detector::TrackHistory>& ended) {
    for (const detector::TrackHistory& h : ended) {
      ++summary.tracks;
      summary.frontier_tracks +=
          (!h.p_filtered.empty() && h.p_filtered.back() >= detector_options.frontier_threshold);
      jsonl += scoring::EndedTrackJson(h).dump() + "\n";
    }
  };
  for (size_t i = 0; i < n; ++i) {
    MF_ASSIGN_OR_RETURN(auto image, frames.Image(i));
    MF_ASSIGN_OR_RETURN(auto pose, frames.Pose(i));
    auto result = detector->Process(image, pose, frames.timestamp(i));
    if (!result.ok()) return Error{frames.Name(i) + ": " + result.error().message};
    totals.push_back(result->times.total);
    for (const detector::TrackState& t : result->tracks) {
      jsonl += scoring::FrameTrackJson(static_cast<int>(i), frames.timestamp(i), t).dump() + "\n";
    }
    record_ended(result->ended);
    if (options.show_floor) {  // written with or without the overlays
      cv::Mat p8;
      detector->FloorProbability().convertTo(p8, CV_8U, 255.0);
      MF_RETURN_IF_ERROR(WriteImageAtomic(
          (fs::path(options.out) / "floor" / (dataset::TimestampName(frames.timestamp(i)) + ".png"))
              .string(),
          p8));
    }
    if (options.overlays) {
      cv::Mat overlay = image.clone();
      if (options.show_floor) detector::DrawFloor(&overlay, detector->FloorProbability());
      detector::DrawTracks(&overlay, result->tracks);
      MF_RETURN_IF_ERROR(WriteImageAtomic(
          (fs::path(options.out) / "overlay" / (dataset::TimestampName(frames.timestamp(i)) + ".png"))
              .string(),
          overlay));
      if (!video.isOpened()) {
        video.open(video_tmp, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                   frames.calibration.fps, overlay.size());
      }
      if (video.isOpened()) video.write(overlay);
    }
    ++summary.frames;
    progress.Advance(1, 1);
  }
  record_ended(detector->Finish());
  progress.Finish();
  MF_RETURN_IF_ERROR(WriteFileAtomic((fs::path(options.out) / "tracks.jsonl").string(), jsonl));
  if (video.isOpened()) {
    video.release();
    std::error_code ec;
    fs::rename(video_tmp, fs::path(options.out) / "overlay.avi", ec);
    if (ec) return Error{"cannot write " + options.out + "/overlay.avi: " + ec.message()};
  }
  summary.ms_per_frame_median = Median(totals);
  log << "detect: " << summary.frames << " frames, " << summary.tracks << " tracks ("
      << summary.frontier_tracks << " frontier at their last frame), median "
      << std::fixed << std::setprecision(2) << summary.ms_per_frame_median << " ms/frame\n";
  log << "wrote " << (fs::path(options.out) / "tracks.jsonl").string() << "\n";
  if (options.overlays) {
    log << "wrote " << (fs::path(options.out) / "overlay").string() << "/ and "
        << (fs::path(options.out) / "overlay.avi").string() << "\n";
  }
  return summary;
}

Status TrainCommandOptions::Check() const {
  if (input.empty()) return Error{"train: a SUITE file or dataset folder is required"};
  if (out.empty()) return Error{"train: --out MODEL.yaml is required"};
  if (jobs < 1) return Error{"train: --jobs must be >= 1"};
  if (sequences && !sequences_out.empty()) {
    return Error{"train: --sequences-out writes what the detector observes; with --sequences "
                 "the input is already sequence files"};
  }
  if (sequences && (base_triangulation || clip_windows || faint_lines)) {
    return Error{std::string("train: ") +
                 (base_triangulation ? "--base-triangulation"
                  : clip_windows     ? "--clip-windows"
                                     : "--faint-lines") +
                 " is a detector option; with --sequences no detector runs (the sequence files "
                 "hold what it observed)"};
  }
  if (!(validation_fraction >= 0.0 && validation_fraction < 1.0)) {
    char value[32];
    std::snprintf(value, sizeof(value), "%g", validation_fraction);
    return Error{std::string("train: --validation-fraction must be within [0, 1), got ") + value};
  }
  if (!validation_fold.empty()) {
    int k = 0, n = 0;
    MF_RETURN_IF_ERROR(ParseValidationFold(validation_fold, &k, &n));
  }
  return Status::Ok();
}

Status ParseValidationFold(const std::string& text, int* fold, int* folds) {
  // The K/N syntax of --shard, with this flag's own range and message.
  int k = 0, n = 0;
  if (!harness::ParseShard(text, &k, &n).ok() || n < 2 || n > 100) {
    return Error{"train: --validation-fold must be K/N with 2 <= N <= 100 and 1 <= K <= N, got \"" +
                 text + "\""};
  }
  *fold = k;
  *folds = n;
  return Status::Ok();
}

Status RunTrain(const TrainCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  training::TrainingOptions train;
  if (!options.features.empty()) train.fit.features = options.features;
  train.validation_fraction = options.validation_fraction;
  if (!options.validation_fold.empty()) {
    MF_RETURN_IF_ERROR(
        ParseValidationFold(options.validation_fold, &train.validation_fold, &train.validation_folds));
  }
  train.fit.track_weighting = options.track_weighting;
  train.fit.bins = options.bins;
  train.fit.l2_weight = options.l2_weight;
  train.fit.lambda_steps = options.lambda_steps;
  train.max_frames = options.max_frames;
  train.jobs = options.jobs;
  train.sequences_out = options.sequences_out;
  MF_ASSIGN_OR_RETURN(auto detector_options,
                      OptionsWithFlow(options.flow, options.base_triangulation, options.clip_windows,
                                      options.faint_lines));
  train.detector = detector_options;
  // The fit's options first, so that a bad --features fails before rendering.
  train.runs = {options.input};
  MF_RETURN_IF_ERROR(train.Check());
  if (options.sequences) {
    train.runs.clear();
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(options.input, ec)) {
      if (entry.is_regular_file() && entry.path().extension() == ".jsonl") {
        train.sequence_files.push_back(entry.path().string());
      }
    }
    if (ec) return Error{"train: cannot list " + options.input + ": " + ec.message()};
    std::sort(train.sequence_files.begin(), train.sequence_files.end());
    if (train.sequence_files.empty()) {
      return Error{"train: no sequence files (*.jsonl) in " + options.input};
    }
  }
  std::string root = options.input;
  if (options.sequences) {
    // fitted below from the files
  } else if (!fs::is_directory(options.input)) {
    DatasetCommandOptions d;
    d.input = options.input;
    d.out = options.data;
    d.jobs = options.jobs;
    d.resume = true;
    d.max_frames = options.max_frames;
    MF_RETURN_IF_ERROR(RunDataset(d, log));
    root = options.data;
  }
  if (!options.sequences) {
    train.runs = RunDirsUnder(root);
    if (train.runs.empty()) return Error{"train: no dataset runs under " + root};
  }
  MF_ASSIGN_OR_RETURN(auto result, training::TrainCrf(train, log));

  detector::CrfModel model = result.report.model;
  char fraction[32];
  std::snprintf(fraction, sizeof(fraction), "%g", options.validation_fraction);
  std::string features;
  for (const detector::CrfModel::Feature& f : model.features) {
    features += (features.empty() ? "" : ", ") + f.name;
  }
  model.header_comment =
      "MonoFrontier CRF model (monofrontier train): histograms (quantile bins), transitions\n"
      "and prior by counting; lambdas maximising the class-weighted conditional\n"
      "log-likelihood (Ceres L-BFGS). Features: " + features + ".\n"
      "Regenerate with:\n  " + options.command_line + "\n" +
      "Training runs: " + std::to_string(result.train_runs) + ", tracks: " +
      std::to_string(result.train_tracks) + "; validation runs: " +
      std::to_string(result.validation_runs) + ", tracks: " +
      std::to_string(result.validation_tracks) + " (" +
      (options.validation_fold.empty() ? std::string("--validation-fraction ") + fraction
                                       : "--validation-fold " + options.validation_fold) +
      ").\n" + "Per track, last step: training " + result.train.Text() + "; validation " +
      result.validation.Text() + ".";
  MF_RETURN_IF_ERROR(detector::SaveCrfModel(model, options.out));
  log << result.report.Full() << "\n";
  // FP/FN per track: the filtering decision at each track's last frame
  // against its truth there.
  log << "train: training set   " << result.train.Text() << "\n";
  log << "train: validation set " << result.validation.Text() << "\n";
  for (const auto& [group, decisions] : result.validation_by_group) {
    log << "train: validation, " << group << ": " << decisions.Text() << "\n";
  }
  log << "wrote " << options.out << "\n";
  return Status::Ok();
}

Status BenchDetectOptions::Check() const {
  if (dataset.empty()) return Error{"bench detect: a DATASET folder is required"};
  if (frames < 0) return Error{"bench detect: --frames must be >= 0"};
  if (repeat < 1) return Error{"bench detect: --repeat must be >= 1"};
  return Status::Ok();
}

namespace {

Result<BenchSetup> PrepareBench(const std::string& dataset_dir, const std::string& flow,
                                const std::string& model_path, size_t frames) {
  MF_ASSIGN_OR_RETURN(auto reader, dataset::DatasetReader::Open(dataset_dir));
  MF_ASSIGN_OR_RETURN(auto detector_options, OptionsWithFlow(flow));
  MF_ASSIGN_OR_RETURN(auto model, LoadModel(model_path));
  const size_t n = frames > 0 ? std::min(reader.size(), frames) : reader.size();
  cv::setNumThreads(1);
  BenchSetup setup{std::move(reader), {}, {}, nullptr};
  for (size_t i = 0; i < n; ++i) {
    MF_ASSIGN_OR_RETURN(auto image, setup.reader.ReadRgb(i));
    MF_ASSIGN_OR_RETURN(auto pose, setup.reader.Odometry(i));
    setup.images.push_back(image);
    setup.poses.push_back(pose);
  }
  MF_ASSIGN_OR_RETURN(setup.detector,
                      detector::Detector::Create(detector_options, model,
                                                 setup.reader.calibration().camera,
                                                 setup.reader.calibration().mount));
  return setup;
}

}  // namespace

Result<double> RunBenchDetect(const BenchDetectOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(BenchSetup setup,
                      PrepareBench(options.dataset, options.flow, options.model,
                                   static_cast<size_t>(options.frames)));
  const dataset::DatasetReader& reader = setup.reader;
  const std::vector<cv::Mat>& images = setup.images;
  const std::vector<Eigen::Isometry3d>& poses = setup.poses;
  detector::Detector* detector = setup.detector.get();
  const size_t n = images.size();
  std::vector<double> lines, floor, tracking, observations, crf, total;
  const double period = reader.timestamp(n - 1) - reader.timestamp(0) + 1.0;
  double rss_at_1000 = 0.0;
  for (size_t k = 0; k < n * static_cast<size_t>(options.repeat); ++k) {
    const size_t i = k % n;
    const double t = reader.timestamp(i) + period * static_cast<double>(k / n);
    MF_ASSIGN_OR_RETURN(auto result, detector->Process(images[i], poses[i], t));
    if ((k + 1) % 1000 == 0) {
      const double rss = ResidentMegabytes();
      if (k + 1 == 1000) rss_at_1000 = rss;
      log << "bench detect: " << (k + 1) << " frames, resident " << std::fixed
          << std::setprecision(1) << rss << " MB\n";
    }
    if (k == 0) continue;  // warm-up: allocations, first-frame births
    lines.push_back(result.times.lines);
    floor.push_back(result.times.floor);
    tracking.push_back(result.times.tracking);
    observations.push_back(result.times.observations);
    crf.push_back(result.times.crf);
    total.push_back(result.times.total);
  }
  detector->Finish();
  if (rss_at_1000 > 0.0) {
    log << std::fixed << std::setprecision(1) << "bench detect: resident memory " << rss_at_1000
        << " MB after 1000 frames, " << ResidentMegabytes() << " MB at the end\n";
  }
  log << std::fixed << std::setprecision(3) << "bench detect: " << total.size() << " frames, "
      << reader.calibration().camera.width << "x" << reader.calibration().camera.height
      << ", flow=" << options.flow << ", one thread; median ms: lines " << Median(lines)
      << ", floor " << Median(floor) << ", tracking+flow " << Median(tracking) << ", observations "
      << Median(observations) << ", crf " << Median(crf) << "\n";
  // Means too: a stage that works on some frames only (the parallax's
  // baseline flow at every 4th frame of a track) hides from the median.
  const auto mean = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  };
  log << "bench detect: mean ms: lines " << mean(lines) << ", floor " << mean(floor)
      << ", tracking+flow " << mean(tracking) << ", observations " << mean(observations) << ", crf "
      << mean(crf) << ", total " << mean(total) << "\n";
  // The yardstick of DESIGN §7, timed in the same run on the same frames:
  // OpenCV's LSD (the paper's stage 1 alone) on every full grey frame.
  std::vector<double> lsd_ms;
  {
    cv::Ptr<cv::LineSegmentDetector> lsd = cv::createLineSegmentDetector();
    cv::Mat gray;
    std::vector<cv::Vec4f> segments;
    for (size_t i = 0; i < n; ++i) {
      if (images[i].channels() == 3) {
        cv::cvtColor(images[i], gray, cv::COLOR_BGR2GRAY);
      } else {
        gray = images[i];
      }
      const auto t0 = std::chrono::steady_clock::now();
      lsd->detect(gray, segments);
      lsd_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  const double ms = Median(total);
  const double lsd = Median(lsd_ms);
  log << std::fixed << std::setprecision(3) << "lsd_ms_per_frame=" << lsd << "\n";
  log << "ratio_to_lsd=" << (lsd > 0 ? ms / lsd : 0.0) << "\n";
  log << "ms_per_frame=" << std::setprecision(3) << ms << "\n";
  return ms;
}

Status BenchSoakOptions::Check() const {
  if (dataset.empty()) return Error{"bench soak: a DATASET folder is required"};
  if (frames < 1) return Error{"bench soak: --frames must be >= 1, got " + std::to_string(frames)};
  return Status::Ok();
}

Result<SoakReport> RunBenchSoak(const BenchSoakOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(BenchSetup setup, PrepareBench(options.dataset, options.flow, options.model, 0));
  const dataset::DatasetReader& reader = setup.reader;
  const size_t n = setup.images.size();
  const double period = reader.timestamp(n - 1) - reader.timestamp(0) + 1.0;
  SoakReport report;
  const auto t0 = std::chrono::steady_clock::now();
  auto line = [&](long long frames) {
    log << std::fixed << std::setprecision(1) << "bench soak: " << frames << " frames, resident "
        << ResidentMegabytes() << " MB, open fds " << OpenFileDescriptors() << ", "
        << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
        << " s\n" << std::flush;
  };
  for (long long k = 0; k < options.frames; ++k) {
    const size_t i = static_cast<size_t>(k) % n;
    const double t = reader.timestamp(i) + period * static_cast<double>(static_cast<size_t>(k) / n);
    MF_ASSIGN_OR_RETURN(auto result, setup.detector->Process(setup.images[i], setup.poses[i], t));
    (void)result;
    if (k == 0) {
      report.resident_start_mb = ResidentMegabytes();
      report.open_fds_start = OpenFileDescriptors();
      line(1);
    } else if ((k + 1) % 5000 == 0) {
      line(k + 1);
    }
  }
  setup.detector->Finish();
  report.frames = options.frames;
  report.resident_end_mb = ResidentMegabytes();
  report.open_fds_end = OpenFileDescriptors();
  log << std::fixed << std::setprecision(1) << "bench soak: " << report.frames
      << " frames through one detector (" << n << " distinct, flow=" << options.flow
      << "): resident " << report.resident_start_mb << " MB after the first frame, "
      << report.resident_end_mb << " MB at the end; open fds " << report.open_fds_start << " -> "
      << report.open_fds_end << "\n";
  log << "rss_growth_mb=" << (report.resident_end_mb - report.resident_start_mb) << "\n";
  return report;
}

}  // namespace monofrontier::tools
