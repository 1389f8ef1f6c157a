#include "tools/detect_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/files.h"
#include "core/progress.h"
#include "dataset/dataset.h"
#include "detector/crf.h"
#include "detector/crf_model.h"
#include "detector/crf_training.h"
#include "detector/overlay.h"
#include "scoring/matching.h"
#include "harness/harness.h"
#include "tools/dataset_command.h"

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
      const int n = static_cast<int>(s->video_.get(cv::CAP_PROP_FRAME_COUNT));
      if (n <= 0) return Error{"video " + o.video + ": no frames"};
      for (int i = 0; i < n; ++i) {
        s->timestamps_.push_back(s->poses_.front().t + i / fps);
        s->names_.push_back(o.video + "#" + std::to_string(i));
      }
    } else {
      std::vector<cv::String> files;
      cv::glob(o.images, files, false);
      if (files.empty()) return Error{"--images " + o.images + ": no files match"};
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
      image = cv::imread(names_[i], cv::IMREAD_COLOR);
      if (image.empty()) return Error{"cannot read image " + names_[i] + " (missing or not an image)"};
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

Result<detector::DetectorOptions> OptionsWithFlow(const std::string& flow) {
  detector::DetectorOptions options;
  MF_ASSIGN_OR_RETURN(auto method, detector::ParseFlowMethod(flow));
  options.flow.method = method;
  MF_RETURN_IF_ERROR(options.Check());
  return options;
}

Result<detector::CrfModel> LoadModel(const std::string& path) {
  return detector::LoadCrfModel(path.empty() ? DefaultModelPath() : path);
}

nlohmann::json LineJson(const detector::LineSegment& l) {
  return {{l.bottom.x(), l.bottom.y()}, {l.top.x(), l.top.y()}};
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
  if (fps < 0) return Error{"detect: --fps must be >= 0"};
  if (!(max_odometry_gap_s > 0)) return Error{"detect: --max-odometry-gap must be > 0 s"};
  return Status::Ok();
}

Result<DetectSummary> RunDetect(const DetectCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(auto detector_options, OptionsWithFlow(options.flow));
  MF_ASSIGN_OR_RETURN(auto model, LoadModel(options.model));
  MF_ASSIGN_OR_RETURN(auto source, OpenSource(options));
  FrameSource& frames = *source;
  MF_ASSIGN_OR_RETURN(auto detector,
                      detector::Detector::Create(detector_options, model, frames.calibration.camera,
                                                 frames.calibration.mount));
  MF_RETURN_IF_ERROR(MakeDirs(options.out));
  if (options.overlays) MF_RETURN_IF_ERROR(MakeDirs((fs::path(options.out) / "overlay").string()));

  const size_t n = options.max_frames > 0 ? std::min<size_t>(frames.size(), options.max_frames)
                                          : frames.size();
  std::string jsonl;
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
      nlohmann::json j{{"track", h.id}, {"frames", h.frames}, {"p_filtered", h.p_filtered},
                       {"p_smoothed", h.p_smoothed}};
      jsonl += j.dump() + "\n";
    }
  };
  for (size_t i = 0; i < n; ++i) {
    MF_ASSIGN_OR_RETURN(auto image, frames.Image(i));
    MF_ASSIGN_OR_RETURN(auto pose, frames.Pose(i));
    auto result = detector->Process(image, pose, frames.timestamp(i));
    if (!result.ok()) return Error{frames.Name(i) + ": " + result.error().message};
    totals.push_back(result->times.total);
    for (const detector::TrackState& t : result->tracks) {
      nlohmann::json j{{"frame", static_cast<int>(i)},
                       {"timestamp", frames.timestamp(i)},
                       {"id", t.id},
                       {"line", LineJson(t.line)},
                       {"z1", t.observation.floor_spread},
                       {"z2", t.observation.flow_spread},
                       {"valid", t.observation.valid},
                       {"p", t.p_frontier},
                       {"label", t.frontier ? "frontier" : "non_frontier"}};
      jsonl += j.dump() + "\n";
    }
    record_ended(result->ended);
    if (options.overlays) {
      cv::Mat overlay = image.clone();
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
  return Status::Ok();
}

Status RunTrain(const TrainCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  std::string root = options.input;
  if (!fs::is_directory(options.input)) {
    DatasetCommandOptions d;
    d.input = options.input;
    d.out = options.data;
    d.jobs = options.jobs;
    d.resume = true;
    d.max_frames = options.max_frames;
    auto rendered = RunDataset(d, log);
    if (!rendered.ok()) return rendered.error();
    root = options.data;
  }
  const std::vector<std::string> runs = RunDirsUnder(root);
  if (runs.empty()) return Error{"train: no dataset runs under " + root};
  auto detector_options = OptionsWithFlow(options.flow);
  if (!detector_options.ok()) return detector_options.error();
  const detector::CrfModel untrained = detector::DefaultUntrainedModel();

  std::vector<detector::TrainingSequence> sequences;
  Progress progress("train: observations", static_cast<long>(runs.size()), "frames");
  for (const std::string& run : runs) {
    auto reader = dataset::DatasetReader::Open(run);
    if (!reader.ok()) return reader.error();
    if (!reader->has_edges()) return Error{"train: " + run + " has no edges.jsonl (ground truth)"};
    auto detector = detector::Detector::Create(*detector_options, untrained,
                                               reader->calibration().camera,
                                               reader->calibration().mount);
    if (!detector.ok()) return detector.error();
    scoring::TrackTruth truth(scoring::MatchOptions{});
    auto collect = [&](const std::vector<detector::TrackHistory>& ended) {
      for (const detector::TrackHistory& h : ended) {
        detector::TrainingSequence s;
        s.observations = h.observations;
        s.labels = truth.Labels(h.id, h.frames);
        sequences.push_back(std::move(s));
        truth.Forget(h.id);
      }
    };
    const size_t n = options.max_frames > 0 ? std::min<size_t>(reader->size(), options.max_frames)
                                            : reader->size();
    for (size_t i = 0; i < n; ++i) {
      auto image = reader->ReadRgb(i);
      if (!image.ok()) return image.error();
      auto pose = reader->Odometry(i);
      if (!pose.ok()) return pose.error();
      auto result = (*detector)->Process(*image, *pose, reader->timestamp(i));
      if (!result.ok()) return Error{reader->rgb_path(i) + ": " + result.error().message};
      std::vector<int> ids;
      std::vector<detector::LineSegment> lines;
      for (const detector::TrackState& t : result->tracks) {
        ids.push_back(t.id);
        lines.push_back(t.line);
      }
      truth.AddFrame(static_cast<int>(i), ids, lines, reader->Edges(i));
      collect(result->ended);
      progress.Advance(0, 1);
    }
    collect((*detector)->Finish());
    progress.Advance(1, 0);
  }
  progress.Finish();

  // Per-step separability of the cues: AUC of frontier vs non-frontier over
  // the valid steps (0.5 = no information; < 0.5 = informative with the
  // opposite sign).
  {
    auto auc = [&](auto value) {
      std::vector<std::pair<double, int>> v;
      for (const detector::TrainingSequence& s : sequences) {
        for (size_t t = 0; t < s.observations.size(); ++t) {
          if (!s.observations[t].valid) continue;
          const double x = value(s.observations[t]);
          if (std::isfinite(x)) v.emplace_back(x, s.labels[t]);
        }
      }
      std::sort(v.begin(), v.end());
      double rank_sum = 0.0;
      long pos = 0, neg = 0;
      for (size_t i = 0; i < v.size();) {
        size_t j = i;
        while (j < v.size() && v[j].first == v[i].first) ++j;
        const double rank = 0.5 * (i + 1 + j);  // mean 1-based rank of the ties
        for (size_t k = i; k < j; ++k) {
          if (v[k].second == 1) {
            rank_sum += rank;
            ++pos;
          } else {
            ++neg;
          }
        }
        i = j;
      }
      if (pos == 0 || neg == 0) return 0.5;
      return (rank_sum - 0.5 * pos * (pos + 1)) / (static_cast<double>(pos) * neg);
    };
    log << std::fixed << std::setprecision(3) << "train: cue AUC: z1 "
        << auc([](const detector::Observation& z) { return z.floor_spread; }) << ", |z1| "
        << auc([](const detector::Observation& z) { return std::abs(z.floor_spread); }) << ", z2 "
        << auc([](const detector::Observation& z) { return z.flow_spread; }) << ", |z2| "
        << auc([](const detector::Observation& z) { return std::abs(z.flow_spread); }) << "\n";
  }

  // Histogram ranges from the data: symmetric, covering 98 % of the valid
  // values of each cue (fixed edges wasted most bins on empty tails).
  detector::CrfFitOptions fit_options;
  std::vector<double> abs_z1, abs_z2;
  for (const detector::TrainingSequence& s : sequences) {
    for (const detector::Observation& z : s.observations) {
      if (!z.valid) continue;
      if (std::isfinite(z.floor_spread)) abs_z1.push_back(std::abs(z.floor_spread));
      if (std::isfinite(z.flow_spread)) abs_z2.push_back(std::abs(z.flow_spread));
    }
  }
  auto quantile = [](std::vector<double> v, double q, double fallback) {
    if (v.empty()) return fallback;
    const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * v.size()));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k] > 0 ? v[k] : fallback;
  };
  fit_options.bin_edges_z1 =
      detector::CrfFitOptions::SymmetricEdges(quantile(abs_z1, 0.98, 0.5), 20);
  fit_options.bin_edges_z2 =
      detector::CrfFitOptions::SymmetricEdges(quantile(abs_z2, 0.98, 5.0), 20);
  // The lambdas on the paper's per-track decision, class-balanced: the plain
  // conditional log-likelihood drove lambda_z1 = lambda_z2 = 0 (every track
  // non-frontier: training FN 784/784) with the weak, autocorrelated cues.
  fit_options.objective = detector::CrfFitObjective::kBalancedTrackAccuracy;
  fit_options.exhaustive_search = true;
  fit_options.decision_threshold = detector_options->frontier_threshold;
  auto report = detector::FitCrf(sequences, fit_options);
  if (!report.ok()) return report.error();
  detector::CrfModel model = report->model;
  model.header_comment =
      "MonoFrontier CRF model (monofrontier train): histograms, transitions and prior by\n"
      "maximum likelihood; lambdas maximising the balanced per-track accuracy.\n"
      "Regenerate with:\n  " + options.command_line + "\n" +
      "Training runs: " + std::to_string(runs.size()) + ", tracks: " +
      std::to_string(sequences.size()) + ".";
  MF_RETURN_IF_ERROR(detector::SaveCrfModel(model, options.out));
  log << report->Full() << "\n";

  // Training-set FP/FN with the fitted model: the filtering decision at each
  // track's last frame against its truth there.
  int fp = 0, fn = 0, positives = 0, negatives = 0;
  for (const detector::TrainingSequence& s : sequences) {
    if (s.labels.empty()) continue;
    const std::vector<double> p = detector::FilterMarginals(model, s.observations);
    const bool said = p.back() >= detector_options->frontier_threshold;
    if (s.labels.back() == 1) {
      ++positives;
      fn += !said;
    } else {
      ++negatives;
      fp += said;
    }
  }
  log << std::fixed << std::setprecision(1) << "train: training-set FP " << fp << "/" << negatives
      << " (" << (negatives ? 100.0 * fp / negatives : 0.0) << " %), FN " << fn << "/"
      << positives << " (" << (positives ? 100.0 * fn / positives : 0.0) << " %)\n";
  log << "wrote " << options.out << "\n";
  return Status::Ok();
}

