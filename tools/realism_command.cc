#include "tools/realism_command.h"

#include <algorithm>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "core/edge_kind.h"
#include "core/files.h"
#include "core/hash.h"
#include "core/process.h"
#include "oracle/oracle.h"
#include "renderer/scene_renderer.h"
#include "tools/commands.h"
#include "worlds/mesh_export.h"
#include "worlds/scene_mesh.h"
#include "worlds/world_loader.h"

namespace monofrontier::tools {
namespace fs = std::filesystem;
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kTurnDeg = 35.0;
// Cycles point light watts per unit of the renderer's light intensity: a
// diffuse surface of albedo a facing a point light of I at 1 m has radiance
// a * I in the renderer and a * P / (4 pi^2) in Cycles (measured with
// Blender 3.4.1: 0.498 for a = 0.5, I = 1).
constexpr double kWattsPerIntensity = 4.0 * M_PI * M_PI;
// Cycles sun strength (W/m^2) per unit of a directional light's intensity:
// radiance a * S / pi against the renderer's a * I.
constexpr double kSunPerIntensity = M_PI;
// Side strips of the edge contrast, pixels from the edge's image line at
// 320 pixels of width (scaled with the width, at least 1 px).
constexpr double kStripNear320 = 2.0, kStripFar320 = 6.0;
// Rows an edge must span to be compared, at 240 rows (scaled).
constexpr int kMinEdgeRows240 = 8;
// Luminance error block side at 320 pixels of width (scaled).
constexpr int kBlock320 = 8;
// Cache format version: a change of what the cache holds.
constexpr int kCacheVersion = 1;

const char* kCyclesScript =
#include "tools/cycles_reference_script.inc"
    ;

std::string Hex(uint64_t v) {
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << v;
  return s.str();
}

CameraIntrinsics RealismCamera(int width, int height) {
  CameraIntrinsics kinect;  // 640 x 480
  CameraIntrinsics c = kinect;
  const double sx = static_cast<double>(width) / kinect.width;
  const double sy = static_cast<double>(height) / kinect.height;
  c.width = width;
  c.height = height;
  c.fx = kinect.fx * sx;
  c.fy = kinect.fy * sy;
  c.cx = (kinect.cx + 0.5) * sx - 0.5;
  c.cy = (kinect.cy + 0.5) * sy - 0.5;
  return c;
}

double Luminance(const cv::Vec3f& rgb) {
  return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

// The renderer's BGR bytes as linear RGB.
cv::Mat LinearOurs(const cv::Mat& bgr) {
  cv::Mat out(bgr.size(), CV_32FC3);
  for (int r = 0; r < bgr.rows; ++r) {
    for (int c = 0; c < bgr.cols; ++c) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
      cv::Vec3f& o = out.at<cv::Vec3f>(r, c);
      for (int k = 0; k < 3; ++k) {
        const double v = p[2 - k] / 255.0;
        o[k] = static_cast<float>(v * v);
      }
    }
  }
  return out;
}

cv::Mat LuminanceOf(const cv::Mat& rgb, double scale) {
  cv::Mat out(rgb.size(), CV_32FC1);
  for (int r = 0; r < rgb.rows; ++r) {
    for (int c = 0; c < rgb.cols; ++c) {
      cv::Vec3f p = rgb.at<cv::Vec3f>(r, c);
      for (int k = 0; k < 3; ++k) p[k] = std::min(1.0f, static_cast<float>(p[k] * scale));
      out.at<float>(r, c) = static_cast<float>(Luminance(p));
    }
  }
  return out;
}

double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  double sum = 0;
  for (int r = 0; r < a.rows; ++r) {
    for (int c = 0; c < a.cols; ++c) sum += std::abs(a.at<float>(r, c) - b.at<float>(r, c));
  }
  return sum / (static_cast<double>(a.rows) * a.cols);
}

// Means over block x block pixels (the image's size must be a multiple).
cv::Mat BlockMeans(const cv::Mat& y, int block) {
  if (block <= 1) return y;
  cv::Mat out;
  cv::resize(y, out, cv::Size(y.cols / block, y.rows / block), 0, 0, cv::INTER_AREA);
  return out;
}

double RelativeError(const cv::Mat& ours, const cv::Mat& ref) {
  const double mean_ref = cv::mean(ref)[0];
  return mean_ref > 0 ? MeanAbsDiff(ours, ref) / mean_ref : 1.0;
}

double LuminanceError(const cv::Mat& ours_blocks, const cv::Mat& ref_rgb, double scale, int block) {
  return RelativeError(ours_blocks, BlockMeans(LuminanceOf(ref_rgb, scale), block));
}

// The exposure factor minimising the (block) luminance error: a scan of
// log s around the ratio of mean luminances, then golden-section refinement.
double FitExposure(const cv::Mat& ours_y, const cv::Mat& ref_rgb, int block) {
  const cv::Mat ours_blocks = BlockMeans(ours_y, block);
  const auto error = [&](double s) { return LuminanceError(ours_blocks, ref_rgb, s, block); };
  const double ref_mean = cv::mean(LuminanceOf(ref_rgb, 1.0))[0];
  const double start = ref_mean > 0 ? cv::mean(ours_y)[0] / ref_mean : 1.0;
  double best = start, best_error = error(start);
  for (int k = -40; k <= 40; ++k) {
    const double s = start * std::exp(k * 0.05);
    const double e = error(s);
    if (e < best_error) {
      best_error = e;
      best = s;
    }
  }
  double lo = std::log(best) - 0.05, hi = std::log(best) + 0.05;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 30; ++i) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (error(std::exp(a)) < error(std::exp(b))) {
      hi = b;
    } else {
      lo = a;
    }
  }
  const double s = std::exp((lo + hi) / 2);
  return error(s) < best_error ? s : best;
}

