#include "tools/commands.h"

#include <sys/resource.h>

#include <assimp/version.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/version.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include "core/files.h"
#include "core/text.h"
#include "tools/dataset_command.h"
#include "tools/detect_command.h"
#include "dataset/dataset.h"
#include "renderer/material_textures.h"
#include "renderer/scene_renderer.h"
#include "renderer/sensor_model.h"
#include "worlds/mesh_export.h"
#include "worlds/plan_image.h"
#include "worlds/scene_mesh.h"
#include "worlds/world_loader.h"
#include "report/junit.h"
#include "report/report.h"

namespace monofrontier::tools {
namespace fs = std::filesystem;
namespace {

constexpr double kDegToRad = M_PI / 180.0;

Result<double> ParseNumber(const std::string& text, const std::string& what) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  return Error{what + ": expected a number, got '" + text + "'"};
}

Result<worlds::World> Load(const std::string& path, const std::map<std::string, double>& params) {
  worlds::WorldLoadOptions options;
  options.parameter_overrides = params;
  return worlds::LoadWorld(path, options);
}

std::string CameraYaml(const RenderCommandOptions& options, const Pose2& pose,
                       const Eigen::Isometry3d& world_from_camera) {
  YAML::Emitter y;
  y.SetDoublePrecision(10);
  y << YAML::BeginMap;
  y << YAML::Key << "world" << YAML::Value << options.world_path;
  y << YAML::Key << "seed" << YAML::Value << options.seed;
  const CameraIntrinsics& c = options.camera;
  y << YAML::Key << "intrinsics" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "width" << YAML::Value << c.width;
  y << YAML::Key << "height" << YAML::Value << c.height;
  y << YAML::Key << "fx" << YAML::Value << c.fx << YAML::Key << "fy" << YAML::Value << c.fy;
  y << YAML::Key << "cx" << YAML::Value << c.cx << YAML::Key << "cy" << YAML::Value << c.cy;
  y << YAML::EndMap;
  y << YAML::Key << "distortion" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << c.distortion.k1 << c.distortion.k2 << c.distortion.p1 << c.distortion.p2
    << c.distortion.k3 << YAML::EndSeq;
  y << YAML::Comment("Brown k1, k2, p1, p2, k3 (OpenCV order)");
  y << YAML::Key << "mount" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "height" << YAML::Value << options.mount.height;
  y << YAML::Key << "pitch_deg" << YAML::Value << options.mount.pitch / kDegToRad;
  y << YAML::EndMap;
  y << YAML::Key << "base_pose" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "x" << YAML::Value << pose.x << YAML::Key << "y" << YAML::Value << pose.y;
  y << YAML::Key << "yaw_deg" << YAML::Value << pose.yaw / kDegToRad << YAML::EndMap;
  const Eigen::Quaterniond q(world_from_camera.linear());
  const Eigen::Vector3d t = world_from_camera.translation();
  y << YAML::Key << "world_from_camera" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "translation" << YAML::Value << YAML::Flow << YAML::BeginSeq << t.x()
    << t.y() << t.z() << YAML::EndSeq;
  y << YAML::Key << "quaternion_xyzw" << YAML::Value << YAML::Flow << YAML::BeginSeq << q.x()
    << q.y() << q.z() << q.w() << YAML::EndSeq;
  y << YAML::EndMap;
  y << YAML::Key << "depth_png" << YAML::Value << "uint16, metres x 5000, 0 = no return";
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

std::string InstancesYaml(const worlds::SceneMesh& mesh) {
  YAML::Emitter y;
  y << YAML::BeginSeq;
  for (const worlds::InstanceInfo& i : mesh.instances) {
    y << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << i.id << YAML::Key
      << "class" << YAML::Value << worlds::ClassName(i.class_id) << YAML::Key << "class_id"
      << YAML::Value << static_cast<int>(i.class_id) << YAML::Key << "name" << YAML::Value
      << i.name << YAML::EndMap;
  }
  y << YAML::EndSeq;
  return std::string(y.c_str()) + "\n";
}

Status WritePlan(const worlds::World& world, double pixels_per_metre, const std::string& path,
                 std::ostream& log) {
  worlds::PlanImageOptions plan;
  plan.pixels_per_metre = pixels_per_metre;
  plan.pixels_per_metre_name = "--pixels-per-metre";
  MF_ASSIGN_OR_RETURN(auto image, worlds::RenderPlanImage(world, plan));
  MF_RETURN_IF_ERROR(WriteImageAtomic(path, image));
  log << "wrote " << path << "\n";
  return Status::Ok();
}

struct LiveRenderer {
  std::unique_ptr<renderer::GlContext> context;
  std::unique_ptr<renderer::SceneRenderer> renderer;
};

Result<LiveRenderer> MakeRenderer(const worlds::World& world, renderer::GlBackend gl,
                                  const renderer::RendererOptions& options,
                                  worlds::SceneMesh* mesh_out = nullptr) {
  MF_ASSIGN_OR_RETURN(auto mesh, worlds::BuildSceneMesh(world));
  MF_ASSIGN_OR_RETURN(auto context, renderer::TryCreateGlContext(gl));
  LiveRenderer live;
  live.context = std::move(context);
  MF_ASSIGN_OR_RETURN(auto r,
                      renderer::SceneRenderer::Create(live.context.get(), world, mesh, options));
  live.renderer = std::move(r);
  if (mesh_out != nullptr) *mesh_out = std::move(mesh);
  return live;
}

// Fixed BGR colours of the class ids (README "Class ids").
const cv::Vec3b kClassColours[worlds::kNumClasses] = {
    {0, 0, 0},        {180, 180, 180}, {90, 160, 230}, {40, 80, 160},  {20, 40, 90},
    {60, 120, 200},   {230, 180, 60},  {160, 60, 200}, {240, 240, 200}, {200, 120, 40}};

cv::Mat ColourClasses(const cv::Mat& classes) {
  cv::Mat out(classes.size(), CV_8UC3);
  for (int r = 0; r < classes.rows; ++r) {
    for (int c = 0; c < classes.cols; ++c) {
      const uint8_t id = classes.at<uint8_t>(r, c);
      out.at<cv::Vec3b>(r, c) = id < worlds::kNumClasses ? kClassColours[id] : cv::Vec3b(255, 0, 255);
    }
  }
  return out;
}

// Depth (metres) as a turbo colour map over 0..8 m; no return is black.
cv::Mat ColourDepth(const cv::Mat& depth) {
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8UC1, 255.0 / 8.0);
  cv::Mat out;
  cv::applyColorMap(scaled, out, cv::COLORMAP_TURBO);
  out.setTo(cv::Scalar(0, 0, 0), depth <= 0.0f);
  return out;
}

// `image` scaled to fit a w x h tile (letterboxed on white), with a caption.
cv::Mat Tile(const cv::Mat& image, int w, int h, const std::string& caption) {
  cv::Mat tile(h + 22, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double scale = std::min(static_cast<double>(w) / image.cols, static_cast<double>(h) / image.rows);
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(), scale, scale, cv::INTER_AREA);
  resized.copyTo(tile(cv::Rect((w - resized.cols) / 2, 22 + (h - resized.rows) / 2, resized.cols,
                               resized.rows)));
  cv::putText(tile, caption, cv::Point(4, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  return tile;
}

}  // namespace

void ThrowForTest(const char* kind) {
  if (kind == nullptr || *kind == '\0') return;
  const std::string k = kind;
  if (k == "opencv") {
    std::vector<uchar> bytes;
    cv::imencode(".no_such_format", cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)), bytes);
  } else if (k == "yaml") {
    YAML::Load("[1, 2");
  } else if (k == "json") {
    const nlohmann::json unclosed = nlohmann::json::parse("{\"a\": ");
    (void)unclosed;
  } else if (k == "bad_alloc") {
    throw std::bad_alloc();
  } else if (k == "other") {
    throw 42;
  }
  throw std::invalid_argument("MONOFRONTIER_TEST_THROW: unknown kind '" + k + "'");
}

