#pragma once

// Prop meshes (World::props) read through assimp, for the scene mesh and
// the candidate edges.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/status.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

// A prop mesh read through assimp, in the prop frame: z up (after the y-up
// to z-up turn when z_up = false) and scaled, before yaw and position.
struct PropPart {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;  // unit, same frame
  std::vector<Eigen::Vector2d> uvs;      // the file's UVs; empty if none
  std::vector<uint32_t> indices;         // triangles
  Eigen::Vector3f color{1, 1, 1};        // mean vertex colour if the mesh has
                                         // vertex colours, else its material's
                                         // base colour (glTF) or diffuse colour
};
// Limits of one prop mesh (DESIGN §8.3), checked before assimp allocates:
// the file's size, and a PLY header's vertex and face counts.
constexpr long long kMaxMeshFileBytes = 64LL << 20;  // 64 MiB
constexpr long long kMaxMeshVertices = 1000000;
constexpr long long kMaxMeshTriangles = 1000000;
// Every vertex, scaled, must lie within this distance of the prop origin.
constexpr double kMaxMeshExtentM = 100.0;

// Loads props[index]; errors start with the mesh field's position (the
// prop's mesh_where, when known) and field: "<file>:<line>:<col>:
// props[0].mesh: cannot load /abs/path: <assimp error>", "... has no
// triangles", "... : <n> vertices in the PLY header, more than the limit of
// 1000000", "... : vertex 3 lies 1e+30 m from the prop origin after scale
// (at most 100 m)", "... : file too large (more than 67108864 bytes)".
Result<std::vector<PropPart>> LoadPropParts(const Prop& prop, int index);
// Bounding box of all parts' positions (in the parts' frame).
void PropPartsBounds(const std::vector<PropPart>& parts, Eigen::Vector3d* lo, Eigen::Vector3d* hi);
// Prop frame -> world: yaw about z, then position.
Eigen::Vector3d PropToWorld(const Prop& prop, const Eigen::Vector3d& p);

}  // namespace monofrontier::worlds
