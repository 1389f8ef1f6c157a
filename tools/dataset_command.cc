#include "tools/dataset_command.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <vector>

#include "core/files.h"
#include "core/progress.h"
#include "dataset/dataset.h"
#include "core/parallel.h"
#include "harness/simulation.h"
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

// One worker: a GL context reused for every run it takes.
class Worker {
 public:
  Status Init(renderer::GlBackend gl) {
    MF_ASSIGN_OR_RETURN(auto ctx, renderer::TryCreateGlContext(gl));
    context_ = std::move(ctx);
    return Status::Ok();
  }

  // Renders and writes one run; returns its frame count.
  Result<int> Run(const scenarios::SuiteRun& run, const DatasetCommandOptions& options,
                  Progress* progress) {
    harness::SimulationOptions sim_options;
    sim_options.sensor_effects = options.sensor_effects;
    sim_options.max_frames = options.max_frames;
    MF_ASSIGN_OR_RETURN(auto sim,
                        harness::SimulatedRun::Create(context_.get(), run.scenario, sim_options));
    const scenarios::Scenario& s = sim->resolved().scenario;
    dataset::Calibration calibration;
    calibration.camera = s.camera;
    calibration.mount = s.mount;
    calibration.fps = s.fps;
    MF_ASSIGN_OR_RETURN(const std::string run_dir, OutputPath(options.out, run.name));
    MF_ASSIGN_OR_RETURN(auto writer, dataset::DatasetWriter::Begin(run_dir, calibration));
    harness::SimulatedFrame frame;
    while (true) {
      MF_ASSIGN_OR_RETURN(auto more, sim->Next(&frame));
      if (!more) break;
      const renderer::RenderBuffers& b = *frame.buffers;
      dataset::FrameImages images{b.rgb, b.depth, b.class_mask, b.instance};
      MF_RETURN_IF_ERROR(writer->AddFrame(frame.t, images, frame.world_from_camera_truth,
                                          frame.world_from_camera_odometry,
                                          harness::EdgeRecords(*frame.truth)));
      progress->Advance(0, 1);
    }
    MF_ASSIGN_OR_RETURN(auto topdown,
                        oracle::RenderOracleImage(sim->world(), sim->oracle(), sim->driven(),
                                                  sim->last_truth(), worlds::PlanImageOptions{}));
    MF_RETURN_IF_ERROR(writer->Finish(
        scenarios::ResolvedScenarioYaml(sim->resolved(), MONOFRONTIER_VERSION), topdown));
    return sim->frames();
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
  MF_ASSIGN_OR_RETURN(auto runs, scenarios::LoadScenarioOrSuite(options.input));
  MF_RETURN_IF_ERROR(MakeDirs(options.out));

  DatasetCommandResult result;
  std::vector<const scenarios::SuiteRun*> todo;
  int changed = 0;
  for (const scenarios::SuiteRun& run : runs) {
    MF_ASSIGN_OR_RETURN(const std::string dir, OutputPath(options.out, run.name));
    if (options.resume && dataset::IsCompleteRun(dir)) {
      // A complete run is reused only if it was made from the same resolved
      // scenario (an edited base file, e.g. another fps, makes it stale).
      auto stored = ReadFile((fs::path(dir) / "scenario.yaml").string());
      auto resolved = scenarios::ResolveScenario(run.scenario);
      if (!resolved.ok()) return Error{run.name + ": " + resolved.error().message};
      if (stored.ok() &&
          *stored == scenarios::ResolvedScenarioYaml(*resolved, MONOFRONTIER_VERSION)) {
        ++result.skipped;
        continue;
      }
      ++changed;
    }
    todo.push_back(&run);
  }
  log << "dataset: " << runs.size() << " runs, " << result.skipped << " already complete, "
      << todo.size() << " to write into " << options.out;
  if (changed > 0) log << " (" << changed << " complete but from a changed scenario)";
  log << "\n";

  Progress progress("dataset", static_cast<long>(todo.size()), "frames");
  std::vector<Worker> workers(static_cast<size_t>(options.jobs));
  std::atomic<int> frames{0};
  const auto t0 = std::chrono::steady_clock::now();
  const Status status = ForEachParallel(
      todo.size(), options.jobs, [&](int w) { return workers[w].Init(options.gl); },
      [&](int w, size_t i) -> Status {
        auto n = workers[w].Run(*todo[i], options, &progress);
        if (!n.ok()) return Error{todo[i]->name + ": " + n.error().message};
        frames += *n;
        progress.Advance(1, 0);
        return Status::Ok();
      });
  progress.Finish();
  MF_RETURN_IF_ERROR(status);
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
  if (frame.has_value() && *frame < 0) {
    return Error{"oracle: --frame must be >= 0, got " + std::to_string(*frame)};
  }
  return Status::Ok();
}

Status RunOracle(const OracleCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(auto scenario, scenarios::LoadScenario(options.scenario));
  MF_ASSIGN_OR_RETURN(auto resolved, scenarios::ResolveScenario(scenario));
  const int last = static_cast<int>(resolved.poses.size()) - 1;
  const int frame = options.frame.value_or(last);
  if (frame > last) {
    return Error{"oracle: --frame " + std::to_string(frame) + " is past the last frame (" +
                 std::to_string(last) + ") of " + options.scenario};
  }
  MF_ASSIGN_OR_RETURN(auto oracle,
                      oracle::Oracle::Create(resolved.world, scenario.camera, scenario.mount,
                                             harness::OracleOptionsFor(scenario)));
  std::vector<Pose2> driven;
  oracle::FrameTruth truth;
  for (int i = 0; i <= frame; ++i) {
    truth = oracle.Observe(resolved.poses[i].pose);
    driven.push_back(resolved.poses[i].pose);
  }
  MF_ASSIGN_OR_RETURN(auto image, oracle::RenderOracleImage(resolved.world, oracle, driven, truth,
                                                            worlds::PlanImageOptions{}));
  MF_RETURN_IF_ERROR(WriteImageAtomic(options.out, image));
  int frontier = 0;
  for (const auto& e : truth.visible_edges) frontier += e.frontier ? 1 : 0;
  log << "oracle: frame " << frame << " of " << last << ": " << truth.visible_edges.size()
      << " visible candidate edges, " << frontier << " frontier, " << truth.frontier_cells
      << " frontier cells\n";
  log << "wrote " << options.out << "\n";
  return Status::Ok();
}

}  // namespace monofrontier::tools