Result<Pose2> ParsePose(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) parts.push_back(item);
  if (parts.size() != 3) {
    return Error{"--pose: expected X,Y,YAW_DEG (metres, metres, degrees), got '" + text + "'"};
  }
  Pose2 pose;
  MF_ASSIGN_OR_RETURN(auto x, ParseNumber(parts[0], "--pose X"));
  MF_ASSIGN_OR_RETURN(auto y, ParseNumber(parts[1], "--pose Y"));
  MF_ASSIGN_OR_RETURN(auto yaw, ParseNumber(parts[2], "--pose YAW_DEG"));
  pose.x = x;
  pose.y = y;
  pose.yaw = yaw * kDegToRad;
  return pose;
}

namespace {
Result<std::vector<double>> ParseNumberList(const std::string& text, size_t count,
                                            const std::string& flag, const std::string& shape) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) parts.push_back(item);
  if (parts.size() != count) return Error{flag + ": expected " + shape + ", got '" + text + "'"};
  std::vector<double> values;
  for (const std::string& p : parts) {
    MF_ASSIGN_OR_RETURN(auto v, ParseNumber(p, flag));
    values.push_back(v);
  }
  return values;
}
}  // namespace

Status ParseIntrinsics(const std::string& text, CameraIntrinsics* camera) {
  MF_ASSIGN_OR_RETURN(
      auto v, ParseNumberList(text, 6, "--intrinsics", "FX,FY,CX,CY,WIDTH,HEIGHT (pixels)"));
  const std::vector<double>& x = v;
  if (x[4] != std::floor(x[4]) || x[5] != std::floor(x[5])) {
    return Error{"--intrinsics: WIDTH and HEIGHT must be whole pixels, got '" + text + "'"};
  }
  camera->fx = x[0];
  camera->fy = x[1];
  camera->cx = x[2];
  camera->cy = x[3];
  camera->width = static_cast<int>(x[4]);
  camera->height = static_cast<int>(x[5]);
  return camera->Check();
}