// PFM as Blender's script writes it: "PF\n<w> <h>\n-1.0\n", little-endian
// float RGB, bottom row first. Returns top-down RGB CV_32FC3.
Result<cv::Mat> ReadPfm(const std::string& path) {
  MF_ASSIGN_OR_RETURN(auto bytes, ReadFile(path, 1ull << 30));
  std::istringstream in(bytes);
  std::string magic;
  int w = 0, h = 0;
  double scale = 0;
  in >> magic >> w >> h >> scale;
  if (magic != "PF" || w <= 0 || h <= 0 || scale >= 0) {
    return Error{path + ": not a little-endian colour PFM file"};
  }
  const size_t offset = static_cast<size_t>(in.tellg()) + 1;
  const size_t need = static_cast<size_t>(w) * h * 3 * sizeof(float);
  if (bytes.size() < offset + need) return Error{path + ": truncated PFM file"};
  cv::Mat out(h, w, CV_32FC3);
  for (int r = 0; r < h; ++r) {
    std::memcpy(out.ptr<float>(h - 1 - r), bytes.data() + offset + r * w * 3 * sizeof(float),
                w * 3 * sizeof(float));
  }
  return out;
}

// Reference radiance <-> its 16-bit cache PNG: sqrt(radiance / scale).
cv::Mat EncodeReference(const cv::Mat& rgb, double scale) {
  cv::Mat out(rgb.size(), CV_16UC3);
  for (int r = 0; r < rgb.rows; ++r) {
    for (int c = 0; c < rgb.cols; ++c) {
      const cv::Vec3f p = rgb.at<cv::Vec3f>(r, c);
      cv::Vec3w& o = out.at<cv::Vec3w>(r, c);
      for (int k = 0; k < 3; ++k) {
        const double v = std::sqrt(std::clamp(p[k] / scale, 0.0, 1.0));
        o[2 - k] = static_cast<uint16_t>(std::lround(v * 65535.0));  // BGR for imwrite
      }
    }
  }
  return out;
}

cv::Mat DecodeReference(const cv::Mat& png, double scale) {
  cv::Mat out(png.size(), CV_32FC3);
  for (int r = 0; r < png.rows; ++r) {
    for (int c = 0; c < png.cols; ++c) {
      const cv::Vec3w p = png.at<cv::Vec3w>(r, c);
      cv::Vec3f& o = out.at<cv::Vec3f>(r, c);
      for (int k = 0; k < 3; ++k) {
        const double v = p[2 - k] / 65535.0;
        o[k] = static_cast<float>(v * v * scale);
      }
    }
  }
  return out;
}

// Mean luminance of the pixels kStripNear..kStripFar px left and right of
// the line from `bottom` to `top`, over its rows.
struct Sides {
  double left = 0, right = 0;
  int rows = 0;
};
Sides EdgeSides(const cv::Mat& y, const Eigen::Vector2d& bottom, const Eigen::Vector2d& top) {
  Sides s;
  const int strip_near = std::max(1, static_cast<int>(std::lround(kStripNear320 * y.cols / 320.0)));
  const int strip_far =
      std::max(strip_near + 1, static_cast<int>(std::lround(kStripFar320 * y.cols / 320.0)));
  const int r0 = std::max(0, static_cast<int>(std::ceil(std::min(bottom.y(), top.y()))) + 1);
  const int r1 = std::min(y.rows - 1, static_cast<int>(std::floor(std::max(bottom.y(), top.y()))) - 1);
  double sl = 0, sr = 0;
  int nl = 0, nr = 0;
  for (int r = r0; r <= r1; ++r) {
    const double t = std::abs(top.y() - bottom.y()) > 1e-9 ? (r - bottom.y()) / (top.y() - bottom.y()) : 0.0;
    const double u = bottom.x() + t * (top.x() - bottom.x());
    bool any = false;
    for (int d = strip_near; d <= strip_far; ++d) {
      const int cl = static_cast<int>(std::lround(u - d)), cr = static_cast<int>(std::lround(u + d));
      if (cl >= 0 && cl < y.cols && cr >= 0 && cr < y.cols) {
        sl += y.at<float>(r, cl);
        sr += y.at<float>(r, cr);
        ++nl;
        ++nr;
        any = true;
      }
    }
    s.rows += any;
  }
  if (nl > 0) s.left = sl / nl;
  if (nr > 0) s.right = sr / nr;
  return s;
}

double Contrast(const Sides& s) {
  return s.left + s.right > 0 ? (s.right - s.left) / (s.right + s.left) : 0.0;
}

struct SceneFiles {
  nlohmann::json scene;   // scene.json, without the output names
  uint64_t hash = 0;      // scene_hash
  worlds::MeshExportOptions textures;
};

