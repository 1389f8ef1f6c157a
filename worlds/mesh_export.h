#pragma once

// Writes a SceneMesh as a 3D file (for Blender, MeshLab, viewers) through
// assimp's exporters, chosen by the extension of the output path:
//   .glb  -> "glb2"  (binary glTF 2, one file)
//   .gltf -> "gltf2" (glTF 2 JSON plus its <stem>.bin buffer beside it)
//   .obj  -> "obj"   (plus <stem>.mtl beside it, referenced by `mtllib`)
//   .ply  -> "ply"   (all batches in one PLY, no materials)
//
// Frames: glTF is y-up, so for .glb/.gltf every position and normal is turned
// from the world's z-up frame to y-up, (x, y, z) -> (x, z, -y), and the file
// opens upright in Blender. OBJ and PLY keep the world frame (z up, metres).
//
// Content: one mesh per SceneMesh batch, named after its instance
// ("walls[0]", "doors[1].leaf"), each under its own node of that name, and
// one material per batch whose name is the batch's material key (or the class
// name, e.g. "prop", when the key is empty; a name reused with a different
// colour gets a "_2", "_3", ... suffix) and whose diffuse / base colour is
// World::MaterialOrDefault(material).color times the batch's base_color.
// UVs are the batch's (metres, or the prop file's).
//
// The output appears atomically: everything is exported into a temporary
// directory next to `out_path`, then renamed into place, sidecar files
// (.mtl, .bin) first and the main file last. Missing parent directories are
// created.

#include <string>

#include "core/status.h"
#include "worlds/scene_mesh.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

// Errors (word for word):
//   "<out_path>: unknown mesh file extension \".stl\" (supported: .glb, .gltf, .obj, .ply)"
//   "<out_path>: nothing to export, the scene mesh has no triangles"
//   "<out_path>: assimp export failed: <assimp error>"
Status ExportSceneMesh(const World& world, const SceneMesh& mesh, const std::string& out_path);

}  // namespace monofrontier::worlds
