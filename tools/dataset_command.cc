#include "tools/dataset_command.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <thread>
#include <vector>

#include "core/files.h"
#include "core/progress.h"
#include "dataset/dataset.h"
#include "oracle/oracle.h"
#include "oracle/oracle_image.h"
#include "renderer/scene_renderer.h"
#include "renderer/sensor_model.h"
#include "scenarios/odometry.h"
#include "scenarios/scenario.h"
#include "scenarios/suite.h"
#include "worlds/plan_image.h"
#include "worlds/scene_mesh.h"

namespace monofrontier::tools {
namespace fs = std::filesystem;
namespace {

std::vector<dataset::EdgeRecord> ToRecords(const oracle::FrameTruth& truth) {
  std::vector<dataset::EdgeRecord> out;
  out.reserve(truth.visible_edges.size());
  for (const oracle::EdgeTruth& e : truth.visible_edges) {
    dataset::EdgeRecord r;
    r.id = e.id;
    r.kind = e.kind;
    r.owner = e.owner;
    r.image_bottom = e.image_bottom;
    r.image_top = e.image_top;
    r.frontier = e.frontier;
    r.distance_m = e.distance_m;
    out.push_back(r);
  }
  return out;
}

oracle::OracleOptions OracleOptionsFor(const scenarios::Scenario& s) {
  oracle::OracleOptions o;
  o.robot_radius_m = s.mount.robot_radius;
  o.robot_height_m = s.robot_height;
  return o;
}

// One worker: a GL context reused for every run it takes.
class Worker {
 public:
  Status Init(renderer::GlBackend gl) {
    auto ctx = renderer::TryCreateGlContext(gl);
    if (!ctx.ok()) return ctx.error();
    context_ = std::move(ctx).value();
    return Status::Ok();
  }

  // Renders and writes one run; returns its frame count.
  Result<int> Run(const scenarios::SuiteRun& run, const DatasetCommandOptions& options,
                  Progress* progress) {
    MF_RETURN_IF_ERROR(context_->MakeCurrent());
    auto resolved = scenarios::ResolveScenario(run.scenario);
    if (!resolved.ok()) return resolved.error();
    const scenarios::Scenario& s = resolved->scenario;
    const worlds::World& world = resolved->world;
    auto mesh = worlds::BuildSceneMesh(world);
    if (!mesh.ok()) return mesh.error();
    renderer::RendererOptions ropts;
    ropts.camera = s.camera;
    ropts.seed = scenarios::DeriveSeed(s.seed, "textures");
    auto renderer = renderer::SceneRenderer::Create(context_.get(), world, *mesh, ropts);
    if (!renderer.ok()) return renderer.error();
    auto profile = renderer::SensorProfileByName(options.sensor_effects ? s.sensor : "ideal");
    if (!profile.ok()) return profile.error();
    renderer::SensorSimulator sensor(*profile, scenarios::DeriveSeed(s.seed, "sensor"));
    scenarios::OdometryModel odometry(s.odometry, scenarios::DeriveSeed(s.seed, "odometry"));
    auto oracle = oracle::Oracle::Create(world, s.camera, s.mount, OracleOptionsFor(s));
    if (!oracle.ok()) return oracle.error();

    dataset::Calibration calibration;
    calibration.camera = s.camera;
    calibration.mount = s.mount;
    calibration.fps = s.fps;
    const std::string run_dir = (fs::path(options.out) / run.name).string();
    auto writer = dataset::DatasetWriter::Begin(run_dir, calibration);
    if (!writer.ok()) return writer.error();

    const scenarios::Trajectory& trajectory = resolved->trajectory;
    const CameraMount mount = s.mount;
    auto pose_at = [&trajectory, &mount](double t) {
      return WorldFromCamera(trajectory.PoseAt(t), mount);
    };
    renderer::RenderBuffers buffers;
    std::vector<Pose2> driven;
    oracle::FrameTruth last_truth;
    const size_t frames = options.max_frames > 0
                              ? std::min<size_t>(resolved->poses.size(), options.max_frames)
                              : resolved->poses.size();
    double previous_t = 0.0;
    for (size_t i = 0; i < frames; ++i) {
      const scenarios::TimedPose& truth = resolved->poses[i];
      MF_RETURN_IF_ERROR(sensor.Capture(renderer->get(), pose_at, truth.t, &buffers));
      const Pose2 odom = odometry.Step(truth.pose, i == 0 ? 0.0 : truth.t - previous_t);
      previous_t = truth.t;
      last_truth = oracle->Observe(truth.pose);
      driven.push_back(truth.pose);
      dataset::FrameImages images{buffers.rgb, buffers.depth, buffers.class_mask,
                                  buffers.instance};
      MF_RETURN_IF_ERROR((*writer)->AddFrame(truth.t, images, WorldFromCamera(truth.pose, mount),
                                             WorldFromCamera(odom, mount),
                                             ToRecords(last_truth)));
      progress->Advance(0, 1);
    }
    auto topdown =
        oracle::RenderOracleImage(world, *oracle, driven, last_truth, worlds::PlanImageOptions{});
    if (!topdown.ok()) return topdown.error();
    MF_RETURN_IF_ERROR(
        (*writer)->Finish(scenarios::ResolvedScenarioYaml(*resolved, MONOFRONTIER_VERSION), *topdown));
    return static_cast<int>(frames);
  }