Result<Distortion> ParseDistortion(const std::string& text) {
  MF_ASSIGN_OR_RETURN(auto v,
                      ParseNumberList(text, 5, "--distortion", "K1,K2,P1,P2,K3 (OpenCV order)"));
  return Distortion{v[0], v[1], v[2], v[3], v[4]};
}

Result<std::pair<std::string, double>> ParseParameterOverride(const std::string& text) {
  MF_ASSIGN_OR_RETURN(const auto name_value, SplitNameValue(text, "--set", "NAME=VALUE"));
  MF_ASSIGN_OR_RETURN(auto value, ParseNumber(name_value.second, "--set " + name_value.first));
  return std::make_pair(name_value.first, value);
}

Status RenderCommandOptions::Check() const {
  if (world_path.empty()) return Error{"render: a WORLD file is required"};
  if (out.empty()) return Error{"render: --out must not be empty"};
  if (!(pixels_per_metre > 0.0 && std::isfinite(pixels_per_metre))) {
    return Error{"render: --pixels-per-metre must be a finite number > 0, got " +
                 FormatOptionValue(pixels_per_metre)};
  }
  if (sensor_frames < 1) {
    return Error{"render: --sensor-frames must be >= 1, got " + std::to_string(sensor_frames)};
  }
  if (auto profile = renderer::SensorProfileByName(sensor); !profile.ok()) {
    return Error{"render: --sensor: " + profile.error().message};
  }
  MF_RETURN_IF_ERROR(camera.Check());
  return mount.Check();
}

