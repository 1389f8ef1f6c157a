// monofrontier: one dispatcher binary; each subcommand parses its flags into
// an options struct and calls the matching tools::RunXxx.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "core/text.h"

#include "harness/harness.h"
#include "scoring/methods.h"
#include "tools/commands.h"
#include "tools/dataset_command.h"
#include "tools/detect_command.h"
#include "tools/realism_command.h"
#include "tools/score_command.h"
#include "worlds/world_loader.h"

namespace mf = monofrontier;

namespace {

int Fail(const mf::Error& error) {
  std::cerr << "error: " << error.message << "\n";
  return 1;
}

// Adds --set NAME=VALUE (repeatable) to `cmd`.
void AddParameterFlag(CLI::App* cmd, std::vector<std::string>* sets) {
  cmd->add_option("--set", *sets,
                  "Override a world parameter, NAME=VALUE (repeatable), e.g. "
                  "--set door_angle_deg=45")
      ->type_name("NAME=VALUE");
}

mf::Result<std::map<std::string, double>> ParseSets(const std::vector<std::string>& sets) {
  std::map<std::string, double> out;
  for (const std::string& s : sets) {
    MF_ASSIGN_OR_RETURN(auto kv, mf::tools::ParseParameterOverride(s));
    out[kv.first] = kv.second;
  }
  return out;
}

// Unsigned flags (seeds): CLI11 would wrap "-1" to 2^64 - 1.
CLI::Validator NonNegativeInteger() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        return digits ? "" : "must be a whole number >= 0, got " + text;
      },
      "UINT");
}

void AddGlFlag(CLI::App* cmd, std::string* gl) {
  cmd->add_option("--gl", *gl, "OpenGL backend: osmesa (default) or egl (surfaceless)")
      ->check(CLI::IsMember({"osmesa", "egl"}))
      ->capture_default_str();
}

// --lighting world|vertex|baked: the lighting model (DESIGN §3.6).
void AddLightingFlag(CLI::App* cmd, std::string* lighting) {
  cmd->add_option("--lighting", *lighting,
                  "Lighting model: world (the world's lighting.model), vertex or baked")
      ->check(CLI::IsMember({"world", "vertex", "baked"}))
      ->capture_default_str();
}

// The subcommand being run, for errors that escape it: "render", "bench detect".
std::string CommandName(const CLI::App& app) {
  std::string name;
  const CLI::App* at = &app;
  while (true) {
    const auto used = at->get_subcommands();
    if (used.empty()) break;
    at = used.front();
    name += (name.empty() ? "" : " ") + at->get_name();
  }
  return name.empty() ? "monofrontier" : name;
}

int Main(int argc, char** argv, CLI::App& app);

}  // namespace

// The command boundary (DESIGN §8.3): every exception that escapes a command
// (OpenCV, yaml-cpp, assimp, std allocation) becomes "error: <command>:
// <what>" and exit status 1, never an abort.
int main(int argc, char** argv) {
  CLI::App app{
      "MonoFrontier: monocular CRF frontier detection and its simulation harness.\n"
      "Run 'monofrontier <command> --help' for a command's flags."};
  try {
    return Main(argc, argv, app);
  } catch (const std::bad_alloc&) {
    std::cerr << "error: " << CommandName(app) << ": out of memory\n";
  } catch (const cv::Exception& e) {
    std::cerr << "error: " << CommandName(app) << ": OpenCV: " << e.err << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << CommandName(app) << ": " << e.what() << "\n";
  } catch (...) {
    std::cerr << "error: " << CommandName(app) << ": unknown exception\n";
  }
  return 1;
}

namespace {

int Main(int argc, char** argv, CLI::App& app) {
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(MONOFRONTIER_VERSION));

  // info
  CLI::App* info = app.add_subcommand("info", "GL backends that work and library versions");

