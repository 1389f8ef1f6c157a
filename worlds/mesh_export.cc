#include "worlds/mesh_export.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <cctype>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/files.h"

namespace monofrontier::worlds {
namespace {

namespace fs = std::filesystem;

aiString AiString(const std::string& s) {
  aiString out;
  out.Set(s);
  return out;
}

// The aiScene owns everything below it (its destructor delete[]s the arrays
// and deletes the meshes, materials and nodes), so every array here is
// allocated with new[] and handed over at once.
bool Exported(const MeshBatch& batch) {
  return batch.indices.size() >= 3 && !batch.vertices.empty();
}

// `texture` as PNG bytes (BGR for OpenCV's encoder; the file holds RGB).
Result<std::vector<unsigned char>> EncodePng(const std::string& key, const cv::Mat& rgb) {
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    return Error{"texture of material \"" + key + "\" is not an 8-bit RGB image"};
  }
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgr, png)) {
    return Error{"texture of material \"" + key + "\" could not be encoded as PNG"};
  }
  return png;
}

Result<std::unique_ptr<aiScene>> MakeScene(const World& world, const SceneMesh& mesh, bool y_up,
                                           const std::map<std::string, ExportTexture>& textures) {
  std::vector<const MeshBatch*> batches;
  std::vector<size_t> batch_index;
  for (size_t b = 0; b < mesh.batches.size(); ++b) {
    const MeshBatch& batch = mesh.batches[b];
    if (Exported(batch)) {
      batches.push_back(&batch);
      batch_index.push_back(b);
    }
  }
  const std::vector<std::string> names = ExportedMaterialNames(world, mesh);
  std::map<uint16_t, std::string> instance_names;
  for (const InstanceInfo& info : mesh.instances) instance_names[info.id] = info.name;

  // Embedded textures, one per material key used, in key order (encoded
  // before the scene's arrays exist: an error must not leave them half set).
  std::map<std::string, unsigned> texture_index;
  std::vector<std::vector<unsigned char>> pngs;
  for (const MeshBatch* batch : batches) {
    if (textures.count(batch->material) == 0 || texture_index.count(batch->material)) continue;
    texture_index[batch->material] = 0;
  }
  for (auto& [key, index] : texture_index) {
    MF_ASSIGN_OR_RETURN(auto png, EncodePng(key, textures.at(key).rgb));
    index = static_cast<unsigned>(pngs.size());
    pngs.push_back(std::move(png));
  }
  auto scene = std::make_unique<aiScene>();
  const unsigned count = static_cast<unsigned>(batches.size());
  scene->mRootNode = new aiNode(world.name.empty() ? std::string("world") : world.name);
  scene->mRootNode->mNumChildren = count;
  scene->mRootNode->mChildren = new aiNode*[count];
  scene->mNumMeshes = count;
  scene->mMeshes = new aiMesh*[count];
  scene->mNumMaterials = count;
  scene->mMaterials = new aiMaterial*[count];

  if (!pngs.empty()) {
    scene->mNumTextures = static_cast<unsigned>(pngs.size());
    scene->mTextures = new aiTexture*[pngs.size()];
    unsigned k = 0;
    for (const auto& [key, index] : texture_index) {
      auto* texture = new aiTexture();
      const std::vector<unsigned char>& png = pngs[index];
      texture->mWidth = static_cast<unsigned>(png.size());  // compressed: byte count
      texture->mHeight = 0;
      std::copy_n("png", 4, texture->achFormatHint);
      // aiTexture's destructor delete[]s pcData as aiTexel[].
      const size_t texels = (png.size() + sizeof(aiTexel) - 1) / sizeof(aiTexel);
      texture->pcData = new aiTexel[texels];
      std::memcpy(texture->pcData, png.data(), png.size());
      texture->mFilename = AiString(key.empty() ? std::string("default") : key);
      scene->mTextures[k++] = texture;
    }
  }

  const auto convert = [y_up](const float* v) {
    return y_up ? aiVector3D(v[0], v[2], -v[1]) : aiVector3D(v[0], v[1], v[2]);
  };
  for (unsigned k = 0; k < count; ++k) {
    const MeshBatch& batch = *batches[k];
    const auto it = instance_names.find(batch.instance_id);
    const std::string name = it != instance_names.end()
                                 ? it->second
                                 : std::string(ClassName(batch.class_id)) + "_" + std::to_string(k);

    // Material.
    const Eigen::Vector3f colour =
        world.MaterialOrDefault(batch.material).color.cast<float>().cwiseProduct(batch.base_color);
    const std::string& material_name = names[batch_index[k]];
    auto* material = new aiMaterial();
    const aiString ai_name = AiString(material_name);
    material->AddProperty(&ai_name, AI_MATKEY_NAME);
    const auto textured = texture_index.find(batch.material);
    const ExportTexture* texture =
        textured != texture_index.end() ? &textures.at(batch.material) : nullptr;
    // With a texture the image holds the material's colours; the factor is
    // the batch's tint alone (the renderer's texture * base_color).
    const Eigen::Vector3f factor = texture != nullptr ? batch.base_color : colour;
    const aiColor3D diffuse(factor.x(), factor.y(), factor.z());
    material->AddProperty(&diffuse, 1, AI_MATKEY_COLOR_DIFFUSE);
    const aiColor4D base(factor.x(), factor.y(), factor.z(), 1.0f);
    material->AddProperty(&base, 1, AI_MATKEY_BASE_COLOR);
    if (texture != nullptr) {
      const aiString path = AiString("*" + std::to_string(textured->second));
      material->AddProperty(&path, AI_MATKEY_TEXTURE(aiTextureType_DIFFUSE, 0));
      material->AddProperty(&path, AI_MATKEY_TEXTURE(aiTextureType_BASE_COLOR, 0));
      const int wrap_u = aiTextureMapMode_Wrap;
      const int wrap_v = texture->clamp_v ? aiTextureMapMode_Clamp : aiTextureMapMode_Wrap;
      for (aiTextureType type : {aiTextureType_DIFFUSE, aiTextureType_BASE_COLOR}) {
        material->AddProperty(&wrap_u, 1, AI_MATKEY_MAPPINGMODE_U(type, 0));
        material->AddProperty(&wrap_v, 1, AI_MATKEY_MAPPINGMODE_V(type, 0));
      }
    }
    scene->mMaterials[k] = material;
    const float uv_scale = texture != nullptr && batch.uv_in_metres
                               ? static_cast<float>(1.0 / texture->repeat_m)
                               : 1.0f;

    // Mesh.
    auto* ai_mesh = new aiMesh();
    ai_mesh->mName = AiString(name);
    ai_mesh->mMaterialIndex = k;
    ai_mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    const unsigned nv = static_cast<unsigned>(batch.vertices.size());
    ai_mesh->mNumVertices = nv;
    ai_mesh->mVertices = new aiVector3D[nv];
    ai_mesh->mNormals = new aiVector3D[nv];
    ai_mesh->mTextureCoords[0] = new aiVector3D[nv];
    ai_mesh->mNumUVComponents[0] = 2;
    for (unsigned v = 0; v < nv; ++v) {
      const MeshVertex& vertex = batch.vertices[v];
      ai_mesh->mVertices[v] = convert(vertex.position);
      ai_mesh->mNormals[v] = convert(vertex.normal);
      // assimp's glTF exporter writes v as 1 - v; with a texture, v is
      // flipped here first so that the file's v is the renderer's.
      const float tv = vertex.uv[1] * uv_scale;
      ai_mesh->mTextureCoords[0][v] =
          aiVector3D(vertex.uv[0] * uv_scale, texture != nullptr ? 1.0f - tv : tv, 0.0f);
    }
    const unsigned nf = static_cast<unsigned>(batch.indices.size() / 3);
    ai_mesh->mNumFaces = nf;
    ai_mesh->mFaces = new aiFace[nf];
    for (unsigned f = 0; f < nf; ++f) {
      aiFace& face = ai_mesh->mFaces[f];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3];
      for (int c = 0; c < 3; ++c) face.mIndices[c] = batch.indices[3 * f + c];
    }
    scene->mMeshes[k] = ai_mesh;

    // Node.
    auto* node = new aiNode(name);
    node->mParent = scene->mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{k};
    scene->mRootNode->mChildren[k] = node;
  }
  return std::move(scene);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