Result<SceneFiles> MakeScene(const worlds::World& world, const worlds::SceneMesh& mesh,
                             const CameraIntrinsics& camera, const Eigen::Isometry3d& wfc,
                             const BenchRealismOptions& options) {
  SceneFiles f;
  MF_ASSIGN_OR_RETURN(f.textures, RendererTextures(world, mesh, options.seed, 256));
  const std::vector<std::string> names = worlds::ExportedMaterialNames(world, mesh);
  nlohmann::json materials = nlohmann::json::object();
  for (size_t b = 0; b < mesh.batches.size(); ++b) {
    if (names[b].empty() || materials.contains(names[b])) continue;
    const worlds::MeshBatch& batch = mesh.batches[b];
    const worlds::Material& m = world.MaterialOrDefault(batch.material);
    const Eigen::Vector3d e = m.emission + batch.emission.cast<double>();
    materials[names[b]] = {{"emission", {e.x(), e.y(), e.z()}},
                           {"specular", m.specular},
                           {"shininess", m.shininess},
                           {"clamp_v", m.kind == worlds::Material::Kind::kOutdoor},
                           {"camera_only", batch.light >= 0}};
  }
  nlohmann::json lights = nlohmann::json::array();
  nlohmann::json suns = nlohmann::json::array();
  for (const worlds::Light& l : world.lighting.lights) {
    if (l.type == worlds::Light::Type::kDirectional) {
      const Eigen::Vector3d d = l.direction.normalized();
      suns.push_back({{"direction", {d.x(), d.y(), d.z()}},
                      {"color", {l.color.x(), l.color.y(), l.color.z()}},
                      {"strength", kSunPerIntensity * l.intensity}});
      continue;
    }
    lights.push_back({{"position", {l.position.x(), l.position.y(), l.position.z()}},
                      {"color", {l.color.x(), l.color.y(), l.color.z()}},
                      {"intensity", l.intensity},
                      {"range", l.range},
                      {"radius", l.radius}});
  }
  nlohmann::json m4 = nlohmann::json::array();
  const Eigen::Matrix4d m = wfc.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m4.push_back(m(r, c));
  }
  f.scene = {{"glb", "scene.glb"},
             {"width", camera.width},
             {"height", camera.height},
             {"fx", camera.fx},
             {"fy", camera.fy},
             {"cx", camera.cx},
             {"cy", camera.cy},
             {"world_from_camera", m4},
             {"samples", options.samples},
             {"watts_per_intensity", kWattsPerIntensity},
             {"lights", lights},
             {"suns", suns},
             {"materials", materials},
             {"max_bounces", 12},
             {"filter_width", 1.0}};
  // What the reference is rendered from: geometry, UVs, names, textures,
  // the scene description and the script.
  Fnv1a h;
  h.Add(kCacheVersion);
  for (size_t b = 0; b < mesh.batches.size(); ++b) {
    const worlds::MeshBatch& batch = mesh.batches[b];
    h.Add(names[b]);
    h.Add(batch.material);
    h.Add(batch.uv_in_metres);
    for (int k = 0; k < 3; ++k) h.Add(batch.base_color[k]);
    for (const worlds::MeshVertex& v : batch.vertices) {
      h.Add(v.position, sizeof(v.position));
      h.Add(v.normal, sizeof(v.normal));
      h.Add(v.uv, sizeof(v.uv));
    }
    h.Add(batch.indices.data(), batch.indices.size() * sizeof(batch.indices[0]));
  }
  for (const auto& [key, texture] : f.textures.textures) {
    h.Add(key);
    h.Add(texture.repeat_m);
    for (int r = 0; r < texture.rgb.rows; ++r) h.Add(texture.rgb.ptr(r), texture.rgb.cols * 3);
  }
  h.Add(f.scene.dump());
  h.Add(std::string(kCyclesScript));
  f.hash = h.value();
  return f;
}

struct CacheEntry {
  std::string yaml_path, png_path;
};

CacheEntry CachePaths(const BenchRealismOptions& o, const std::string& world, const std::string& pose) {
  const fs::path dir = fs::path(o.reference_dir) / world;
  return {(dir / (pose + ".yaml")).string(), (dir / (pose + ".png")).string()};
}

struct Reference {
  cv::Mat rgb;  // linear radiance, RGB, top-down
  double noise = 0, noise_pixels = 0;
  std::map<int, double> edge_noise;
  std::string blender_version;
  std::vector<double> seconds;
  YAML::Node recorded;  // the cache's yaml, when loaded from the cache
};

// Why the cached entry does not fit ("" when it does).
std::string Staleness(const YAML::Node& y, uint64_t hash, const BenchRealismOptions& o,
                      const Pose2& pose) {
  std::ostringstream why;
  const auto str = [&](const char* k) { return y[k] ? y[k].as<std::string>() : std::string("?"); };
  if (!y["version"] || y["version"].as<int>() != kCacheVersion) {
    why << "cache version " << str("version") << ", expected " << kCacheVersion;
  } else if (y["samples"].as<int>() != o.samples) {
    why << "samples " << str("samples") << ", asked " << o.samples;
  } else if (y["renders"].as<int>() != o.renders) {
    why << "renders " << str("renders") << ", asked " << o.renders;
  } else if (y["width"].as<int>() != o.width || y["height"].as<int>() != o.height) {
    why << "size " << str("width") << "x" << str("height") << ", asked " << o.width << "x"
        << o.height;
  } else if (std::abs(y["pose"]["x"].as<double>() - pose.x) > 1e-9 ||
             std::abs(y["pose"]["y"].as<double>() - pose.y) > 1e-9 ||
             std::abs(y["pose"]["yaw_deg"].as<double>() - pose.yaw / kDegToRad) > 1e-9) {
    why << "pose differs";
  } else if (str("scene_hash") != Hex(hash)) {
    why << "scene_hash " << str("scene_hash") << ", the scene now hashes to " << Hex(hash)
        << " (world, export, camera, lights or the Cycles script changed)";
  }
  return why.str();
}

