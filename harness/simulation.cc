#include "harness/simulation.h"

#include <chrono>
#include <cmath>

namespace monofrontier::harness {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Status SimulationOptions::Check() const {
  return OptionCheck("")
      .AtLeast("max_frames", max_frames, 0)
      .That(label_version == 1 || label_version == 2, "label_version", "1 or 2", label_version);
}

std::vector<dataset::EdgeRecord> EdgeRecords(const oracle::FrameTruth& truth) {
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
    r.frontier_alt = e.frontier == e.frontier_v2 ? e.frontier_v1 : e.frontier_v2;
    r.distance_m = e.distance_m;
    out.push_back(r);
  }
  return out;
}

oracle::OracleOptions OracleOptionsFor(const scenarios::Scenario& scenario, int label_version) {
  oracle::OracleOptions o;
  o.label_version = label_version;
  o.robot_radius_m = scenario.mount.robot_radius;
  o.robot_height_m = scenario.robot_height;
  return o;
}

renderer::RendererOptions RendererOptionsFor(const scenarios::Scenario& scenario) {
  renderer::RendererOptions options;
  options.camera = scenario.camera;
  options.seed = scenarios::DeriveSeed(scenario.seed, "textures");
  options.lightmap_cache_dir = renderer::DefaultLightmapCacheDir();
  return options;
}

scenarios::OdometryModel OdometryModelFor(const scenarios::Scenario& scenario) {
  return scenarios::OdometryModel(scenario.odometry,
                                  scenarios::DeriveSeed(scenario.seed, "odometry"));
}

Result<std::unique_ptr<SimulatedRun>> SimulatedRun::Create(renderer::GlContext* context,
                                                           const scenarios::Scenario& scenario,
                                                           const SimulationOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_RETURN_IF_ERROR(context->MakeCurrent());
  MF_ASSIGN_OR_RETURN(auto resolved, scenarios::ResolveScenario(scenario));
  const scenarios::Scenario& s = resolved.scenario;
  MF_ASSIGN_OR_RETURN(auto profile,
                      renderer::SensorProfileByName(options.sensor_effects ? s.sensor : "ideal"));
  MF_ASSIGN_OR_RETURN(auto oracle,
                      oracle::Oracle::Create(resolved.world, s.camera, s.mount,
                                             OracleOptionsFor(s, options.label_version)));
  renderer::SensorSimulator sensor(profile, scenarios::DeriveSeed(s.seed, "sensor"));
  std::unique_ptr<SimulatedRun> run(new SimulatedRun(std::move(resolved), std::move(oracle),
                                                     std::move(sensor), OdometryModelFor(s)));
  MF_ASSIGN_OR_RETURN(auto mesh, worlds::BuildSceneMesh(run->resolved_.world));
  MF_ASSIGN_OR_RETURN(auto renderer, renderer::SceneRenderer::Create(context, run->resolved_.world,
                                                                     mesh, RendererOptionsFor(s)));
  run->renderer_ = std::move(renderer);
  const size_t all = run->resolved_.poses.size();
  run->frames_ = static_cast<int>(options.max_frames > 0
                                      ? std::min<size_t>(all, options.max_frames)
                                      : all);
  run->driven_.reserve(run->frames_);
  return run;
}

Result<bool> SimulatedRun::Next(SimulatedFrame* frame) {
  if (next_ >= frames_) return false;
  const int i = next_++;
  const scenarios::TimedPose& truth = resolved_.poses[i];
  const scenarios::Trajectory& trajectory = resolved_.trajectory;
  const CameraMount mount = resolved_.scenario.mount;
  auto pose_at = [&trajectory, &mount](double t) {
    return WorldFromCamera(trajectory.PoseAt(t), mount);
  };
  auto t0 = std::chrono::steady_clock::now();
  MF_RETURN_IF_ERROR(sensor_.Capture(renderer_.get(), pose_at, truth.t, &buffers_));
  frame->render_ms = MsSince(t0);
  const Pose2 odom = odometry_.Step(truth.pose, i == 0 ? 0.0 : truth.t - previous_t_);
  previous_t_ = truth.t;
  t0 = std::chrono::steady_clock::now();
  truth_ = oracle_.Observe(truth.pose);
  frame->oracle_ms = MsSince(t0);
  if (!driven_.empty()) {
    path_m_ += std::hypot(truth.pose.x - driven_.back().x, truth.pose.y - driven_.back().y);
  }
  driven_.push_back(truth.pose);

  frame->index = i;
  frame->t = truth.t;
  frame->truth_pose = truth.pose;
  frame->odometry_pose = odom;
  frame->world_from_camera_truth = WorldFromCamera(truth.pose, mount);
  // As the exported odometry.txt stores it (dataset::AsStored), so that a
  // method run on the export sees the same poses as a built-in one.
  frame->world_from_camera_odometry = dataset::AsStored(WorldFromCamera(odom, mount));
  frame->buffers = &buffers_;
  frame->truth = &truth_;
  frame->path_m = path_m_;
  return true;
}

}  // namespace monofrontier::harness