std::vector<std::string> ExportedMaterialNames(const World& world, const SceneMesh& mesh) {
  struct Variant {
    Eigen::Vector3f colour, emission;
    bool fixture;
  };
  std::map<std::string, std::vector<Variant>> seen_by_name;
  std::vector<std::string> names(mesh.batches.size());
  for (size_t b = 0; b < mesh.batches.size(); ++b) {
    const MeshBatch& batch = mesh.batches[b];
    if (!Exported(batch)) continue;
    const Material& material = world.MaterialOrDefault(batch.material);
    const Variant variant{material.color.cast<float>().cwiseProduct(batch.base_color),
                          material.emission.cast<float>() + batch.emission, batch.light >= 0};
    std::string name = batch.material.empty() ? ClassName(batch.class_id) : batch.material;
    std::vector<Variant>& seen = seen_by_name[name];
    auto found = std::find_if(seen.begin(), seen.end(), [&](const Variant& v) {
      return (v.colour - variant.colour).cwiseAbs().maxCoeff() < 1e-6f &&
             (v.emission - variant.emission).cwiseAbs().maxCoeff() < 1e-6f &&
             v.fixture == variant.fixture;
    });
    if (found == seen.end()) {
      seen.push_back(variant);
      found = seen.end() - 1;
    }
    const long index = found - seen.begin();
    if (index > 0) name += "_" + std::to_string(index + 1);
    names[b] = name;
  }
  return names;
}