Status BenchDetectOptions::Check() const {
  if (dataset.empty()) return Error{"bench detect: a DATASET folder is required"};
  if (frames < 0) return Error{"bench detect: --frames must be >= 0"};
  if (repeat < 1) return Error{"bench detect: --repeat must be >= 1"};
  return Status::Ok();
}

Result<double> RunBenchDetect(const BenchDetectOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(auto reader, dataset::DatasetReader::Open(options.dataset));
  MF_ASSIGN_OR_RETURN(auto detector_options, OptionsWithFlow(options.flow));
  MF_ASSIGN_OR_RETURN(auto model, LoadModel(options.model));
  const size_t n =
      options.frames > 0 ? std::min<size_t>(reader.size(), options.frames) : reader.size();
  cv::setNumThreads(1);  // one thread, as DESIGN §7 measures
  // Decode everything first: the benchmark times the detector, not PNG.
  std::vector<cv::Mat> images;
  std::vector<Eigen::Isometry3d> poses;
  for (size_t i = 0; i < n; ++i) {
    MF_ASSIGN_OR_RETURN(auto image, reader.ReadRgb(i));
    MF_ASSIGN_OR_RETURN(auto pose, reader.Odometry(i));
    images.push_back(image);
    poses.push_back(pose);
  }
  MF_ASSIGN_OR_RETURN(auto detector, detector::Detector::Create(detector_options, model,
                                                                reader.calibration().camera,
                                                                reader.calibration().mount));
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
  const double ms = Median(total);
  log << "ms_per_frame=" << std::setprecision(3) << ms << "\n";
  return ms;
}

}  // namespace monofrontier::tools