Result<bool> BlenderAvailable(const std::string& blender) {
  if (blender.empty()) return false;
  if (blender.find('/') != std::string::npos) return fs::exists(blender);
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    if (!d.empty() && ::access((fs::path(d) / blender).c_str(), X_OK) == 0) return true;
  }
  return false;
}

Result<Reference> RenderWithBlender(const SceneFiles& scene, const worlds::World& world,
                                    const worlds::SceneMesh& mesh, const fs::path& dir,
                                    const BenchRealismOptions& o, std::ostream& log) {
  MF_RETURN_IF_ERROR(MakeDirs(dir.string()));
  MF_RETURN_IF_ERROR(
      worlds::ExportSceneMesh(world, mesh, (dir / "scene.glb").string(), scene.textures));
  nlohmann::json j = scene.scene;
  j["seeds"] = nlohmann::json::array();
  j["outputs"] = nlohmann::json::array();
  for (int k = 0; k < o.renders; ++k) {
    j["seeds"].push_back(k);
    j["outputs"].push_back("render_" + std::to_string(k) + ".pfm");
  }
  j["threads"] = o.blender_threads;
  j["result"] = "result.json";
  MF_RETURN_IF_ERROR(WriteFileAtomic((dir / "scene.json").string(), j.dump(1) + "\n"));
  MF_RETURN_IF_ERROR(WriteFileAtomic((dir / "cycles_reference.py").string(), kCyclesScript));
  std::error_code ec;
  fs::remove(dir / "result.json", ec);
  ProcessOptions p;
  p.argv = {"nice", "-n", "15", o.blender, "-b", "-noaudio", "--factory-startup",
            "--python", (dir / "cycles_reference.py").string(), "--",
            (dir / "scene.json").string()};
  p.working_dir = dir.string();
  p.stdout_path = (dir / "blender.log").string();
  p.stderr_path = (dir / "blender.err").string();
  p.timeout_s = o.blender_timeout_s;
  log << "bench realism: rendering the Cycles reference (" << o.renders << " x " << o.samples
      << " samples, " << o.width << "x" << o.height << ") in " << dir.string() << "\n"
      << std::flush;
  MF_ASSIGN_OR_RETURN(auto outcome, RunProcess(p));
  if (!outcome.ok() || !fs::exists(dir / "result.json")) {
    return Error{"bench realism: Blender failed (" + outcome.Describe(p.timeout_s) + "); see " +
                 p.stdout_path + " and " + p.stderr_path};
  }
  MF_ASSIGN_OR_RETURN(auto result_text, ReadFile((dir / "result.json").string()));
  const nlohmann::json result = nlohmann::json::parse(result_text, nullptr, false);
  if (result.is_discarded()) return Error{(dir / "result.json").string() + ": not JSON"};
  Reference ref;
  ref.blender_version = result.value("blender_version", std::string("?"));
  for (const auto& s : result["seconds"]) ref.seconds.push_back(s.get<double>());
  std::vector<cv::Mat> renders;
  for (int k = 0; k < o.renders; ++k) {
    MF_ASSIGN_OR_RETURN(auto img, ReadPfm((dir / j["outputs"][k].get<std::string>()).string()));
    if (img.cols != o.width || img.rows != o.height) {
      return Error{"bench realism: Blender rendered " + std::to_string(img.cols) + "x" +
                   std::to_string(img.rows) + ", expected " + std::to_string(o.width) + "x" +
                   std::to_string(o.height)};
    }
    renders.push_back(img);
  }
  ref.rgb = cv::Mat::zeros(o.height, o.width, CV_32FC3);
  for (const cv::Mat& r : renders) ref.rgb += r / static_cast<double>(renders.size());
  return ref;
}

// Half the renders' mean against the other half's: the noise of the full
// mean is half their difference (independent halves of equal size).
std::pair<cv::Mat, cv::Mat> Halves(const fs::path& dir, int renders) {
  std::vector<cv::Mat> imgs;
  for (int k = 0; k < renders; ++k) {
    auto img = ReadPfm((dir / ("render_" + std::to_string(k) + ".pfm")).string());
    if (!img.ok()) return {};
    imgs.push_back(*img);
  }
  cv::Mat a = cv::Mat::zeros(imgs[0].size(), CV_32FC3), b = a.clone();
  const int half = renders / 2;
  for (int k = 0; k < renders; ++k) {
    if (k < half) a += imgs[k] / static_cast<double>(half);
    else b += imgs[k] / static_cast<double>(renders - half);
  }
  return {a, b};
}

cv::Mat Display(const cv::Mat& rgb, double scale) {
  cv::Mat out(rgb.size(), CV_8UC3);
  for (int r = 0; r < rgb.rows; ++r) {
    for (int c = 0; c < rgb.cols; ++c) {
      const cv::Vec3f p = rgb.at<cv::Vec3f>(r, c);
      cv::Vec3b& o = out.at<cv::Vec3b>(r, c);
      for (int k = 0; k < 3; ++k) {
        o[2 - k] = static_cast<uint8_t>(
            std::sqrt(std::clamp(p[k] * scale, 0.0, 1.0)) * 255.0 + 0.5);
      }
    }
  }
  return out;
}

cv::Mat DifferenceImage(const cv::Mat& ours_y, const cv::Mat& ref_y) {
  const double mean_ref = std::max(1e-12, cv::mean(ref_y)[0]);
  cv::Mat out(ours_y.size(), CV_8UC3);
  for (int r = 0; r < ours_y.rows; ++r) {
    for (int c = 0; c < ours_y.cols; ++c) {
      const double d =
          std::clamp((ours_y.at<float>(r, c) - ref_y.at<float>(r, c)) / mean_ref / 0.25, -1.0, 1.0);
      const uint8_t a = static_cast<uint8_t>(std::lround(255 * (1 - std::abs(d))));
      out.at<cv::Vec3b>(r, c) = d > 0 ? cv::Vec3b(a, a, 255) : cv::Vec3b(255, a, a);
    }
  }
  return out;
}