  // render
  mf::tools::RenderCommandOptions render;
  std::string render_pose, render_gl = "osmesa";
  std::vector<std::string> render_sets;
  CLI::App* render_cmd = app.add_subcommand(
      "render", "Render a world from a pose (rgb, depth, class, instance, camera.yaml), or its "
                "top-down plan with --topdown");
  render_cmd->add_option("world", render.world_path, "World YAML file")->required();
  render_cmd->add_option("--pose", render_pose,
                         "Robot pose X,Y,YAW_DEG (metres, metres, degrees); default: the "
                         "world's start pose")
      ->type_name("X,Y,YAW_DEG");
  AddGlFlag(render_cmd, &render_gl);
  render_cmd->add_option("--out", render.out,
                         "Output directory (with --topdown: the PNG file)")
      ->capture_default_str();
  render_cmd->add_option("--seed", render.seed, "Seed of the procedural materials")
      ->check(NonNegativeInteger())
      ->capture_default_str();
  render_cmd->add_flag("--topdown", render.topdown, "Write the floor plan picture to --out");
  render_cmd->add_option("--pixels-per-metre", render.pixels_per_metre,
                         "Scale of the --topdown plan")
      ->capture_default_str();
  AddParameterFlag(render_cmd, &render_sets);
  std::string render_lighting = "world";
  AddLightingFlag(render_cmd, &render_lighting);
  std::string render_intrinsics, render_distortion;
  render_cmd->add_option("--intrinsics", render_intrinsics,
                         "Pinhole camera FX,FY,CX,CY,WIDTH,HEIGHT in pixels; default "
                         "525,525,319.5,239.5,640,480 (Kinect v1 RGB)")
      ->type_name("FX,FY,CX,CY,W,H");
  render_cmd->add_option("--distortion", render_distortion,
                         "Brown lens distortion K1,K2,P1,P2,K3 (OpenCV order), applied exactly; "
                         "default none")
      ->type_name("K1,K2,P1,P2,K3");
  double render_pitch_deg = 0.0;
  render_cmd->add_option("--camera-height", render.mount.height,
                         "Optical centre above the floor, metres")
      ->capture_default_str();
  render_cmd->add_option("--pitch-deg", render_pitch_deg,
                         "Camera pitch in degrees, positive looks down")
      ->capture_default_str();
  render_cmd->add_option("--sensor", render.sensor,
                         "Sensor profile of the colour image (ideal, kinect_v1, "
                         "kinect_v1_motion_blur, low_light)")
      ->capture_default_str();
  render_cmd->add_option("--sensor-frames", render.sensor_frames,
                         "With a --sensor other than ideal: frames captured at 30 Hz from the "
                         "still camera, the last written (exposure and white balance adapt)")
      ->capture_default_str();

  // bench render
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print numbers");
  bench->require_subcommand(1);
  mf::tools::BenchRenderOptions bench_render;
  std::string bench_gl = "osmesa";
  CLI::App* bench_render_cmd = bench->add_subcommand(
      "render", "Render N frames with every buffer read back; last line frames_per_s=<n>");
  bench_render_cmd->add_option("world", bench_render.world_path, "World YAML file")->required();
  bench_render_cmd->add_option("--frames", bench_render.frames, "Frames to render")
      ->capture_default_str();
  AddGlFlag(bench_render_cmd, &bench_gl);
  bench_render_cmd->add_option("--seed", bench_render.seed, "Seed of the procedural materials")
      ->check(NonNegativeInteger())
      ->capture_default_str();
  std::string bench_lighting = "world";
  AddLightingFlag(bench_render_cmd, &bench_lighting);

  // bench bake
  mf::tools::BenchBakeOptions bench_bake;
  std::vector<std::string> bake_sets;
  CLI::App* bench_bake_cmd = bench->add_subcommand(
      "bake", "Bake the lightmaps of worlds (no cache); last line bake_s_max=<seconds>");
  bench_bake_cmd->add_option("worlds", bench_bake.world_paths, "World YAML files")->required();
  bench_bake_cmd->add_option("--texel-m", bench_bake.bake.texel_m, "Texel size, metres")
      ->capture_default_str();
  bench_bake_cmd->add_option("--threads", bench_bake.bake.threads,
                             "Bake threads (0 = every core)")
      ->capture_default_str();
  bench_bake_cmd->add_option("--light-samples", bench_bake.bake.light_samples,
                             "Shadow rays per light with a radius")
      ->capture_default_str();
  bench_bake_cmd->add_option("--gather-samples", bench_bake.bake.gather_samples,
                             "Bounce and occlusion rays per texel")
      ->capture_default_str();
  bench_bake_cmd->add_option("--shadow-probes", bench_bake.bake.shadow_probes,
                             "Shadow rays traced first per soft light (0 = trace every sample)")
      ->capture_default_str();
  AddParameterFlag(bench_bake_cmd, &bake_sets);

