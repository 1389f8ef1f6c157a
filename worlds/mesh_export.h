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
// colour, emission or fixture flag gets a "_2", "_3", ... suffix;
// ExportedMaterialNames) and whose diffuse / base colour is
// World::MaterialOrDefault(material).color times the batch's base_color.
// UVs are the batch's (metres, or the prop file's).
//
// Textures (MeshExportOptions::textures, glTF only): a material key with a
// texture gets the image embedded in the file (PNG, as the material's base
// colour / diffuse texture), and then the renderer's texture mapping: the
// UVs of batches whose UVs are in metres are divided by the texture's
// repeat (TextureRepeatMetres), so one repeat of the image covers the same
// surface as in the renderer, and the base colour factor is the batch's
// base_color alone (the image already holds the material's colours). The
// image's texels are linear albedo, like the renderer's (no sRGB decode), so
// a viewer that decodes base-colour images as sRGB shows them lighter. The
// sampler repeats in u and v (v clamps for outdoor backdrops). glTF's
// v = 0 is the image's top row, as in the renderer. Keys without a texture,
// and every key in OBJ / PLY, keep the base colour export above.
//
// The output appears atomically: everything is exported into a temporary
// directory next to `out_path`, then renamed into place, sidecar files
// (.mtl, .bin) first and the main file last. Missing parent directories are
// created.

#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/status.h"
#include "worlds/scene_mesh.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

// Errors (word for word):
//   "<out_path>: unknown mesh file extension \".stl\" (supported: .glb, .gltf, .obj, .ply)"
//   "<out_path>: nothing to export, the scene mesh has no triangles"
//   "<out_path>: assimp export failed: <assimp error>"
//   "<out_path>: texture of material \"<key>\" is not an 8-bit RGB image"
//   "<out_path>: texture of material \"<key>\" has repeat_m <value>, expected > 0"
Status ExportSceneMesh(const World& world, const SceneMesh& mesh, const std::string& out_path);

// The material name ExportSceneMesh gives each batch of `mesh` (index =
// batch index; "" for batches without a triangle, which it skips). Batches
// of one key differ in name when their colour (material colour times
// base_color), emission (material's plus batch's) or fixture flag
// (MeshBatch::light >= 0) differ, so a name carries one emission.
std::vector<std::string> ExportedMaterialNames(const World& world, const SceneMesh& mesh);

struct ExportTexture {
  cv::Mat rgb;            // CV_8UC3, RGB order, row 0 = v 0 (MakeMaterialTexture's)
  double repeat_m = 1.0;  // metres of surface per repeat of the image, > 0
  bool clamp_v = false;   // clamp instead of repeat along v (outdoor backdrops)
};

struct MeshExportOptions {
  // Material key (MeshBatch::material) -> its texture. Empty: base colours
  // only, exactly the export of the three-argument overload.
  std::map<std::string, ExportTexture> textures;
};

Status ExportSceneMesh(const World& world, const SceneMesh& mesh, const std::string& out_path,
                       const MeshExportOptions& options);

}  // namespace monofrontier::worlds
