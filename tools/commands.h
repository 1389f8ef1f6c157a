#pragma once

// The `monofrontier` subcommands as library functions: the binary only
// parses flags into these options structs and calls RunXxx (DESIGN §8.9),
// so tests call exactly what users run.

#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scoring/bounds.h"

#include "core/camera.h"
#include "core/status.h"
#include "renderer/gl_context.h"
#include "renderer/scene_renderer.h"
#include "worlds/mesh_export.h"

namespace monofrontier::tools {

// Test hook of the command boundary (DESIGN §8.3): `main` calls it with the
// environment variable MONOFRONTIER_TEST_THROW once the flags are parsed.
// "opencv", "yaml" and "json" make that library really throw (an image
// encoder that does not exist, an unclosed YAML sequence, an unclosed JSON
// object); "bad_alloc" throws std::bad_alloc and "other" an int, so that a
// test sees the boundary turn each into "error: <command>: <what>" and exit
// status 1. Null or empty: nothing. Any other value throws
// std::invalid_argument naming it.
void ThrowForTest(const char* kind);

// Parses "X,Y,YAW_DEG" (metres, metres, degrees) into a pose.
Result<Pose2> ParsePose(const std::string& text);
// Parses "FX,FY,CX,CY,WIDTH,HEIGHT" (pixels) into pinhole intrinsics.
Status ParseIntrinsics(const std::string& text, CameraIntrinsics* camera);
// Parses "K1,K2,P1,P2,K3" (OpenCV's Brown order) into a distortion model.
Result<Distortion> ParseDistortion(const std::string& text);
// Parses a "--set NAME=VALUE" parameter override. Errors:
// `--set: expected NAME=VALUE, got "x"`, `--set NAME: ...` (the number).
Result<std::pair<std::string, double>> ParseParameterOverride(const std::string& text);

struct RenderCommandOptions {
  std::string world_path;                       // world YAML file
  std::optional<Pose2> pose;                    // default: the world's start
  renderer::GlBackend gl = renderer::GlBackend::kOsMesa;
  std::string out = "out/render";               // directory (file with topdown)
  uint64_t seed = 0;                            // material textures
  std::map<std::string, double> parameters;     // world parameter overrides
  bool topdown = false;                         // write the plan image instead
  double pixels_per_metre = 50.0;               // plan image scale
  CameraIntrinsics camera;                      // default Kinect v1 RGB
  CameraMount mount;                            // default TurtleBot 1 Kinect
  // The world's lighting model, or either one (--lighting), and where baked
  // lightmaps are cached.
  renderer::LightingChoice lighting = renderer::LightingChoice::kWorld;
  std::string lightmap_cache_dir = renderer::DefaultLightmapCacheDir();
  // The sensor profile the colour image goes through (--sensor). A profile
  // other than "ideal" captures sensor_frames frames at 30 Hz from the
  // still camera, the noise seeded by `seed`, and writes the last one: its
  // auto-exposure and white balance have adapted over them.
  std::string sensor = "ideal";
  int sensor_frames = 60;                       // >= 1

  Status Check() const;
};
// Writes rgb.png, depth.png, class.png, instance.png, camera.yaml and
// instances.yaml into `out` (each atomically), or the plan image to `out`.
Status RunRender(const RenderCommandOptions& options, std::ostream& log);

struct BenchRenderOptions {
  std::string world_path;
  int frames = 300;                             // rendered frames, >= 1
  renderer::GlBackend gl = renderer::GlBackend::kOsMesa;
  uint64_t seed = 0;
  renderer::LightingChoice lighting = renderer::LightingChoice::kWorld;
  std::string lightmap_cache_dir = renderer::DefaultLightmapCacheDir();

  Status Check() const;
};
struct BenchRenderResult {
  int frames = 0;
  double seconds = 0.0;       // wall time of the render+readback loop
  double frames_per_s = 0.0;
  // CPU time of the whole process (this thread and the driver's rasterizer
  // threads) per frame of that loop: steadier than the wall time on a
  // shared machine, where other processes take cores away.
  double cpu_ms_per_frame = 0.0;
};
// Renders `frames` frames from the start pose, sweeping the heading by
// +-15 degrees so no two consecutive frames are identical, every buffer read
// back; prints progress, "cpu_ms_per_frame=<number>" and, last,
// "frames_per_s=<number>".
Result<BenchRenderResult> RunBenchRender(const BenchRenderOptions& options, std::ostream& log);

struct BenchBakeOptions {
  std::vector<std::string> world_paths;         // >= 1
  renderer::BakeSettings bake;                  // texel_m, threads, samples
  std::map<std::string, double> parameters;     // applied to every world that has them

  Status Check() const;
};
struct BenchBakeResult {
  std::vector<double> seconds;  // per world, wall time of BakeLightmap
  double max_seconds = 0.0;
};
// Bakes every world's lightmap (never from the cache) and prints per world
// its triangles, atlas size, used texels and seconds; last line
// "bake_s_max=<seconds>".
Result<BenchBakeResult> RunBenchBake(const BenchBakeOptions& options, std::ostream& log);

struct ExportCommandOptions {
  std::string world_path;
  std::string out;                              // .glb, .gltf, .obj or .ply
  std::map<std::string, double> parameters;
  // glTF: embed every material's texture (the renderer's, from `seed` at
  // texture_size pixels) as an image; false = base colours only.
  bool textures = true;
  uint64_t seed = 0;
  int texture_size = 256;                       // [1, 4096]

  Status Check() const;
};
Status RunExport(const ExportCommandOptions& options, std::ostream& log);

// The textures the renderer would make for every material key `mesh` uses
// (renderer/material_textures.h, same seed and size), for ExportSceneMesh.
Result<worlds::MeshExportOptions> RendererTextures(const worlds::World& world,
                                                   const worlds::SceneMesh& mesh, uint64_t seed,
                                                   int texture_size);

// GL vendor/renderer/version of each backend that works, library versions.
Status RunInfo(std::ostream& log);

struct DemoOptions {
  std::string worlds_dir;                       // folder of the canonical worlds
  std::string out = "out/demo";
  renderer::GlBackend gl = renderer::GlBackend::kOsMesa;
  // When set: this scenario is rendered into `out`/dataset and the detector
  // (shipped model) runs on it into `out`/detect.
  std::string scenario;
  int scenario_frames = 90;

  Status Check() const;
};
// Renders every canonical world from its start pose and its plan image into
// `out`, printing each file written; then the optional detection demo.
Status RunDemo(const DemoOptions& options, std::ostream& log);

// The canonical world names, in demo order.
const std::vector<std::string>& CanonicalWorlds();

// "a,b, c" -> {"a", "b", "c"} (empty items dropped).
std::vector<std::string> SplitList(const std::string& text);

// The paper's tables of a results.json on the terminal (report::PrintTables).
void PrintResultTables(const nlohmann::json& results, std::ostream& out);

// What `suite` and `run` do after scoring (DESIGN §5.9): print the runs a
// method failed on, check `bounds` (when given; pooled bounds only when
// `pooled`, i.e. the whole suite ran) printing every violated bound with
// where and by how much, and write the JUnit XML to `junit` (when not
// empty). Returns the exit status: 0 when every bound held and no run
// failed, 3 otherwise.
Result<int> CheckSuiteResults(const nlohmann::json& results,
                              const std::optional<scoring::Bounds>& bounds,
                              const std::string& junit, bool pooled, std::ostream& out);

}  // namespace monofrontier::tools