  // bench realism
  mf::tools::BenchRealismOptions bench_realism;
  std::string realism_gl = "osmesa";
  bool realism_list_poses = false;
  std::string realism_size = "160x120";
  CLI::App* bench_realism_cmd = bench->add_subcommand(
      "realism",
      "The realistic render against a Blender Cycles reference of the same scene (cached); last "
      "line luminance_error=<n>");
  bench_realism_cmd->add_option("world", bench_realism.world_path, "World YAML file")->required();
  bench_realism_cmd->add_option("--pose", bench_realism.pose,
                                "start, a named pose of the world, start_left35 or start_right35")
      ->capture_default_str();
  bench_realism_cmd->add_option("--samples", bench_realism.samples,
                                "Cycles samples per pixel of each render")
      ->capture_default_str();
  bench_realism_cmd->add_option("--renders", bench_realism.renders,
                                "Independent Cycles renders averaged (their halves give the noise)")
      ->capture_default_str();
  bench_realism_cmd->add_option("--size", realism_size, "Image size WxH")->capture_default_str();
  bench_realism_cmd->add_option("--reference-dir", bench_realism.reference_dir,
                                "Cache of the Cycles references")
      ->capture_default_str();
  bench_realism_cmd->add_option("--out", bench_realism.out,
                                "Output folder (side-by-side images, Blender's scene files)")
      ->capture_default_str();
  bench_realism_cmd->add_option("--blender", bench_realism.blender,
                                "Blender executable (\"\" = never run it: cached references only)")
      ->capture_default_str();
  bench_realism_cmd->add_flag("--render", bench_realism.force_render,
                              "Render the reference again even when the cached one matches");
  bench_realism_cmd->add_flag("--update-figures", bench_realism.update_figures,
                              "Rewrite the cached reference's figures of the renderer from this "
                              "run (after a deliberate change of the renderer's pixels)");
  bench_realism_cmd->add_option("--blender-threads", bench_realism.blender_threads,
                                "Cycles render threads")
      ->capture_default_str();
  bench_realism_cmd->add_flag("--list-poses", realism_list_poses,
                              "Print the three standard pose names of the world and exit");
  AddGlFlag(bench_realism_cmd, &realism_gl);
  mf::tools::RealismSheetOptions realism_sheet;
  CLI::App* realism_sheet_cmd = bench->add_subcommand(
      "realism-sheet",
      "Contact sheet: every canonical world before (vertex), after (baked) and in Cycles");
  realism_sheet_cmd->add_option("--worlds", realism_sheet.worlds_dir,
                                "Folder of the plain worlds (realistic/ inside)")
      ->capture_default_str();
  realism_sheet_cmd->add_option("--out", realism_sheet.out, "Output PNG")->capture_default_str();
  realism_sheet_cmd->add_option("--reference-dir", realism_sheet.bench.reference_dir,
                                "Cache of the Cycles references")
      ->capture_default_str();

  // export
  mf::tools::ExportCommandOptions export_opts;
  std::vector<std::string> export_sets;
  CLI::App* export_cmd =
      app.add_subcommand("export", "Write a world as a mesh file for Blender or MeshLab");
  export_cmd->add_option("world", export_opts.world_path, "World YAML file")->required();
  export_cmd->add_option("--out", export_opts.out, "Output mesh: .glb, .gltf, .obj or .ply")
      ->required();
  AddParameterFlag(export_cmd, &export_sets);
  bool export_no_textures = false;
  export_cmd->add_flag("--no-textures", export_no_textures,
                       "glTF: base colours only, no embedded texture images");
  export_cmd->add_option("--seed", export_opts.seed,
                         "Seed of the procedural textures (as render --seed)")
      ->check(NonNegativeInteger())
      ->capture_default_str();
  export_cmd->add_option("--texture-size", export_opts.texture_size,
                         "Pixels per side of each embedded texture")
      ->capture_default_str();

  // demo
  mf::tools::DemoOptions demo;
  std::string demo_gl = "osmesa";
  CLI::App* demo_cmd = app.add_subcommand(
      "demo", "Render every canonical world from its start pose, and its plan");
  demo_cmd->add_option("--worlds", demo.worlds_dir, "Folder holding the canonical worlds")
      ->required();
  demo_cmd->add_option("--out", demo.out, "Output directory")->capture_default_str();
  AddGlFlag(demo_cmd, &demo_gl);
  demo_cmd->add_option("--scenario", demo.scenario,
                       "Also render this scenario and run the detector on it");
  demo_cmd->add_option("--scenario-frames", demo.scenario_frames, "Frames of that scenario")
      ->capture_default_str();

  // dataset
  mf::tools::DatasetCommandOptions dataset_opts;
  std::string dataset_gl = "osmesa";
  CLI::App* dataset_cmd = app.add_subcommand(
      "dataset", "Render scenario runs into TUM RGB-D-style datasets with ground truth");
  dataset_cmd->add_option("input", dataset_opts.input, "Scenario or suite YAML file")->required();
  dataset_cmd->add_option("--out", dataset_opts.out, "Output folder (one sub-folder per run)")
      ->required();
  dataset_cmd->add_option("--jobs", dataset_opts.jobs,
                          "Parallel workers, one GL context each; output is identical for any "
                          "value")
      ->capture_default_str();
  dataset_cmd->add_flag("--resume", dataset_opts.resume,
                        "Skip runs already complete, redo partial ones");
  dataset_cmd->add_option("--max-frames", dataset_opts.max_frames,
                          "Stop each run after N frames (0 = the whole trajectory)")
      ->capture_default_str();
  dataset_cmd->add_flag("--no-sensor-effects{false}", dataset_opts.sensor_effects,
                        "Use the ideal sensor whatever the scenario says");
  AddGlFlag(dataset_cmd, &dataset_gl);