Status ExportSceneMesh(const World& world, const SceneMesh& mesh, const std::string& out_path) {
  return ExportSceneMesh(world, mesh, out_path, MeshExportOptions{});
}

Status ExportSceneMesh(const World& world, const SceneMesh& mesh, const std::string& out_path,
                       const MeshExportOptions& options) {
  const fs::path target(out_path);
  const std::string extension = Lower(target.extension().string());
  const char* format = nullptr;
  if (extension == ".glb") format = "glb2";
  else if (extension == ".gltf") format = "gltf2";
  else if (extension == ".obj") format = "obj";
  else if (extension == ".ply") format = "ply";
  if (format == nullptr) {
    return Error{out_path + ": unknown mesh file extension \"" + target.extension().string() +
                 "\" (supported: .glb, .gltf, .obj, .ply)"};
  }
  const bool y_up = extension == ".glb" || extension == ".gltf";
  for (const auto& [key, texture] : options.textures) {
    if (!(texture.repeat_m > 0) || !std::isfinite(texture.repeat_m)) {
      return Error{out_path + ": texture of material \"" + key + "\" has repeat_m " +
                   std::to_string(texture.repeat_m) + ", expected > 0"};
    }
  }
  static const std::map<std::string, ExportTexture> kNoTextures;
  auto made = MakeScene(world, mesh, y_up, y_up ? options.textures : kNoTextures);
  if (!made.ok()) return Error{out_path + ": " + made.error().message};
  std::unique_ptr<aiScene> scene = std::move(*made);
  if (scene->mNumMeshes == 0) {
    return Error{out_path + ": nothing to export, the scene mesh has no triangles"};
  }

  // Export into a private directory beside the target so that the sidecar
  // files get their final names (the OBJ's `mtllib`, the glTF's buffer uri
  // are derived from the file name), then rename everything into place.
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  MF_RETURN_IF_ERROR(MakeDirs(dir.string()));
  static std::atomic<int> counter{0};
  const fs::path tmp_dir = dir / ("." + target.filename().string() + ".tmp-" +
                                  std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::error_code ec;
  fs::remove_all(tmp_dir, ec);
  fs::create_directory(tmp_dir, ec);
  if (ec) return Error{out_path + ": cannot create " + tmp_dir.string() + ": " + ec.message()};
  const auto fail = [&](const std::string& message) -> Status {
    std::error_code ignored;
    fs::remove_all(tmp_dir, ignored);
    return Error{out_path + ": " + message};
  };

  const fs::path tmp_main = tmp_dir / target.filename();
  {
    Assimp::Exporter exporter;
    if (exporter.Export(scene.get(), format, tmp_main.string()) != aiReturn_SUCCESS) {
      return fail(std::string("assimp export failed: ") + exporter.GetErrorString());
    }
  }
  if (!fs::exists(tmp_main)) return fail("assimp export failed: it wrote no file");
  std::vector<fs::path> sidecars;
  for (const fs::directory_entry& entry : fs::directory_iterator(tmp_dir)) {
    if (entry.path().filename() != target.filename()) sidecars.push_back(entry.path());
  }
  std::sort(sidecars.begin(), sidecars.end());
  sidecars.push_back(tmp_main);
  for (const fs::path& file : sidecars) {
    fs::rename(file, dir / file.filename(), ec);
    if (ec) return fail("cannot move " + file.string() + " into place: " + ec.message());
  }
  fs::remove_all(tmp_dir, ec);
  return Status::Ok();
}

}  // namespace monofrontier::worlds