// `img` under a caption, enlarged (nearest neighbour) to at least 320 px wide.
cv::Mat Labelled(const cv::Mat& small, const std::string& text) {
  cv::Mat img = small;
  const int factor = std::max(1, (320 + small.cols - 1) / small.cols);
  if (factor > 1) {
    cv::resize(small, img, cv::Size(small.cols * factor, small.rows * factor), 0, 0,
               cv::INTER_NEAREST);
  }
  cv::Mat out(img.rows + 18, img.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  img.copyTo(out(cv::Rect(0, 18, img.cols, img.rows)));
  cv::putText(out, text, cv::Point(4, 13), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  return out;
}

}  // namespace

const std::string& CyclesReferenceScript() {
  static const std::string kScript(kCyclesScript);
  return kScript;
}

std::vector<std::pair<std::string, Pose2>> RealismPoses(const worlds::World& world) {
  std::vector<std::pair<std::string, Pose2>> out = {{"start", world.start}};
  for (const auto& [name, pose] : world.poses) {
    if (out.size() >= 3) break;
    out.emplace_back(name, pose);
  }
  for (const auto& [name, sign] : {std::pair<const char*, double>{"start_left35", 1.0},
                                   std::pair<const char*, double>{"start_right35", -1.0}}) {
    if (out.size() >= 3) break;
    Pose2 p = world.start;
    p.yaw += sign * kTurnDeg * kDegToRad;
    out.emplace_back(name, p);
  }
  return out;
}

Status BenchRealismOptions::Check() const {
  if (world_path.empty()) return Error{"bench realism: a WORLD file is required"};
  if (samples < 1 || samples > 65536) {
    return Error{"bench realism: --samples must be in [1, 65536], got " + std::to_string(samples)};
  }
  if (renders < 2 || renders > 16) {
    return Error{"bench realism: --renders must be in [2, 16], got " + std::to_string(renders)};
  }
  if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    return Error{"bench realism: --size must be at least 16x16 and at most 4096x4096, got " +
                 std::to_string(width) + "x" + std::to_string(height)};
  }
  const int block = std::max(1, static_cast<int>(std::lround(kBlock320 * width / 320.0)));
  if (width % block != 0 || height % block != 0) {
    return Error{"bench realism: --size " + std::to_string(width) + "x" + std::to_string(height) +
                 ": both sides must be multiples of the " + std::to_string(block) +
                 "-pixel blocks of the luminance error (width / 40)"};
  }
  if (reference_dir.empty()) return Error{"bench realism: --reference-dir must not be empty"};
  if (out.empty()) return Error{"bench realism: --out must not be empty"};
  return Status::Ok();
}

