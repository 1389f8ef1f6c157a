#pragma once

// Static lighting baked into vertices. The worlds' lights never move, so the
// diffuse light at a surface point is computed once, on the CPU, at the
// vertices of a conforming tessellation of every triangle by the global grid
// planes x, y, z = k * cell_m; the fragment shader only interpolates it.
// On llvmpipe this is what makes rendering fast: per-fragment lighting was
// more than half of the frame time.
//
// Conforming: a triangle edge shared by two triangles is cut by the same
// global planes at bit-identical points (intersections are computed from
// the edge's endpoints in a canonical order), so no T-junction cracks open.

#include <vector>

#include "worlds/scene_mesh.h"
#include "worlds/world.h"

namespace monofrontier::renderer {

struct LitVertex {
  float position[3];     // world frame, metres
  float normal[3];       // unit, as built
  float uv[2];           // as built
  float light_front[3];  // irradiance factor on the side the normal points to
  float light_back[3];   // ... on the other side (thin surfaces seen from behind)
};

// A point light's attenuation at squared distance d2 (>= 1e-12): inverse
// square, clamped inside 1 m (a ceiling light does not blow out the ceiling
// around it), with a smooth window reaching 0 at the light's range. Shared
// by the vertex lighting and the lightmap bake.
double PointLightFalloff(const worlds::Light& light, double d2);

// Diffuse light factor (ambient + lights) at `point` on a surface facing
// `normal`: the same model the renderer uses for every pixel.
Eigen::Vector3d DiffuseLight(const worlds::Lighting& lighting, const Eigen::Vector3d& point,
                             const Eigen::Vector3d& normal);

// Splits every triangle of `batch` by the planes x, y, z = k * cell_m and
// lights the resulting vertices. Returns a non-indexed triangle list.
// Its time and memory grow with the number of cells each triangle crosses:
// check TessellatedTrianglesEstimate first (the renderer does).
std::vector<LitVertex> TessellateAndLight(const worlds::MeshBatch& batch,
                                          const worlds::Lighting& lighting, double cell_m);

// An estimate (within a small factor, from above for planar triangles) of
// the triangles TessellateAndLight(batch, ., cell_m) returns, computed from
// each triangle's bounding box without tessellating: finite for any finite
// input, +inf for non-finite vertices.
double TessellatedTrianglesEstimate(const worlds::MeshBatch& batch, double cell_m);

}  // namespace monofrontier::renderer