 private:
  std::unique_ptr<renderer::GlContext> context_;
};

}  // namespace

Status DatasetCommandOptions::Check() const {
  if (input.empty()) return Error{"dataset: a SCENARIO or SUITE file is required"};
  if (out.empty()) return Error{"dataset: --out DIR is required"};
  if (jobs < 1 || jobs > 64) {
    return Error{"dataset: --jobs must be within 1..64, got " + std::to_string(jobs)};
  }
  if (max_frames < 0) return Error{"dataset: --max-frames must be >= 0"};
  return Status::Ok();
}

Result<DatasetCommandResult> RunDataset(const DatasetCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  auto runs = scenarios::LoadScenarioOrSuite(options.input);
  if (!runs.ok()) return runs.error();
  MF_RETURN_IF_ERROR(MakeDirs(options.out));

  DatasetCommandResult result;
  std::vector<const scenarios::SuiteRun*> todo;
  for (const scenarios::SuiteRun& run : *runs) {
    const std::string dir = (fs::path(options.out) / run.name).string();
    if (options.resume && dataset::IsCompleteRun(dir)) {
      ++result.skipped;
      continue;
    }
    todo.push_back(&run);
  }
  log << "dataset: " << runs->size() << " runs, " << result.skipped << " already complete, "
      << todo.size() << " to write into " << options.out << "\n";

  Progress progress("dataset", static_cast<long>(todo.size()), "frames");
  std::atomic<size_t> next{0};
  std::atomic<int> frames{0};
  std::mutex error_mutex;
  std::optional<Error> first_error;
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&]() {
    Worker worker;
    const Status init = worker.Init(options.gl);
    if (!init.ok()) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!first_error) first_error = init.error();
      return;
    }
    for (size_t i = next++; i < todo.size(); i = next++) {
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (first_error) return;
      }
      auto n = worker.Run(*todo[i], options, &progress);
      if (!n.ok()) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = Error{todo[i]->name + ": " + n.error().message};
        return;
      }
      frames += *n;
      progress.Advance(1, 0);
    }
  };
  const int workers = std::min<int>(options.jobs, std::max<size_t>(1, todo.size()));
  if (workers == 1) {
    work();
  } else {
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) threads.emplace_back(work);
    for (std::thread& t : threads) t.join();
  }
  progress.Finish();
  if (first_error) return *first_error;
  result.runs = static_cast<int>(todo.size());
  result.frames = frames;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.frames_per_s = result.seconds > 0 ? result.frames / result.seconds : 0.0;
  log << "dataset: wrote " << result.runs << " runs, " << result.frames << " frames in "
      << std::fixed << std::setprecision(1) << result.seconds << " s\n";
  log << "frames_per_s=" << std::fixed << std::setprecision(1) << result.frames_per_s << "\n";
  return result;
}

Status OracleCommandOptions::Check() const {
  if (scenario.empty()) return Error{"oracle: a SCENARIO file is required"};
  if (out.empty()) return Error{"oracle: --out FILE.png is required"};
  return Status::Ok();
}

Status RunOracle(const OracleCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  auto scenario = scenarios::LoadScenario(options.scenario);
  if (!scenario.ok()) return scenario.error();
  auto resolved = scenarios::ResolveScenario(*scenario);
  if (!resolved.ok()) return resolved.error();
  const int last = static_cast<int>(resolved->poses.size()) - 1;
  const int frame = options.frame < 0 ? last : options.frame;
  if (frame > last) {
    return Error{"oracle: --frame " + std::to_string(frame) + " is past the last frame (" +
                 std::to_string(last) + ") of " + options.scenario};
  }
  auto oracle = oracle::Oracle::Create(resolved->world, scenario->camera, scenario->mount,
                                       OracleOptionsFor(*scenario));
  if (!oracle.ok()) return oracle.error();
  std::vector<Pose2> driven;
  oracle::FrameTruth truth;
  for (int i = 0; i <= frame; ++i) {
    truth = oracle->Observe(resolved->poses[i].pose);
    driven.push_back(resolved->poses[i].pose);
  }
  auto image = oracle::RenderOracleImage(resolved->world, *oracle, driven, truth,
                                         worlds::PlanImageOptions{});
  if (!image.ok()) return image.error();
  MF_RETURN_IF_ERROR(WriteImageAtomic(options.out, *image));
  int frontier = 0;
  for (const auto& e : truth.visible_edges) frontier += e.frontier ? 1 : 0;
  log << "oracle: frame " << frame << " of " << last << ": " << truth.visible_edges.size()
      << " visible candidate edges, " << frontier << " frontier, " << truth.frontier_cells
      << " frontier cells\n";
  log << "wrote " << options.out << "\n";
  return Status::Ok();
}

}  // namespace monofrontier::tools
