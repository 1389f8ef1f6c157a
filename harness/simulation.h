#pragma once

// One scenario run as a stream of simulated frames (DESIGN §1): the world
// rendered by the off-screen renderer through the scenario's sensor
// profile, the noisy odometry the robot would report, and the oracle's
// ground truth for the true pose. Nothing of a run is held beyond the
// current frame except the driven poses (a few bytes per frame), so memory
// is flat in the run length. Used by `monofrontier dataset` (written to
// disk) and by the harness (fed to the detectors in memory).

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/status.h"
#include "dataset/dataset.h"
#include "oracle/oracle.h"
#include "renderer/gl_context.h"
#include "renderer/scene_renderer.h"
#include "renderer/sensor_model.h"
#include "scenarios/odometry.h"
#include "scenarios/scenario.h"
#include "worlds/scene_mesh.h"

namespace monofrontier::harness {

struct SimulationOptions {
  bool sensor_effects = true;  // false: render through the "ideal" profile; default true
  int max_frames = 0;          // > 0: stop after this many frames; default 0 (all)
  int label_version = 2;       // the oracle's label version (OracleOptions), 1 or 2; default 2
  Status Check() const;
};

// One frame; the references stay valid until the next Next() call.
struct SimulatedFrame {
  int index = 0;
  double t = 0.0;                       // seconds from the run's start
  Pose2 truth_pose, odometry_pose;      // base poses, world frame
  Eigen::Isometry3d world_from_camera_truth = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_from_camera_odometry = Eigen::Isometry3d::Identity();
  const renderer::RenderBuffers* buffers = nullptr;  // rgb, depth, class, instance
  const oracle::FrameTruth* truth = nullptr;         // the oracle at the true pose
  double path_m = 0.0;                  // metres driven so far (true poses)
  double render_ms = 0.0, oracle_ms = 0.0;
};

class SimulatedRun {
 public:
  // `context` must outlive the run and be current on the calling thread.
  // Errors: the scenario's (world, trajectory), the renderer's, the oracle's.
  static Result<std::unique_ptr<SimulatedRun>> Create(renderer::GlContext* context,
                                                      const scenarios::Scenario& scenario,
                                                      const SimulationOptions& options);
  // Renders the next frame; false when the run is over.
  Result<bool> Next(SimulatedFrame* frame);

  int frames() const { return frames_; }  // how many Next() will return
  const scenarios::ResolvedScenario& resolved() const { return resolved_; }
  const worlds::World& world() const { return resolved_.world; }
  const oracle::Oracle& oracle() const { return oracle_; }
  const std::vector<Pose2>& driven() const { return driven_; }
  const oracle::FrameTruth& last_truth() const { return truth_; }

 private:
  SimulatedRun(scenarios::ResolvedScenario resolved, oracle::Oracle oracle,
               renderer::SensorSimulator sensor, scenarios::OdometryModel odometry)
      : resolved_(std::move(resolved)),
        oracle_(std::move(oracle)),
        sensor_(std::move(sensor)),
        odometry_(std::move(odometry)) {}

  scenarios::ResolvedScenario resolved_;
  oracle::Oracle oracle_;
  renderer::SensorSimulator sensor_;
  scenarios::OdometryModel odometry_;
  std::unique_ptr<renderer::SceneRenderer> renderer_;
  renderer::RenderBuffers buffers_;
  oracle::FrameTruth truth_;
  std::vector<Pose2> driven_;
  int frames_ = 0, next_ = 0;
  double previous_t_ = 0.0, path_m_ = 0.0;
};

// The oracle's visible edges as dataset records (what scoring matches).
std::vector<dataset::EdgeRecord> EdgeRecords(const oracle::FrameTruth& truth);

// The oracle options a scenario implies (robot radius and height).
oracle::OracleOptions OracleOptionsFor(const scenarios::Scenario& scenario, int label_version = 2);

// The renderer options of a scenario's run: its camera, the material
// textures seeded from its seed.
renderer::RendererOptions RendererOptionsFor(const scenarios::Scenario& scenario);

// The odometry a scenario's run reports: its noise, seeded from its seed.
scenarios::OdometryModel OdometryModelFor(const scenarios::Scenario& scenario);

}  // namespace monofrontier::harness