Result<BenchRealismResult> RunBenchRealism(const BenchRealismOptions& options, std::ostream& log) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_ASSIGN_OR_RETURN(auto world, worlds::LoadWorld(options.world_path));
  const auto poses = RealismPoses(world);
  auto found = std::find_if(poses.begin(), poses.end(),
                            [&](const auto& p) { return p.first == options.pose; });
  std::pair<std::string, Pose2> named;
  if (found == poses.end() && world.poses.count(options.pose)) {
    named = {options.pose, world.poses.at(options.pose)};
  } else if (found != poses.end()) {
    named = *found;
  } else {
    std::string known;
    for (const auto& p : poses) known += (known.empty() ? "" : ", ") + p.first;
    for (const auto& [name, pose] : world.poses) {
      if (known.find(name) == std::string::npos) known += ", " + name;
    }
    return Error{"bench realism: --pose \"" + options.pose + "\" is not a pose of " +
                 options.world_path + " (known: " + known + ")"};
  }
  // Any named pose of the world is accepted, besides the three standard ones.
  const Pose2 pose = named.second;
  const std::string pose_name = named.first;
  if (!IsSafeFileName(world.name)) {
    return Error{"bench realism: world name \"" + world.name + "\" cannot name a cache folder"};
  }
  if (!IsSafeFileName(pose_name)) {
    return Error{"bench realism: pose name \"" + pose_name + "\" cannot name a cache file"};
  }

  const CameraIntrinsics camera = RealismCamera(options.width, options.height);
  const CameraMount mount;
  const Eigen::Isometry3d wfc = WorldFromCamera(pose, mount);
  MF_ASSIGN_OR_RETURN(auto mesh, worlds::BuildSceneMesh(world));
  MF_ASSIGN_OR_RETURN(auto scene, MakeScene(world, mesh, camera, wfc, options));
  MF_ASSIGN_OR_RETURN(auto world_text, ReadFile(options.world_path));
  const uint64_t world_hash = Fnv1a64(world_text);

  // Visible candidate edges.
  MF_ASSIGN_OR_RETURN(auto oracle, oracle::Oracle::Create(world, camera, mount));
  const oracle::FrameTruth truth = oracle.Observe(pose);

  // The reference: cached, or rendered now.
  const CacheEntry cache = CachePaths(options, world.name, pose_name);
  const fs::path work = fs::path(options.out) / world.name / pose_name;
  Reference ref;
  bool rendered = false;
  std::string stale = "no cached reference " + cache.yaml_path;
  if (!options.force_render && fs::exists(cache.yaml_path) && fs::exists(cache.png_path)) {
    YAML::Node y;
    try {
      y = YAML::LoadFile(cache.yaml_path);
      stale = Staleness(y, scene.hash, options, pose);
      if (!stale.empty()) stale = cache.yaml_path + " is stale: " + stale;
    } catch (const YAML::Exception& e) {
      stale = cache.yaml_path + ": " + e.what();
    }
    if (stale.empty()) {
      MF_ASSIGN_OR_RETURN(auto png, ReadImageFile(cache.png_path, cv::IMREAD_UNCHANGED));
      if (png.type() != CV_16UC3 || png.cols != options.width || png.rows != options.height) {
        return Error{cache.png_path + ": expected a " + std::to_string(options.width) + "x" +
                     std::to_string(options.height) + " 16-bit RGB PNG"};
      }
      ref.rgb = DecodeReference(png, y["scale"].as<double>());
      ref.noise = y["reference_noise"].as<double>();
      for (const auto& e : y["edges"]) ref.edge_noise[e["id"].as<int>()] = e["noise"].as<double>();
      ref.blender_version = y["blender_version"].as<std::string>();
      ref.recorded = y;
      log << "bench realism: cached reference " << cache.png_path << " (Blender "
          << ref.blender_version << ", " << y["renders"].as<int>() << " x "
          << y["samples"].as<int>() << " samples)\n";
    }
  } else if (options.force_render) {
    stale = "";
  }
  if (ref.rgb.empty()) {
    MF_ASSIGN_OR_RETURN(bool blender, BlenderAvailable(options.blender));
    if (!blender) {
      return Error{"bench realism: " + (stale.empty() ? std::string("a new reference was asked") : stale) +
                   "; rendering it needs Blender (`make realism` installs it)" +
                   (options.blender.empty() ? " and --blender is empty" : "")};
    }
    if (!stale.empty()) log << "bench realism: " << stale << "\n";
    MF_ASSIGN_OR_RETURN(ref, RenderWithBlender(scene, world, mesh, work, options, log));
    rendered = true;
  }

  // Ours.
  renderer::RendererOptions ropts;
  ropts.camera = camera;
  ropts.seed = options.seed;
  ropts.lighting = renderer::LightingChoice::kBaked;
  ropts.lightmap_cache_dir = options.lightmap_cache_dir;
  MF_ASSIGN_OR_RETURN(auto context, renderer::TryCreateGlContext(options.gl));
  MF_ASSIGN_OR_RETURN(auto r, renderer::SceneRenderer::Create(context.get(), world, mesh, ropts));
  renderer::RenderBuffers buffers;
  MF_RETURN_IF_ERROR(r->Render(wfc, &buffers));
  const cv::Mat ours_rgb = LinearOurs(buffers.rgb);
  const cv::Mat ours_y = LuminanceOf(ours_rgb, 1.0);

  BenchRealismResult result;
  result.pose = pose_name;
  result.rendered = rendered;
  const int block = std::max(1, static_cast<int>(std::lround(kBlock320 * options.width / 320.0)));
  result.block = block;
  result.exposure = FitExposure(ours_y, ref.rgb, block);
  const cv::Mat ref_y = LuminanceOf(ref.rgb, result.exposure);
  result.luminance_error = RelativeError(BlockMeans(ours_y, block), BlockMeans(ref_y, block));
  result.luminance_error_pixels = RelativeError(ours_y, ref_y);

  // Noise of the reference from its halves (only when rendered now).
  cv::Mat half_a_y, half_b_y;
  if (rendered) {
    const auto [a, b] = Halves(work, options.renders);
    if (!a.empty()) {
      half_a_y = LuminanceOf(a, result.exposure);
      half_b_y = LuminanceOf(b, result.exposure);
      ref.noise = 0.5 * RelativeError(BlockMeans(half_a_y, block), BlockMeans(half_b_y, block));
      ref.noise_pixels = 0.5 * RelativeError(half_a_y, half_b_y);
    }
  } else {
    ref.noise_pixels = ref.recorded["reference_noise_pixels"].as<double>();
  }
  result.reference_noise = ref.noise;
  result.reference_noise_pixels = ref.noise_pixels;
  const int min_rows = std::max(3, static_cast<int>(std::lround(kMinEdgeRows240 * options.height / 240.0)));

  // Where the light differs: per class, ours' mean luminance over the
  // reference's (exposed), on the pixels of that class.
  log << std::fixed << std::setprecision(4);
  {
    std::vector<double> sum_ours(worlds::kNumClasses, 0.0), sum_ref(worlds::kNumClasses, 0.0);
    std::vector<long> count(worlds::kNumClasses, 0);
    for (int rr = 0; rr < ours_y.rows; ++rr) {
      for (int c = 0; c < ours_y.cols; ++c) {
        const int k = buffers.class_mask.at<uint8_t>(rr, c);
        if (k >= worlds::kNumClasses) continue;
        sum_ours[k] += ours_y.at<float>(rr, c);
        sum_ref[k] += ref_y.at<float>(rr, c);
        ++count[k];
      }
    }
    for (int k = 0; k < worlds::kNumClasses; ++k) {
      if (count[k] == 0 || sum_ref[k] <= 0) continue;
      RealismClass rc;
      rc.name = worlds::ClassName(static_cast<worlds::ClassId>(k));
      rc.pixels = count[k];
      rc.ours_over_reference = sum_ours[k] / sum_ref[k];
      result.classes.push_back(rc);
      log << "class=" << rc.name << " pixels=" << rc.pixels
          << " ours_over_reference=" << rc.ours_over_reference << "\n";
    }
  }

  int within = 0;
  std::vector<Eigen::Vector2d> seen_bases;
  for (const oracle::EdgeTruth& e : truth.visible_edges) {
    // One physical edge listed twice (e.g. two walls' caps at one corner)
    // is compared once.
    if (std::any_of(seen_bases.begin(), seen_bases.end(),
                    [&](const Eigen::Vector2d& b) { return (b - e.base).norm() < 0.01; })) {
      continue;
    }
    seen_bases.push_back(e.base);
    const Sides so = EdgeSides(ours_y, e.image_bottom, e.image_top);
    const Sides sr = EdgeSides(ref_y, e.image_bottom, e.image_top);
    if (so.rows < min_rows) continue;
    RealismEdge edge;
    edge.id = e.id;
    edge.kind = EdgeKindName(e.kind);
    edge.owner = e.owner;
    edge.u = 0.5 * (e.image_bottom.x() + e.image_top.x());
    edge.ours = Contrast(so);
    edge.reference = Contrast(sr);
    if (!half_a_y.empty()) {
      edge.noise = 0.5 * std::abs(Contrast(EdgeSides(half_a_y, e.image_bottom, e.image_top)) -
                                  Contrast(EdgeSides(half_b_y, e.image_bottom, e.image_top)));
    } else if (ref.edge_noise.count(e.id)) {
      edge.noise = ref.edge_noise.at(e.id);
    }
    const double ratio = edge.reference != 0 ? edge.ours / edge.reference : 0.0;
    edge.within = ratio >= 0.8 && ratio <= 1.25;
    within += edge.within;
    result.reference_edge_noise = std::max(result.reference_edge_noise, edge.noise);
    log << "edge id=" << edge.id << " kind=" << edge.kind << " owner=" << edge.owner
        << " u=" << std::setprecision(1) << edge.u << std::setprecision(4)
        << " contrast_ours=" << edge.ours << " contrast_reference=" << edge.reference
        << " ratio=" << ratio << " reference_noise=" << edge.noise
        << " within=" << (edge.within ? "yes" : "no") << "\n";
    result.edges.push_back(edge);
  }
  result.edge_contrast_within = result.edges.empty()
                                    ? std::numeric_limits<double>::quiet_NaN()
                                    : static_cast<double>(within) / result.edges.size();

  // Side by side.
  cv::Mat diff = DifferenceImage(ours_y, ref_y);
  const int factor = std::max(1, (320 + diff.cols - 1) / diff.cols);
  if (factor > 1) {
    cv::resize(diff, diff, cv::Size(diff.cols * factor, diff.rows * factor), 0, 0,
               cv::INTER_NEAREST);
  }
  for (const RealismEdge& e : result.edges) {
    const int u = static_cast<int>(std::lround((e.u + 0.5) * factor - 0.5));
    cv::line(diff, cv::Point(u, 0), cv::Point(u, 6), cv::Scalar(0, 160, 0), 1);
    cv::putText(diff, std::to_string(e.id), cv::Point(std::max(0, u - 6), 16),
                cv::FONT_HERSHEY_SIMPLEX, 0.3, e.within ? cv::Scalar(0, 140, 0) : cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
  }
  std::ostringstream title;
  title << std::fixed << std::setprecision(3) << "difference: edges within "
        << result.edge_contrast_within << ", lum. error " << result.luminance_error;
  result.ours_bgr = buffers.rgb.clone();
  result.reference_bgr = Display(ref.rgb, result.exposure);
  std::vector<cv::Mat> panels = {
      Labelled(buffers.rgb, "ours: " + world.name + " " + pose_name),
      Labelled(Display(ref.rgb, result.exposure),
               "Cycles " + ref.blender_version + ", exposure " + std::to_string(result.exposure).substr(0, 6)),
      Labelled(diff, title.str())};
  cv::Mat side;
  cv::hconcat(panels, side);
  result.side_by_side_path = (work / "side_by_side.png").string();
  MF_RETURN_IF_ERROR(WriteImageAtomic(result.side_by_side_path, side));
  log << "wrote " << result.side_by_side_path << "\n";

  if (rendered || options.update_figures) {
    // The cache entry, reference image first, its description last (with
    // update_figures and a cached reference: the description only, its
    // reference fields kept, the renderer's figures new).
    double scale = 0;
    if (rendered) {
      for (int rr = 0; rr < ref.rgb.rows; ++rr) {
        for (int c = 0; c < ref.rgb.cols; ++c) {
          const cv::Vec3f p = ref.rgb.at<cv::Vec3f>(rr, c);
          scale = std::max({scale, static_cast<double>(p[0]), static_cast<double>(p[1]),
                            static_cast<double>(p[2])});
        }
      }
      scale = scale > 0 ? scale : 1.0;
      MF_RETURN_IF_ERROR(WriteImageAtomic(cache.png_path, EncodeReference(ref.rgb, scale)));
    } else {
      scale = ref.recorded["scale"].as<double>();
      ref.seconds = ref.recorded["render_seconds"].as<std::vector<double>>();
    }
    YAML::Emitter y;
    y.SetDoublePrecision(10);
    y << YAML::Comment(
        "Cycles reference of `monofrontier bench realism` (README \"Checked against a path "
        "tracer\"): generated by this project from its own world file, no third-party content.");
    y << YAML::BeginMap;
    y << YAML::Key << "version" << YAML::Value << kCacheVersion;
    y << YAML::Key << "world" << YAML::Value << world.name;
    y << YAML::Key << "world_file" << YAML::Value << fs::path(options.world_path).filename().string();
    y << YAML::Key << "world_hash" << YAML::Value << Hex(world_hash);
    y << YAML::Key << "scene_hash" << YAML::Value << Hex(scene.hash);
    y << YAML::Key << "pose_name" << YAML::Value << pose_name;
    y << YAML::Key << "pose" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x"
      << YAML::Value << pose.x << YAML::Key << "y" << YAML::Value << pose.y << YAML::Key
      << "yaw_deg" << YAML::Value << pose.yaw / kDegToRad << YAML::EndMap;
    y << YAML::Key << "width" << YAML::Value << options.width;
    y << YAML::Key << "height" << YAML::Value << options.height;
    y << YAML::Key << "samples" << YAML::Value << options.samples;
    y << YAML::Key << "renders" << YAML::Value << options.renders;
    y << YAML::Key << "blender_version" << YAML::Value << ref.blender_version;
    y << YAML::Key << "render_seconds" << YAML::Value << YAML::Flow << ref.seconds;
    y << YAML::Key << "scale" << YAML::Value << scale;
    y << YAML::Comment("png: sqrt(linear radiance / scale) * 65535, RGB");
    y << YAML::Key << "block" << YAML::Value << result.block;
    y << YAML::Key << "reference_noise" << YAML::Value << result.reference_noise;
    y << YAML::Key << "reference_noise_pixels" << YAML::Value << result.reference_noise_pixels;
    y << YAML::Key << "reference_edge_noise" << YAML::Value << result.reference_edge_noise;
    y << YAML::Key << "ours" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "exposure" << YAML::Value << result.exposure;
    y << YAML::Key << "edge_contrast_within" << YAML::Value << result.edge_contrast_within;
    y << YAML::Key << "luminance_error" << YAML::Value << result.luminance_error;
    y << YAML::Key << "luminance_error_pixels" << YAML::Value << result.luminance_error_pixels;
    y << YAML::EndMap;
    y << YAML::Key << "edges" << YAML::Value << YAML::BeginSeq;
    for (const RealismEdge& e : result.edges) {
      y << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << e.id << YAML::Key
        << "ours" << YAML::Value << e.ours << YAML::Key << "reference" << YAML::Value
        << e.reference << YAML::Key << "noise" << YAML::Value << e.noise << YAML::EndMap;
    }
    y << YAML::EndSeq;
    y << YAML::EndMap;
    MF_RETURN_IF_ERROR(WriteFileAtomic(cache.yaml_path, std::string(y.c_str()) + "\n"));
    log << "wrote " << cache.png_path << " and " << cache.yaml_path << "\n";
  }

  log << std::fixed << std::setprecision(4)
      << "reference_noise_pixels=" << result.reference_noise_pixels << "\n";
  log << "luminance_error_pixels=" << result.luminance_error_pixels << "\n";
  log << "block=" << result.block << "\n";
  log << "reference_noise=" << result.reference_noise << "\n";
  log << "reference_edge_noise=" << result.reference_edge_noise << "\n";
  log << "exposure=" << result.exposure << "\n";
  log << "edges=" << result.edges.size() << "\n";
  log << "edge_contrast_within=" << result.edge_contrast_within << "\n";
  log << "luminance_error=" << result.luminance_error << "\n";
  return result;
}