  // oracle
  mf::tools::OracleCommandOptions oracle_opts;
  CLI::App* oracle_cmd = app.add_subcommand(
      "oracle", "Top-down picture of the ground-truth frontiers at one frame of a scenario");
  oracle_cmd->add_option("scenario", oracle_opts.scenario, "Scenario YAML file")->required();
  oracle_cmd->add_option("--frame", oracle_opts.frame, "Frame to draw, >= 0 (default: the last)");
  oracle_cmd->add_option("--out", oracle_opts.out, "Output PNG file")->required();

  // detect
  mf::tools::DetectCommandOptions detect_opts;
  CLI::App* detect_cmd = app.add_subcommand(
      "detect", "Run the CRF frontier detector on a dataset, a video or images");
  detect_cmd->add_option("--dataset", detect_opts.dataset,
                         "Folder in the TUM RGB-D layout (rgb.txt, odometry.txt, calibration.yaml)");
  detect_cmd->add_option("--video", detect_opts.video, "Video file (needs --odometry, --calibration)");
  detect_cmd->add_option("--images", detect_opts.images,
                         "Image glob, e.g. 'frames/*.png' (needs --odometry, --calibration); "
                         "numeric file names are timestamps");
  detect_cmd->add_option("--odometry", detect_opts.odometry,
                         "TUM pose file 'timestamp tx ty tz qx qy qz qw' (camera in world, z up); "
                         "with --dataset: a file name inside it replacing odometry.txt");
  detect_cmd->add_option("--calibration", detect_opts.calibration, "calibration.yaml");
  detect_cmd->add_option("--fps", detect_opts.fps,
                         "Frame rate for video/images timestamps (default: the calibration's)");
  detect_cmd->add_option("--max-odometry-gap", detect_opts.max_odometry_gap_s,
                         "Largest odometry gap to interpolate across, seconds")
      ->capture_default_str();
  detect_cmd->add_option("--model", detect_opts.model,
                         "CRF model YAML (default: detector/models/default.yaml)");
  detect_cmd->add_option("--out", detect_opts.out, "Output folder")->capture_default_str();
  detect_cmd->add_option("--flow", detect_opts.flow,
                         "Optical flow: dis (fast default), deepflow, dualtvl1, farneback")
      ->capture_default_str();
  detect_cmd->add_flag("--base-triangulation", detect_opts.base_triangulation,
                       "Move lines' lower ends to the base triangulated from their tracks' motion, "
                       "and take the parallax's depth from it (off by default: DESIGN §2.2)");
  detect_cmd->add_flag("--clip-windows", detect_opts.clip_windows,
                       "Clip the parallax strips and floor boxes of a line at its neighbouring "
                       "tracked lines (off by default: DESIGN §2.2)");
  detect_cmd->add_flag("--faint-lines", detect_opts.faint_lines,
                       "Also find vertical edges too faint for the line stage under sensor "
                       "noise (rows averaged by 16, a box derivative; off by default: DESIGN "
                       "§2.1)");
  detect_cmd->add_flag("--no-overlays{false}", detect_opts.overlays,
                       "Skip overlay images and overlay.avi");
  detect_cmd->add_flag("--show-floor", detect_opts.show_floor,
                       "Tint the overlays blue by the floor segmenter's P(floor) and write it as "
                       "floor/<timestamp>.png (255 = floor)");
  detect_cmd->add_option("--max-frames", detect_opts.max_frames, "Stop after N frames (0 = all)");
  detect_cmd->add_option("--threads", detect_opts.opencv_threads,
                         "OpenCV threads: 1 gives the same tracks on every host (as the "
                         "harness); 0 = OpenCV's default")
      ->capture_default_str();