Status RunRender(const RenderCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(auto world, Load(options.world_path, options.parameters));
  if (options.topdown) return WritePlan(world, options.pixels_per_metre, options.out, log);

  renderer::RendererOptions ropts;
  ropts.camera = options.camera;
  ropts.seed = options.seed;
  ropts.lighting = options.lighting;
  ropts.lightmap_cache_dir = options.lightmap_cache_dir;
  worlds::SceneMesh mesh;
  MF_ASSIGN_OR_RETURN(auto live, MakeRenderer(world, options.gl, ropts, &mesh));
  const Pose2 pose = options.pose.value_or(world.start);
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(pose, options.mount);
  renderer::RenderBuffers buffers;
  const renderer::SensorProfile profile = *renderer::SensorProfileByName(options.sensor);
  if (profile.IsIdentity()) {
    MF_RETURN_IF_ERROR(live.renderer->Render(world_from_camera, &buffers));
  } else {
    renderer::SensorSimulator sensor(profile, options.seed);
    const auto pose_at = [&world_from_camera](double) { return world_from_camera; };
    for (int f = 0; f < options.sensor_frames; ++f) {
      MF_RETURN_IF_ERROR(sensor.Capture(live.renderer.get(), pose_at, f / 30.0, &buffers));
    }
    log << "sensor " << profile.name << ": " << options.sensor_frames
        << " frames, exposure gain " << sensor.gain() << ", white balance (B, G, R) "
        << sensor.white_balance()[0] << ", " << sensor.white_balance()[1] << ", "
        << sensor.white_balance()[2] << "\n";
  }

  const fs::path dir(options.out);
  const std::vector<std::pair<std::string, cv::Mat>> images = {
      {"rgb.png", buffers.rgb},
      {"depth.png", dataset::DepthToTum(buffers.depth)},
      {"class.png", buffers.class_mask},
      {"instance.png", buffers.instance}};
  for (const auto& [name, image] : images) {
    const std::string path = (dir / name).string();
    MF_RETURN_IF_ERROR(WriteImageAtomic(path, image));
    log << "wrote " << path << "\n";
  }
  const std::string camera_path = (dir / "camera.yaml").string();
  MF_RETURN_IF_ERROR(WriteFileAtomic(camera_path, CameraYaml(options, pose, world_from_camera)));
  log << "wrote " << camera_path << "\n";
  const std::string instances_path = (dir / "instances.yaml").string();
  MF_RETURN_IF_ERROR(WriteFileAtomic(instances_path, InstancesYaml(mesh)));
  log << "wrote " << instances_path << "\n";
  return Status::Ok();
}

Status BenchRenderOptions::Check() const {
  if (world_path.empty()) return Error{"bench render: a WORLD file is required"};
  if (frames < 1) {
    return Error{"bench render: --frames must be >= 1, got " + std::to_string(frames)};
  }
  return Status::Ok();
}

