#pragma once

// Lightmaps baked per surface texel with Intel Embree (Lighting::Model::
// kBaked; DESIGN §3.6). The lights never move, so the diffuse light of
// every surface is ray traced once at world load and the fragment shader
// only samples it:
//   - direct light of every light, with shadows; a point light with a
//     radius is a sphere sampled light_samples times (soft shadows), all
//     of a texel's shadow rays traced only when its first shadow_probes
//     ones disagree (a penumbra);
//   - the first diffuse bounce: gather_samples cosine-weighted rays per
//     texel, each picking up the direct light (times albedo) and the
//     emission of the surface it hits (emissive materials are sources:
//     light panels, a bright outdoors);
//   - lighting.bounces - 1 more bounces through the same rays: each picks
//     up the previous bounce's light of the texel it hit (a bounce costs
//     lookups, not rays);
//   - ambient occlusion: the world's ambient term (standing for the
//     bounces after the last) times the share of the rays that travel
//     farther than ao_distance_m;
//   - glossy materials (specular > 0) also reflect their surroundings:
//     specular times the indirect light (the lights' own reflection is the
//     run-time highlight).
// Indirect light is smoothed over 5 x 5 texels of its chart.
// Units: the light factor of light_baking.h (outgoing radiance = albedo *
// factor), with the same point-light falloff (PointLightFalloff).
//
// Layout: the triangles of each batch are grouped into charts (connected,
// coplanar), each chart a rectangle of texels of texel_m in the plane (ten
// times coarser for window backdrops, which are large and seen only through
// the opening) with one texel of border, packed into one atlas. Texels whose centre lies off
// the chart's triangles are evaluated at the nearest point on them (so
// bilinear filtering never reads an unlit texel); texels that lie inside
// other geometry (most gather rays hit back faces) take their neighbours'
// light.
//
// Deterministic: every texel is computed on its own from a random stream
// seeded by its atlas position, and Embree's scene is built on one thread,
// so the lightmap is the same bytes for any `threads`.

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"
#include "worlds/scene_mesh.h"
#include "worlds/world.h"

namespace monofrontier::renderer {

struct BakeSettings {
  double texel_m = 0.05;      // metres per texel side, [0.01, 1]
  int light_samples = 16;     // shadow rays per light with a radius, [1, 256]
  int gather_samples = 16;    // bounce/occlusion rays per texel, [1, 1024]
  // Shadow rays traced first per light with a radius, [0, 64]: when all of
  // them agree (fully lit or fully shadowed), the other samples take their
  // visibility without a ray. 0 or 1 traces every sample (a reference
  // bake). Used when light_samples >= 2 * shadow_probes.
  int shadow_probes = 4;
  double ao_distance_m = 0.5; // metres, occlusion range, > 0
  int threads = 0;            // worker threads; 0 = hardware concurrency
  // Most texels the atlas may hold (DESIGN §8.3): 16 M texels are 192 MB of
  // float RGB. >= 1.
  long long max_texels = 16000000;

  Status Check() const;
};

// Where each triangle corner lands in the atlas.
struct LightmapLayout {
  int width = 0, height = 0;  // texels
  // Per batch of the mesh: 2 floats (u, v in [0, 1], v = row / height) per
  // triangle corner, 6 per triangle, in the batch's index order.
  std::vector<std::vector<float>> corner_uv;
};

struct Lightmap {
  LightmapLayout layout;
  std::vector<float> texels;  // RGB light factor, row-major, width * height * 3
};

// The atlas layout of `mesh` at `texel_m` (no ray tracing). Fails when it
// would exceed settings.max_texels.
Result<LightmapLayout> BuildLightmapLayout(const worlds::SceneMesh& mesh,
                                           const BakeSettings& settings);

// Bakes the lightmap of `mesh` lit by `world.lighting` and the materials'
// emission. Errors: Embree's own (device, scene build), the texel limit.
Result<Lightmap> BakeLightmap(const worlds::World& world, const worlds::SceneMesh& mesh,
                              const BakeSettings& settings);

// Mean albedo of a material as the bake sees it (its procedural texture's
// mean colour, without the seed-dependent variation).
Eigen::Vector3d MeanAlbedo(const worlds::Material& material);

}  // namespace monofrontier::renderer