  // train
  mf::tools::TrainCommandOptions train_opts;
  CLI::App* train_cmd = app.add_subcommand(
      "train", "Fit the CRF model (likelihoods, transitions, lambdas) on a training suite");
  train_cmd->add_option("input", train_opts.input,
                        "Suite or scenario YAML (rendered first), or a folder of dataset runs")
      ->required();
  train_cmd->add_option("--out", train_opts.out, "Model YAML to write")->required();
  train_cmd->add_option("--data", train_opts.data, "Where a suite is rendered (reused)")
      ->capture_default_str();
  train_cmd
      ->add_option("--jobs", train_opts.jobs,
                   "Parallel workers: rendering a suite, then the detector over the runs (the "
                   "same model for any value)")
      ->capture_default_str();
  train_cmd->add_option("--max-frames", train_opts.max_frames, "Frames per run (0 = all)");
  train_cmd->add_option("--flow", train_opts.flow, "Optical flow method")->capture_default_str();
  train_cmd->add_flag("--base-triangulation", train_opts.base_triangulation,
                      "Run the detector with detect's --base-triangulation (not with --sequences)");
  train_cmd->add_flag("--clip-windows", train_opts.clip_windows,
                      "Run the detector with detect's --clip-windows (not with --sequences)");
  train_cmd->add_flag("--faint-lines", train_opts.faint_lines,
                      "Run the detector with detect's --faint-lines (not with --sequences)");
  train_cmd
      ->add_option("--features", train_opts.features,
                   "The model's features, comma-separated cue names (default: every cue of the "
                   "observation: floor_spread, abs_floor_spread, flow_spread, ...)")
      ->delimiter(',');
  CLI::Option* fraction_opt =
      train_cmd
          ->add_option("--validation-fraction", train_opts.validation_fraction,
                       "Fraction of the runs held out for validation, by FNV-1a hash of the run "
                       "name; the fit and validation FP/FN are printed")
          ->capture_default_str();
  train_cmd
      ->add_option("--validation-fold", train_opts.validation_fold,
                   "K/N: hold out fold K of N equal folds of the same hash instead (k-fold "
                   "cross-validation; 4/4 is the default split)")
      ->excludes(fraction_opt);
  train_cmd->add_flag("--sequences", train_opts.sequences,
                      "input is a folder of sequence files (*.jsonl, one per run) written by "
                      "`suite --sequences-out`: fit on what a ladder rung observed");
  train_cmd->add_option("--sequences-out", train_opts.sequences_out,
                        "Also write every run's labelled tracks to DIR/<run>.jsonl, the input of "
                        "a later `train DIR --sequences` (no detector run)");
  train_cmd->add_option("--bins", train_opts.bins,
                        "Histogram bins per feature (quantile edges), 1..1000")
      ->capture_default_str();
  train_cmd->add_option("--l2", train_opts.l2_weight,
                        "Weight of the L2 penalty on the lambdas, per step, >= 0")
      ->capture_default_str();
  train_cmd
      ->add_option("--lambda-steps", train_opts.lambda_steps,
                   "Comma-separated step boundaries B1,B2,...: a track's steps [0, B1), [B1, B2), "
                   "... and the rest each get their own lambda per feature (default: one)")
      ->delimiter(',');
  train_cmd->add_flag("--track-weighting", train_opts.track_weighting,
                      "Every track weighs the same in the fit, whatever its length (as in the "
                      "per-track rates)");