Result<BenchRenderResult> RunBenchRender(const BenchRenderOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(auto world, Load(options.world_path, {}));
  renderer::RendererOptions ropts;
  ropts.seed = options.seed;
  ropts.lighting = options.lighting;
  ropts.lightmap_cache_dir = options.lightmap_cache_dir;
  MF_ASSIGN_OR_RETURN(auto live, MakeRenderer(world, options.gl, ropts));
  if (live.renderer->baked()) {
    const renderer::LightmapLoad& lm = live.renderer->lightmap();
    log << "lightmap: " << lm.lightmap.layout.width << "x" << lm.lightmap.layout.height
        << " texels, " << renderer::LightmapSourceName(lm.source) << " in " << std::fixed
        << std::setprecision(3) << lm.seconds << " s\n";
  }
  const CameraMount mount;
  renderer::RenderBuffers buffers;
  // One warm-up frame (shader compilation, first allocation).
  MF_RETURN_IF_ERROR(live.renderer->Render(WorldFromCamera(world.start, mount), &buffers));
  const auto process_cpu_s = [] {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  };
  const double cpu0 = process_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  const int step = std::max(1, options.frames / 10);
  for (int i = 0; i < options.frames; ++i) {
    Pose2 pose = world.start;
    pose.yaw += 15.0 * kDegToRad * std::sin(2.0 * M_PI * i / 120.0);
    MF_RETURN_IF_ERROR(live.renderer->Render(WorldFromCamera(pose, mount), &buffers));
    if ((i + 1) % step == 0 || i + 1 == options.frames) {
      log << "bench render: " << (i + 1) << "/" << options.frames << " frames\n" << std::flush;
    }
  }
  BenchRenderResult result;
  result.frames = options.frames;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.frames_per_s = options.frames / result.seconds;
  result.cpu_ms_per_frame = 1e3 * (process_cpu_s() - cpu0) / options.frames;
  log << "world=" << world.name << " gl=" << renderer::GlBackendName(options.gl)
      << " lighting=" << (live.renderer->baked() ? "baked" : "vertex")
      << " size=" << ropts.camera.width << "x" << ropts.camera.height
      << " buffers=rgb,depth,class,instance\n";
  log << "cpu_ms_per_frame=" << std::fixed << std::setprecision(3) << result.cpu_ms_per_frame
      << "\n";
  log << "frames_per_s=" << std::fixed << std::setprecision(1) << result.frames_per_s << "\n";
  return result;
}

Status BenchBakeOptions::Check() const {
  if (world_paths.empty()) return Error{"bench bake: at least one WORLD file is required"};
  return bake.Check();
}

Result<BenchBakeResult> RunBenchBake(const BenchBakeOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  BenchBakeResult result;
  const int threads = options.bake.threads > 0
                          ? options.bake.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  for (const std::string& path : options.world_paths) {
    // Overrides a world does not declare are skipped for it.
    MF_ASSIGN_OR_RETURN(auto plain, Load(path, {}));
    std::map<std::string, double> params;
    for (const auto& [name, value] : options.parameters) {
      for (const worlds::Parameter& p : plain.parameters) {
        if (p.name == name) params[name] = value;
      }
    }
    MF_ASSIGN_OR_RETURN(auto world, Load(path, params));
    MF_ASSIGN_OR_RETURN(auto mesh, worlds::BuildSceneMesh(world));
    size_t triangles = 0;
    for (const worlds::MeshBatch& b : mesh.batches) triangles += b.indices.size() / 3;
    const auto t0 = std::chrono::steady_clock::now();
    MF_ASSIGN_OR_RETURN(auto lightmap, renderer::BakeLightmap(world, mesh, options.bake));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    size_t lit = 0;
    for (size_t k = 0; k + 2 < lightmap.texels.size(); k += 3) {
      lit += lightmap.texels[k] != 0.0f || lightmap.texels[k + 1] != 0.0f ||
             lightmap.texels[k + 2] != 0.0f;
    }
    log << "world=" << world.name << " triangles=" << triangles
        << " atlas=" << lightmap.layout.width << "x" << lightmap.layout.height
        << " lit_texels=" << lit << " texel_m=" << options.bake.texel_m << " threads=" << threads
        << " bake_s=" << std::fixed << std::setprecision(3) << seconds << "\n"
        << std::defaultfloat;
    result.seconds.push_back(seconds);
    result.max_seconds = std::max(result.max_seconds, seconds);
  }
  log << "bake_s_max=" << std::fixed << std::setprecision(3) << result.max_seconds << "\n";
  return result;
}

Status ExportCommandOptions::Check() const {
  if (world_path.empty()) return Error{"export: a WORLD file is required"};
  if (out.empty()) return Error{"export: --out FILE is required (.glb, .gltf, .obj or .ply)"};
  if (texture_size < 1 || texture_size > 4096) {
    return Error{"export: --texture-size must be in [1, 4096], got " +
                 std::to_string(texture_size)};
  }
  return Status::Ok();
}

