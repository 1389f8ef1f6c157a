#pragma once

// Triangle geometry of a world, grouped in batches that share a material,
// a class and an instance: what the renderer uploads and the exporter writes.

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

struct MeshVertex {
  float position[3];  // world frame, metres
  float normal[3];    // world frame, unit
  float uv[2];        // texture coordinates in metres along the surface
                      // (divided by Material::scale_m when shading);
                      // props with their own UVs use uv_in_metres = false
};

struct MeshBatch {
  std::string material;          // key into World::materials ("" = default)
  ClassId class_id = ClassId::kNone;
  uint16_t instance_id = 0;      // 0 = none; see SceneMesh::instances
  bool uv_in_metres = true;      // false: uv are the mesh file's [0,1] UVs
  Eigen::Vector3f base_color{1, 1, 1};  // multiplies the material (props' own
                                        // diffuse colour when no material)
  // Baked lighting only: light emitted besides the material's own emission
  // (a fixture's diffuser), and the index into Lighting::lights of the light
  // the batch belongs to (-1: none). A light's fixture is left out of the
  // ray-traced scene: the light itself stands for it.
  Eigen::Vector3f emission{0, 0, 0};
  int light = -1;
  std::vector<MeshVertex> vertices;
  std::vector<uint32_t> indices;  // triangles, counter-clockwise seen from
                                  // the side the normal points to
};

struct InstanceInfo {
  uint16_t id = 0;      // >= 1, unique in the scene, stable for a world file
  ClassId class_id = ClassId::kNone;
  std::string name;     // e.g. "walls[0]", "doors[1].leaf", "desks[0]"
};

struct SceneMesh {
  std::vector<MeshBatch> batches;
  std::vector<InstanceInfo> instances;  // instances[k].id == k + 1
};

// Builds the triangles of every wall (with door and window openings cut
// out), door leaf and frame, window frame and outside backdrop, desk, prop
// (loaded through assimp), the floor polygon and the ceiling; then the
// architectural detail the world asks for (skirting boards, door
// architraves, light fixtures), after everything else so that the other
// instance ids do not depend on it.
// Fails only on unreadable prop meshes; the error names the file.
Result<SceneMesh> BuildSceneMesh(const World& world);

}  // namespace monofrontier::worlds
