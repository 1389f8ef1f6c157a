#include "harness/external.h"

#include <chrono>
#include <filesystem>

#include "core/files.h"
#include "core/process.h"
#include "core/text.h"
#include "dataset/dataset.h"
#include "scoring/methods.h"
#include "scoring/track_scorer.h"
#include "scoring/tracks_file.h"

namespace monofrontier::harness {
namespace fs = std::filesystem;
namespace {

class ExternalRunner : public MethodRunner {
 public:
  ExternalRunner(std::string name, std::vector<std::string> words, ExternalRunOptions options,
                 std::unique_ptr<dataset::DatasetWriter> writer, const oracle::Oracle& oracle)
      : MethodRunner(std::move(name)),
        words_(std::move(words)),
        options_(std::move(options)),
        writer_(std::move(writer)),
        kinds_(EdgeKinds(oracle)),
        width_(oracle.intrinsics().width) {}

  ~ExternalRunner() override {
    if (!options_.keep) {
      std::error_code ec;
      fs::remove_all(options_.work_dir, ec);
    }
  }

  Status Frame(const SimulatedFrame& frame,
               const std::vector<dataset::EdgeRecord>& edges) override {
    const renderer::RenderBuffers& b = *frame.buffers;
    MF_RETURN_IF_ERROR(writer_->AddFrame(frame.t, {b.rgb, b.depth, b.class_mask, b.instance},
                                         frame.world_from_camera_truth,
                                         frame.world_from_camera_odometry, edges));
    edges_.push_back(edges);
    path_m_.push_back(frame.path_m);
    return Status::Ok();
  }

  Result<scoring::MethodRecord> Finish(const oracle::Oracle&) override {
    MF_RETURN_IF_ERROR(writer_->Finish("", cv::Mat()));
    const fs::path work(options_.work_dir);
    const std::string dataset_dir = fs::absolute(work / "dataset").string();
    const std::string out_dir = fs::absolute(work / "out").string();
    MF_RETURN_IF_ERROR(MakeDirs(out_dir));
    MF_RETURN_IF_ERROR(MakeDirs(options_.results_dir));
    ProcessOptions p;
    p.argv = SubstituteWords(words_, {{"dataset", dataset_dir}, {"out", out_dir}});
    p.working_dir = fs::absolute(work).string();
    p.stdout_path = (fs::path(options_.results_dir) / (name_ + ".stdout.txt")).string();
    p.stderr_path = (fs::path(options_.results_dir) / (name_ + ".stderr.txt")).string();
    p.timeout_s = options_.timeout_s;
    const auto t0 = std::chrono::steady_clock::now();
    auto outcome = RunProcess(p);
    total_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                     .count();
    if (!outcome.ok()) return Failed(outcome.error().message);
    if (!outcome->ok()) {
      return Failed(outcome->Describe(options_.timeout_s) + " (stderr: " +
                    fs::path(p.stderr_path).filename().string() + ")");
    }
    const std::string tracks_path = (fs::path(out_dir) / "tracks.jsonl").string();
    auto tracks = scoring::ReadTracksFile(tracks_path, static_cast<int>(edges_.size()));
    if (!tracks.ok()) {
      // Name the file as the method sees it ({out}/tracks.jsonl).
      std::string message = tracks.error().message;
      for (size_t at = message.find(tracks_path); at != std::string::npos;
           at = message.find(tracks_path, at)) {
        message.replace(at, tracks_path.size(), "{out}/tracks.jsonl");
      }
      return Failed(message);
    }
    return scoring::ScoreTracksFile(*tracks, edges_, path_m_, kinds_,
                                    scoring::MatchOptionsForWidth(width_), name_);
  }

 private:
  scoring::MethodRecord Failed(const std::string& why) const {
    scoring::MethodRecord record;
    record.name = name_;
    record.failure = why;
    return record;
  }

  std::vector<std::string> words_;
  ExternalRunOptions options_;
  std::unique_ptr<dataset::DatasetWriter> writer_;
  std::map<int, EdgeKind> kinds_;
  int width_;
  std::vector<std::vector<dataset::EdgeRecord>> edges_;
  std::vector<double> path_m_;
};

}  // namespace

Result<ExternalMethod> ParseExternalMethod(const std::string& flag) {
  MF_ASSIGN_OR_RETURN(auto name_command, SplitNameValue(flag, "--external", "NAME=COMMAND"));
  ExternalMethod m{std::move(name_command.first), std::move(name_command.second)};
  for (const char c : m.name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) {
      return Error{"--external " + m.name + ": name must be letters, digits, '_', '-' or '.'"};
    }
  }
  if (scoring::FindMethod(m.name) != nullptr) {
    return Error{"--external " + m.name + ": name is a built-in method's (choose another)"};
  }
  auto words = SplitCommand(m.command);
  if (!words.ok()) return Error{"--external " + m.name + ": " + words.error().message};
  return m;
}

Result<std::unique_ptr<MethodRunner>> CreateExternalRunner(const ExternalMethod& method,
                                                           const ExternalRunOptions& options,
                                                           const scenarios::Scenario& scenario,
                                                           const oracle::Oracle& oracle) {
  MF_ASSIGN_OR_RETURN(auto words, SplitCommand(method.command));
  std::error_code ec;
  fs::remove_all(options.work_dir, ec);  // a kept folder of an earlier invocation
  dataset::Calibration calibration;
  calibration.camera = scenario.camera;
  calibration.mount = scenario.mount;
  calibration.fps = scenario.fps;
  MF_ASSIGN_OR_RETURN(auto writer,
                      dataset::DatasetWriter::Begin((fs::path(options.work_dir) / "dataset").string(),
                                                    calibration, dataset::DatasetContent::kRobot));
  return std::unique_ptr<MethodRunner>(
      new ExternalRunner(method.name, std::move(words), options, std::move(writer), oracle));
}

}  // namespace monofrontier::harness