Result<worlds::MeshExportOptions> RendererTextures(const worlds::World& world,
                                                   const worlds::SceneMesh& mesh, uint64_t seed,
                                                   int texture_size) {
  worlds::MeshExportOptions out;
  for (const worlds::MeshBatch& batch : mesh.batches) {
    if (out.textures.count(batch.material)) continue;
    const worlds::Material& material = world.MaterialOrDefault(batch.material);
    worlds::ExportTexture texture;
    MF_ASSIGN_OR_RETURN(texture.rgb, renderer::MakeMaterialTexture(material, seed, texture_size));
    texture.repeat_m = renderer::TextureRepeatMetres(material);
    texture.clamp_v = material.kind == worlds::Material::Kind::kOutdoor;
    out.textures[batch.material] = std::move(texture);
  }
  return out;
}

Status RunExport(const ExportCommandOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(auto world, Load(options.world_path, options.parameters));
  MF_ASSIGN_OR_RETURN(auto mesh, worlds::BuildSceneMesh(world));
  worlds::MeshExportOptions export_options;
  if (options.textures) {
    MF_ASSIGN_OR_RETURN(export_options,
                        RendererTextures(world, mesh, options.seed, options.texture_size));
  }
  MF_RETURN_IF_ERROR(worlds::ExportSceneMesh(world, mesh, options.out, export_options));
  log << "wrote " << options.out << "\n";
  return Status::Ok();
}

Status RunInfo(std::ostream& log) {
  log << "monofrontier " << MONOFRONTIER_VERSION << "\n";
  int working = 0;
  for (renderer::GlBackend backend : {renderer::GlBackend::kOsMesa, renderer::GlBackend::kEgl}) {
    auto ctx = renderer::TryCreateGlContext(backend);
    log << "gl " << renderer::GlBackendName(backend) << ": ";
    if (!ctx.ok()) {
      log << "unavailable (" << ctx.error().message << ")\n";
      continue;
    }
    ++working;
    log << "vendor=\"" << (*ctx)->Vendor() << "\" renderer=\"" << (*ctx)->Renderer()
        << "\" version=\"" << (*ctx)->Version() << "\"\n";
  }
  log << "opencv " << CV_VERSION << "\n";
  log << "eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "."
      << EIGEN_MINOR_VERSION << "\n";
  log << "assimp " << aiGetVersionMajor() << "." << aiGetVersionMinor() << "."
      << aiGetVersionPatch() << "\n";
  log << "yaml-cpp " << MONOFRONTIER_YAML_CPP_VERSION << "\n";
  if (working == 0) return Error{"info: no OpenGL backend works on this machine"};
  return Status::Ok();
}

const std::vector<std::string>& CanonicalWorlds() {
  static const std::vector<std::string> kWorlds = {"corridor_t", "corridor_l", "door_open",
                                                   "door_closed", "desk", "window", "office"};
  return kWorlds;
}

Status DemoOptions::Check() const {
  if (worlds_dir.empty()) return Error{"demo: --worlds DIR is required"};
  if (out.empty()) return Error{"demo: --out must not be empty"};
  return Status::Ok();
}