  // bench detect
  mf::tools::BenchDetectOptions bench_detect;
  // run / suite / merge (the harness)
  mf::harness::HarnessOptions harness_opts;
  std::string harness_gl = "osmesa", harness_methods = mf::scoring::kShippedMethod,
              harness_shard = "1/1",
              harness_runs;
  std::vector<std::string> harness_method_models;
  bool harness_no_reports = false, harness_quiet = false;
  std::vector<std::string> harness_externals;
  std::string harness_bounds, harness_junit;
  auto add_harness_flags = [&](CLI::App* cmd, bool suite) {
    cmd->add_option("input", harness_opts.input,
                    suite ? "Suite YAML (e.g. scenarios/paper.yaml) or a scenario"
                          : "Scenario YAML (e.g. scenarios/corridor_30deg_2m.yaml)")
        ->required();
    cmd->add_option("--out", harness_opts.out,
                    std::string("Output folder (results.json, table.md, report.html, runs/); "
                                "default ") + (suite ? "out/suite" : "out/run"));
    cmd->add_option("--methods", harness_methods,
                    "Comma-separated methods: " + mf::scoring::MethodNameList() +
                        " (harness/README.md)")
        ->capture_default_str();
    cmd->add_option("--model", harness_opts.model,
                    "CRF model YAML (default: the shipped detector/models/default.yaml)");
    cmd->add_option("--method-model", harness_method_models,
                    "NAME=FILE: the crf method NAME uses the model FILE instead of --model "
                    "(e.g. a ladder rung's own model, DESIGN §5.7); repeatable");
    cmd->add_option("--sequences-out", harness_opts.sequences_out,
                    "Write what every track method's tracks observed, labelled, to "
                    "DIR/<method>/<run>.jsonl (input of `train --sequences`)");
    cmd->add_option("--max-frames", harness_opts.max_frames, "Stop each run after N frames (0 = all)")
        ->capture_default_str();
    cmd->add_option("--overlays", harness_opts.overlays, "Overlay frames saved per run (0..10)")
        ->capture_default_str();
    cmd->add_option("--labels", harness_opts.label_version,
                    "Oracle label version the truth uses (DESIGN §4): 2 = occlusion frontiers, "
                    "1 = any frontier cell within r_f (kept for one round); results.json also "
                    "scores the other version under alt_labels")
        ->check(CLI::IsMember({1, 2}))
        ->capture_default_str();
    cmd->add_option("--external", harness_externals,
                    "An external method NAME=COMMAND (repeatable): COMMAND is run per run on an "
                    "export of its frames (images, odometry, calibration; no ground truth), split "
                    "into words without a shell, {dataset} and {out} replaced by its folders; it "
                    "writes {out}/tracks.jsonl (DESIGN §5.9)")
        ->type_name("NAME=COMMAND");
    cmd->add_option("--external-timeout", harness_opts.external_timeout_s,
                    "Time limit of one external method on one run, seconds (its process group "
                    "is killed and the run fails for it)")
        ->capture_default_str();
    cmd->add_flag("--keep-external", harness_opts.keep_external,
                  "Keep OUT/external/ (the exported datasets and the methods' outputs)");
    cmd->add_option("--bounds", harness_bounds,
                    "Bounds YAML (FP/FN rate maxima pooled and per cell, minimum line recall, "
                    "maximum median latency): exit status 3 when one fails or a method failed a "
                    "run");
    cmd->add_option("--junit", harness_junit,
                    "Write JUnit XML: a testsuite per method, a testcase per cell (failure = "
                    "violated bound, error = failed run)");
    cmd->add_flag("--no-reports", harness_no_reports, "Write results.json and runs/ only");
    cmd->add_flag("--quiet", harness_quiet, "No progress bar");
    AddGlFlag(cmd, &harness_gl);
    if (suite) {
      cmd->add_option("--jobs", harness_opts.jobs, "Parallel workers, one GL context each (1..64)")
          ->capture_default_str();
      cmd->add_option("--runs", harness_runs,
                      "Only these runs of the suite, comma-separated names "
                      "(e.g. ci/door_a0_d2_s2000)");
      cmd->add_option("--shard", harness_shard,
                      "Run the K-th of N deterministic slices (K/N, e.g. 3/8 for a job array); "
                      "combine with `monofrontier merge`")
          ->capture_default_str();
    }
  };
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Render, label, detect and score one scenario (results.json + report)");
  add_harness_flags(run_cmd, false);
  CLI::App* suite_cmd = app.add_subcommand(
      "suite", "Every run of a suite, scored into the paper's tables (results.json, table.md, report.html)");
  add_harness_flags(suite_cmd, true);
  mf::harness::MergeOptions merge_opts;
  bool merge_no_reports = false;
  CLI::App* merge_cmd =
      app.add_subcommand("merge", "Combine the output folders of `suite --shard` runs");
  merge_cmd->add_option("inputs", merge_opts.inputs, "Output folders of the shards")->required();
  merge_cmd->add_option("--out", merge_opts.out, "Merged output folder")->required();
  merge_cmd->add_flag("--no-reports", merge_no_reports, "Write results.json only");
  std::string merge_bounds, merge_junit;
  merge_cmd->add_option("--bounds", merge_bounds,
                        "Bounds YAML checked on the merged results (pooled included): exit "
                        "status 3 when one fails or a method failed a run");
  merge_cmd->add_option("--junit", merge_junit, "Write JUnit XML of the merged results");

  mf::tools::ScoreCommandOptions score_opts;
  CLI::App* score_cmd = app.add_subcommand(
      "score", "Score a tracks.jsonl against an exported dataset's ground truth (results.json)");
  score_cmd->add_option("--dataset", score_opts.dataset,
                        "A run folder written by `monofrontier dataset` (with edges.jsonl)")
      ->required();
  score_cmd->add_option("--tracks", score_opts.tracks, "The tracks.jsonl to score (DESIGN §5.9)")
      ->required();
  score_cmd->add_option("--out", score_opts.out,
                        "Write results.json and runs/<name>/run.json here");
  score_cmd->add_option("--name", score_opts.name, "The method's name in the results")
      ->capture_default_str();

  mf::tools::BenchSoakOptions bench_soak;
  CLI::App* bench_soak_cmd = bench->add_subcommand(
      "soak", "Many frames through one detector: resident memory and open file descriptors at "
              "the start, every 5000 frames and at the end (both must stay flat)");
  bench_soak_cmd->add_option("dataset", bench_soak.dataset, "Dataset folder")->required();
  bench_soak_cmd->add_option("--frames", bench_soak.frames, "Frames in all (the dataset repeats)")
      ->capture_default_str();
  bench_soak_cmd->add_option("--flow", bench_soak.flow, "Optical flow method")
      ->capture_default_str();
  bench_soak_cmd->add_option("--model", bench_soak.model, "CRF model YAML");