Status RunRealismSheet(const RealismSheetOptions& options, std::ostream& log) {
  std::vector<cv::Mat> rows;
  for (const std::string& name : CanonicalWorlds()) {
    BenchRealismOptions bench = options.bench;
    bench.world_path = (fs::path(options.worlds_dir) / "realistic" / (name + ".yaml")).string();
    bench.pose = "start";
    std::ostringstream quiet;
    MF_ASSIGN_OR_RETURN(auto result, RunBenchRealism(bench, quiet));
    // Before: the plain world, vertex lighting, same camera and pose.
    const std::string plain_path = (fs::path(options.worlds_dir) / (name + ".yaml")).string();
    MF_ASSIGN_OR_RETURN(auto plain, worlds::LoadWorld(plain_path));
    MF_ASSIGN_OR_RETURN(auto mesh, worlds::BuildSceneMesh(plain));
    renderer::RendererOptions ropts;
    ropts.camera = RealismCamera(bench.width, bench.height);
    ropts.seed = bench.seed;
    ropts.lighting = renderer::LightingChoice::kVertex;
    MF_ASSIGN_OR_RETURN(auto context, renderer::TryCreateGlContext(bench.gl));
    MF_ASSIGN_OR_RETURN(auto r, renderer::SceneRenderer::Create(context.get(), plain, mesh, ropts));
    renderer::RenderBuffers before;
    MF_RETURN_IF_ERROR(r->Render(WorldFromCamera(plain.start, CameraMount{}), &before));
    std::ostringstream figures;
    figures << std::fixed << std::setprecision(2) << "Cycles; edges within "
            << result.edge_contrast_within << ", lum. error " << result.luminance_error;
    std::vector<cv::Mat> tiles = {Labelled(before.rgb, name + ": before (vertex)"),
                                  Labelled(result.ours_bgr, "after (baked)"),
                                  Labelled(result.reference_bgr, figures.str())};
    cv::Mat row;
    cv::hconcat(tiles, row);
    rows.push_back(row);
    log << "realism sheet: " << name << "\n";
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  MF_RETURN_IF_ERROR(WriteImageAtomic(options.out, sheet));
  log << "wrote " << options.out << "\n";
  return Status::Ok();
}

}  // namespace monofrontier::tools