Status RunDemo(const DemoOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  std::vector<cv::Mat> rows;
  for (const std::string& name : CanonicalWorlds()) {
    RenderCommandOptions r;
    r.world_path = (fs::path(options.worlds_dir) / (name + ".yaml")).string();
    r.gl = options.gl;
    r.out = (fs::path(options.out) / name).string();
    log << "demo: " << name << "\n";
    MF_RETURN_IF_ERROR(RunRender(r, log));
    r.topdown = true;
    const std::string plan_path = (fs::path(options.out) / (name + "_topdown.png")).string();
    r.out = plan_path;
    MF_RETURN_IF_ERROR(RunRender(r, log));
    // One overview row per world: colour, classes, depth, plan.
    const fs::path dir = fs::path(options.out) / name;
    const cv::Mat rgb = cv::imread((dir / "rgb.png").string(), cv::IMREAD_COLOR);
    const cv::Mat classes = cv::imread((dir / "class.png").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat depth_tum = cv::imread((dir / "depth.png").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat plan = cv::imread(plan_path, cv::IMREAD_COLOR);
    if (rgb.empty() || classes.empty() || depth_tum.empty() || plan.empty()) {
      return Error{"demo: cannot read back the images of " + name + " in " + dir.string()};
    }
    cv::Mat depth;
    depth_tum.convertTo(depth, CV_32FC1, 1.0 / 5000.0);  // TUM RGB-D: metres x 5000
    std::vector<cv::Mat> tiles = {Tile(rgb, 320, 240, name + ": rgb.png"),
                                  Tile(ColourClasses(classes), 320, 240, "class.png"),
                                  Tile(ColourDepth(depth), 320, 240, "depth.png (0-8 m)"),
                                  Tile(plan, 420, 240, name + "_topdown.png")};
    cv::Mat row;
    cv::hconcat(tiles, row);
    rows.push_back(row);
  }
  cv::Mat overview;
  cv::vconcat(rows, overview);
  const std::string overview_path = (fs::path(options.out) / "overview.png").string();
  MF_RETURN_IF_ERROR(WriteImageAtomic(overview_path, overview));
  log << "wrote " << overview_path << "  (every world: rgb, classes, depth, plan)\n";
  if (options.scenario.empty()) return Status::Ok();

  DatasetCommandOptions d;
  d.input = options.scenario;
  d.out = (fs::path(options.out) / "dataset").string();
  d.gl = options.gl;
  d.max_frames = options.scenario_frames;
  MF_RETURN_IF_ERROR(RunDataset(d, log));
  auto runs = fs::directory_iterator(d.out);
  for (const auto& run : runs) {
    if (!run.is_directory() || !dataset::IsCompleteRun(run.path().string())) continue;
    DetectCommandOptions detect;
    detect.dataset = run.path().string();
    detect.out = (fs::path(options.out) / "detect" / run.path().filename()).string();
    MF_RETURN_IF_ERROR(RunDetect(detect, log));
  }
  return Status::Ok();
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    const size_t b = item.find_first_not_of(" \t");
    const size_t e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

void PrintResultTables(const nlohmann::json& results, std::ostream& out) {
  report::PrintTables(results, out);
}

Result<int> CheckSuiteResults(const nlohmann::json& json_results,
                              const std::optional<scoring::Bounds>& bounds,
                              const std::string& junit, bool pooled, std::ostream& out) {
  MF_ASSIGN_OR_RETURN(auto results, scoring::ResultsFromJson(json_results));
  int failed_runs = 0;
  for (const scoring::ResultsMethod& m : results.methods) {
    if (m.mode == "smoothing" || !m.failures) continue;
    for (const scoring::RunFailure& f : *m.failures) {
      out << "failed: " << m.name << " on " << f.run << ": " << f.reason << "\n";
      ++failed_runs;
    }
  }
  std::vector<scoring::BoundCheck> checks;
  if (bounds) {
    MF_ASSIGN_OR_RETURN(checks, scoring::CheckBounds(*bounds, results, pooled));
    int violated = 0;
    for (const scoring::BoundCheck& c : checks) {
      if (c.ok) continue;
      out << "bound violated: " << c.Message() << "\n";
      ++violated;
    }
    out << "bounds: " << (checks.size() - violated) << " of " << checks.size() << " held ("
        << bounds->path << (pooled ? "" : "; pooled bounds not checked on a part of the suite")
        << ")\n";
  }
  if (!junit.empty()) {
    MF_RETURN_IF_ERROR(WriteFileAtomic(junit, report::JunitXml(results, checks)));
    out << "wrote " << junit << "\n";
  }
  const bool held = std::all_of(checks.begin(), checks.end(),
                                [](const scoring::BoundCheck& c) { return c.ok; });
  return held && failed_runs == 0 ? 0 : 3;
}

}  // namespace monofrontier::tools
