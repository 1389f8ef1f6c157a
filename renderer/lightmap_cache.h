#pragma once

// The on-disk cache of baked lightmaps (DESIGN §3.6). An entry is keyed by
// a hash of everything the bake reads: the resolved world's triangles (so
// its parameters, overrides and jitter), materials' mean albedo and
// emission, the lights, the ambient term, the texel size and the bake
// settings (not the thread count, which changes nothing; not the render
// seed, which only changes the textures the bake does not read).
//
// File `<dir>/<key as 16 hex digits>.lightmap`: "MFLIGHTMAP", format
// version, key, width, height, float RGB texels, and an FNV-1a checksum of
// all of it. Written atomically (core/files.h), so parallel workers that
// bake the same world at once each write a complete file and the last
// rename wins; a reader sees a complete file or none. An entry that does
// not decode (truncated, checksum wrong: corrupt) or describes another bake
// (key, version or atlas size differ: stale) is baked again and replaced.

#include <cstdint>
#include <string>

#include "core/status.h"
#include "renderer/lightmap_bake.h"

namespace monofrontier::renderer {

uint64_t LightmapKey(const worlds::World& world, const worlds::SceneMesh& mesh,
                     const BakeSettings& settings);

enum class LightmapSource { kBaked, kCache, kRebuiltCorrupt, kRebuiltStale };
const char* LightmapSourceName(LightmapSource source);  // "baked", "cache", ...

struct LightmapLoad {
  Lightmap lightmap;
  LightmapSource source = LightmapSource::kBaked;
  std::string path;     // the cache entry ("" without a cache)
  std::string reason;   // why a cache entry was rebuilt
  double seconds = 0;   // wall time of the bake or the load
};

// The cache entry's bytes, and their decoding against `key` and the layout
// the mesh gives (`layout`): errors say "corrupt: ..." or "stale: ...".
std::string EncodeLightmap(const Lightmap& lightmap, uint64_t key);
Result<std::vector<float>> DecodeLightmap(const std::string& bytes, uint64_t key,
                                          const LightmapLayout& layout);

// The lightmap of `mesh` from `cache_dir` when a valid entry exists, else
// baked (and stored there). cache_dir "" = no cache: always baked.
Result<LightmapLoad> LoadOrBakeLightmap(const worlds::World& world, const worlds::SceneMesh& mesh,
                                        const BakeSettings& settings,
                                        const std::string& cache_dir);

// $MONOFRONTIER_CACHE_DIR/lightmaps, else $XDG_CACHE_HOME/monofrontier/
// lightmaps, else $HOME/.cache/monofrontier/lightmaps, else "" (no cache).
std::string DefaultLightmapCacheDir();

}  // namespace monofrontier::renderer