  CLI::App* bench_detect_cmd = bench->add_subcommand(
      "detect", "Detector per-stage timing on a dataset, one thread; last line ms_per_frame=<n>");
  bench_detect_cmd->add_option("dataset", bench_detect.dataset, "Dataset folder")->required();
  bench_detect_cmd->add_option("--flow", bench_detect.flow, "Optical flow method")
      ->capture_default_str();
  bench_detect_cmd->add_option("--frames", bench_detect.frames, "Frames (0 = all)");
  bench_detect_cmd->add_option("--model", bench_detect.model, "CRF model YAML");
  bench_detect_cmd->add_option("--repeat", bench_detect.repeat,
                               "Play the frames N times (long-stream memory check)")
      ->capture_default_str();

  // A first word that is no command: name it ("unknown command 'rendr'"),
  // not CLI11's "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      const std::string suggestion = mf::DidYouMean(argv[1], names);
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      return Fail(mf::Error{"unknown command '" + std::string(argv[1]) + "'" +
                            (suggestion.empty() ? " (commands: " + list + ")"
                                                : " (did you mean '" + suggestion + "'?)")});
    }
  }
  // Flag errors are errors like any other (DESIGN §8.3): "error: <command>:
  // <what>" and status 1, not CLI11's own exit codes. --help and --version
  // are "errors" with status 0 that CLI11 prints itself.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    return Fail(mf::Error{CommandName(app) + ": " + e.what()});
  }
  mf::tools::ThrowForTest(std::getenv("MONOFRONTIER_TEST_THROW"));

  if (detect_cmd->parsed()) {
    auto r = mf::tools::RunDetect(detect_opts, std::cout);
    return r.ok() ? 0 : Fail(r.error());
  }
  if (train_cmd->parsed()) {
    for (int i = 0; i < argc; ++i) train_opts.command_line += (i ? " " : "") + std::string(argv[i]);
    const mf::Status s = mf::tools::RunTrain(train_opts, std::cout);
    return s.ok() ? 0 : Fail(s.error());
  }
  if (score_cmd->parsed()) {
    auto r = mf::tools::RunScore(score_opts, std::cout);
    if (!r.ok()) return Fail(r.error());
    mf::tools::PrintResultTables(*r, std::cout);
    return 0;
  }
  if (bench_soak_cmd->parsed()) {
    auto r = mf::tools::RunBenchSoak(bench_soak, std::cout);
    return r.ok() ? 0 : Fail(r.error());
  }
  if (bench_detect_cmd->parsed()) {
    auto r = mf::tools::RunBenchDetect(bench_detect, std::cout);
    return r.ok() ? 0 : Fail(r.error());
  }

  if (run_cmd->parsed() || suite_cmd->parsed()) {
    if (harness_opts.out.empty()) harness_opts.out = suite_cmd->parsed() ? "out/suite" : "out/run";
    harness_opts.gl = *mf::renderer::ParseGlBackend(harness_gl);
    harness_opts.methods = mf::tools::SplitList(harness_methods);
    harness_opts.runs = mf::tools::SplitList(harness_runs);
    for (const std::string& item : harness_method_models) {
      auto name_file = mf::SplitNameValue(item, "--method-model", "NAME=FILE");
      if (!name_file.ok()) return Fail(name_file.error());
      const auto& [name, file] = *name_file;
      if (harness_opts.method_models.count(name)) {
        return Fail(mf::Error{"--method-model: \"" + name + "\" is given twice"});
      }
      harness_opts.method_models[name] = file;
    }
    harness_opts.reports = !harness_no_reports;
    harness_opts.progress = !harness_quiet;
    const mf::Status shard = mf::harness::ParseShard(harness_shard, &harness_opts.shard_index,
                                                     &harness_opts.shard_count);
    if (!shard.ok()) return Fail(shard.error());
    for (const std::string& flag : harness_externals) {
      auto external = mf::harness::ParseExternalMethod(flag);
      if (!external.ok()) return Fail(external.error());
      harness_opts.externals.push_back(*external);
    }
    std::optional<mf::scoring::Bounds> bounds;
    if (!harness_bounds.empty()) {  // read first: a bad file fails before any run
      auto b = mf::scoring::LoadBounds(harness_bounds);
      if (!b.ok()) return Fail(b.error());
      bounds = *b;
    }
    auto r = mf::harness::RunHarness(harness_opts, std::cout);
    if (!r.ok()) return Fail(r.error());
    mf::tools::PrintResultTables(r->results, std::cout);
    const bool whole = harness_opts.shard_count == 1 && harness_opts.runs.empty();
    auto status = mf::tools::CheckSuiteResults(r->results, bounds, harness_junit, whole, std::cout);
    if (!status.ok()) return Fail(status.error());
    return *status;
  }
  if (merge_cmd->parsed()) {
    merge_opts.reports = !merge_no_reports;
    std::optional<mf::scoring::Bounds> bounds;
    if (!merge_bounds.empty()) {
      auto b = mf::scoring::LoadBounds(merge_bounds);
      if (!b.ok()) return Fail(b.error());
      bounds = *b;
    }
    auto r = mf::harness::MergeResults(merge_opts, std::cout);
    if (!r.ok()) return Fail(r.error());
    mf::tools::PrintResultTables(*r, std::cout);
    auto status = mf::tools::CheckSuiteResults(*r, bounds, merge_junit, true, std::cout);
    if (!status.ok()) return Fail(status.error());
    return *status;
  }
  if (dataset_cmd->parsed()) {
    dataset_opts.gl = *mf::renderer::ParseGlBackend(dataset_gl);
    auto r = mf::tools::RunDataset(dataset_opts, std::cout);
    return r.ok() ? 0 : Fail(r.error());
  }
  if (oracle_cmd->parsed()) {
    const mf::Status s = mf::tools::RunOracle(oracle_opts, std::cout);
    return s.ok() ? 0 : Fail(s.error());
  }

  if (info->parsed()) {
    const mf::Status s = mf::tools::RunInfo(std::cout);
    return s.ok() ? 0 : Fail(s.error());
  }
  if (render_cmd->parsed()) {
    if (!render_pose.empty()) {
      auto pose = mf::tools::ParsePose(render_pose);
      if (!pose.ok()) return Fail(pose.error());
      render.pose = *pose;
    }
    auto sets = ParseSets(render_sets);
    if (!sets.ok()) return Fail(sets.error());
    render.parameters = *sets;
    render.gl = *mf::renderer::ParseGlBackend(render_gl);
    if (!render_intrinsics.empty()) {
      const mf::Status s = mf::tools::ParseIntrinsics(render_intrinsics, &render.camera);
      if (!s.ok()) return Fail(s.error());
    }
    if (!render_distortion.empty()) {
      auto d = mf::tools::ParseDistortion(render_distortion);
      if (!d.ok()) return Fail(d.error());
      render.camera.distortion = *d;
    }
    render.mount.pitch = render_pitch_deg * M_PI / 180.0;
    render.lighting = *mf::renderer::ParseLightingChoice(render_lighting);
    const mf::Status s = mf::tools::RunRender(render, std::cout);
    return s.ok() ? 0 : Fail(s.error());
  }
  if (bench_render_cmd->parsed()) {
    bench_render.gl = *mf::renderer::ParseGlBackend(bench_gl);
    bench_render.lighting = *mf::renderer::ParseLightingChoice(bench_lighting);
    auto r = mf::tools::RunBenchRender(bench_render, std::cout);
    return r.ok() ? 0 : Fail(r.error());
  }
  if (bench_realism_cmd->parsed()) {
    if (realism_list_poses) {
      auto world = mf::worlds::LoadWorld(bench_realism.world_path);
      if (!world.ok()) return Fail(world.error());
      for (const auto& [name, pose] : mf::tools::RealismPoses(*world)) std::cout << name << "\n";
      return 0;
    }
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(realism_size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x') {
      return Fail(mf::Error{"bench realism: --size: expected WxH, e.g. 320x240, got '" +
                            realism_size + "'"});
    }
    bench_realism.width = w;
    bench_realism.height = h;
    bench_realism.gl = *mf::renderer::ParseGlBackend(realism_gl);
    auto r = mf::tools::RunBenchRealism(bench_realism, std::cout);
    return r.ok() ? 0 : Fail(r.error());
  }
  if (realism_sheet_cmd->parsed()) {
    realism_sheet.bench.out = "out/realism";
    const mf::Status s = mf::tools::RunRealismSheet(realism_sheet, std::cout);
    return s.ok() ? 0 : Fail(s.error());
  }
  if (bench_bake_cmd->parsed()) {
    auto sets = ParseSets(bake_sets);
    if (!sets.ok()) return Fail(sets.error());
    bench_bake.parameters = *sets;
    auto r = mf::tools::RunBenchBake(bench_bake, std::cout);
    return r.ok() ? 0 : Fail(r.error());
  }
  if (export_cmd->parsed()) {
    auto sets = ParseSets(export_sets);
    if (!sets.ok()) return Fail(sets.error());
    export_opts.parameters = *sets;
    export_opts.textures = !export_no_textures;
    const mf::Status s = mf::tools::RunExport(export_opts, std::cout);
    return s.ok() ? 0 : Fail(s.error());
  }
  if (demo_cmd->parsed()) {
    demo.gl = *mf::renderer::ParseGlBackend(demo_gl);
    const mf::Status s = mf::tools::RunDemo(demo, std::cout);
    return s.ok() ? 0 : Fail(s.error());
  }
  return 0;
}

}  // namespace
