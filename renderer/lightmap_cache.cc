#include "renderer/lightmap_cache.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/files.h"
#include "core/hash.h"

namespace monofrontier::renderer {
namespace {

constexpr char kMagic[10] = {'M', 'F', 'L', 'I', 'G', 'H', 'T', 'M', 'A', 'P'};
// Bumped whenever the bake's output for the same inputs changes.
constexpr uint32_t kFormatVersion = 2;  // 2: bounces, probed shadows, 5 x 5 smoothing, glossy reflection
constexpr size_t kHeaderBytes = sizeof(kMagic) + 4 + 8 + 4 + 4;
constexpr size_t kMaxEntryBytes = size_t{1} << 30;

template <typename T>
void Put(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <typename T>
T Get(const std::string& bytes, size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

void AddVector(Fnv1a* h, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) h->Add(v[k]);
}

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const char* LightmapSourceName(LightmapSource source) {
  switch (source) {
    case LightmapSource::kBaked: return "baked";
    case LightmapSource::kCache: return "cache";
    case LightmapSource::kRebuiltCorrupt: return "rebuilt (corrupt entry)";
    case LightmapSource::kRebuiltStale: return "rebuilt (stale entry)";
  }
  return "?";
}

uint64_t LightmapKey(const worlds::World& world, const worlds::SceneMesh& mesh,
                     const BakeSettings& settings) {
  Fnv1a h;
  h.Add(kFormatVersion);
  h.Add(settings.texel_m);
  h.Add(settings.light_samples);
  h.Add(settings.gather_samples);
  h.Add(settings.shadow_probes);
  h.Add(settings.ao_distance_m);
  h.Add(world.lighting.ambient);
  h.Add(world.lighting.bounces);
  h.Add(static_cast<uint64_t>(world.lighting.lights.size()));
  for (const worlds::Light& l : world.lighting.lights) {
    h.Add(static_cast<int>(l.type));
    AddVector(&h, l.position);
    AddVector(&h, l.direction);
    AddVector(&h, l.color);
    h.Add(l.intensity);
    h.Add(l.range);
    h.Add(l.radius);
  }
  h.Add(static_cast<uint64_t>(mesh.batches.size()));
  for (const worlds::MeshBatch& b : mesh.batches) {
    const worlds::Material& m = world.MaterialOrDefault(b.material);
    AddVector(&h, MeanAlbedo(m));
    AddVector(&h, m.emission);
    for (int k = 0; k < 3; ++k) {
      h.Add(b.base_color[k]);
      h.Add(b.emission[k]);
    }
    h.Add(b.light);
    h.Add(static_cast<uint64_t>(b.vertices.size()));
    h.Add(b.vertices.data(), b.vertices.size() * sizeof(worlds::MeshVertex));
    h.Add(static_cast<uint64_t>(b.indices.size()));
    h.Add(b.indices.data(), b.indices.size() * sizeof(uint32_t));
  }
  return h.value();
}

std::string EncodeLightmap(const Lightmap& lightmap, uint64_t key) {
  std::string out(kMagic, sizeof(kMagic));
  Put(&out, kFormatVersion);
  Put(&out, key);
  Put(&out, static_cast<uint32_t>(lightmap.layout.width));
  Put(&out, static_cast<uint32_t>(lightmap.layout.height));
  out.append(reinterpret_cast<const char*>(lightmap.texels.data()),
             lightmap.texels.size() * sizeof(float));
  Fnv1a h;
  h.Add(out.data(), out.size());
  Put(&out, h.value());
  return out;
}

Result<std::vector<float>> DecodeLightmap(const std::string& bytes, uint64_t key,
                                          const LightmapLayout& layout) {
  if (bytes.size() < kHeaderBytes + 8 || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    return Error{"corrupt: not a lightmap file or truncated"};
  }
  Fnv1a h;
  h.Add(bytes.data(), bytes.size() - 8);
  if (h.value() != Get<uint64_t>(bytes, bytes.size() - 8)) {
    return Error{"corrupt: checksum mismatch"};
  }
  const uint32_t version = Get<uint32_t>(bytes, sizeof(kMagic));
  if (version != kFormatVersion) {
    return Error{"stale: format version " + std::to_string(version) + ", expected " +
                 std::to_string(kFormatVersion)};
  }
  if (Get<uint64_t>(bytes, sizeof(kMagic) + 4) != key) return Error{"stale: another key"};
  const uint32_t w = Get<uint32_t>(bytes, sizeof(kMagic) + 12);
  const uint32_t hgt = Get<uint32_t>(bytes, sizeof(kMagic) + 16);
  if (static_cast<int>(w) != layout.width || static_cast<int>(hgt) != layout.height) {
    return Error{"stale: atlas " + std::to_string(w) + " x " + std::to_string(hgt) +
                 ", the mesh gives " + std::to_string(layout.width) + " x " +
                 std::to_string(layout.height)};
  }
  const size_t floats = static_cast<size_t>(w) * hgt * 3;
  if (bytes.size() != kHeaderBytes + floats * sizeof(float) + 8) {
    return Error{"corrupt: size does not match the atlas"};
  }
  std::vector<float> texels(floats);
  std::memcpy(texels.data(), bytes.data() + kHeaderBytes, floats * sizeof(float));
  return texels;
}

Result<LightmapLoad> LoadOrBakeLightmap(const worlds::World& world, const worlds::SceneMesh& mesh,
                                        const BakeSettings& settings,
                                        const std::string& cache_dir) {
  MF_RETURN_IF_ERROR(settings.Check());
  const auto t0 = std::chrono::steady_clock::now();
  LightmapLoad load;
  const uint64_t key = LightmapKey(world, mesh, settings);
  if (!cache_dir.empty()) {
    char name[32];
    std::snprintf(name, sizeof(name), "%016llx.lightmap", static_cast<unsigned long long>(key));
    load.path = (std::filesystem::path(cache_dir) / name).string();
    std::error_code ec;
    if (std::filesystem::exists(load.path, ec)) {
      MF_ASSIGN_OR_RETURN(auto layout, BuildLightmapLayout(mesh, settings));
      auto bytes = ReadFile(load.path, kMaxEntryBytes);
      auto texels = bytes.ok() ? DecodeLightmap(*bytes, key, layout)
                               : Result<std::vector<float>>(Error{"corrupt: " + bytes.error().message});
      if (texels.ok()) {
        load.lightmap.layout = std::move(layout);
        load.lightmap.texels = std::move(*texels);
        load.source = LightmapSource::kCache;
        load.seconds = Since(t0);
        return load;
      }
      load.reason = texels.error().message;
      load.source = load.reason.rfind("stale", 0) == 0 ? LightmapSource::kRebuiltStale
                                                      : LightmapSource::kRebuiltCorrupt;
    }
  }
  MF_ASSIGN_OR_RETURN(load.lightmap, BakeLightmap(world, mesh, settings));
  if (!load.path.empty()) {
    MF_RETURN_IF_ERROR(WriteFileAtomic(load.path, EncodeLightmap(load.lightmap, key)));
  }
  load.seconds = Since(t0);
  return load;
}

std::string DefaultLightmapCacheDir() {
  namespace fs = std::filesystem;
  if (const char* dir = std::getenv("MONOFRONTIER_CACHE_DIR"); dir != nullptr && *dir) {
    return (fs::path(dir) / "lightmaps").string();
  }
  if (const char* dir = std::getenv("XDG_CACHE_HOME"); dir != nullptr && *dir) {
    return (fs::path(dir) / "monofrontier" / "lightmaps").string();
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home) {
    return (fs::path(home) / ".cache" / "monofrontier" / "lightmaps").string();
  }
  return "";
}

}  // namespace monofrontier::renderer
