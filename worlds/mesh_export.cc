#include "worlds/mesh_export.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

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
std::unique_ptr<aiScene> MakeScene(const World& world, const SceneMesh& mesh, bool y_up) {
  std::vector<const MeshBatch*> batches;
  for (const MeshBatch& batch : mesh.batches) {
    if (batch.indices.size() >= 3 && !batch.vertices.empty()) batches.push_back(&batch);
  }
  std::map<uint16_t, std::string> instance_names;
  for (const InstanceInfo& info : mesh.instances) instance_names[info.id] = info.name;

  auto scene = std::make_unique<aiScene>();
  const unsigned count = static_cast<unsigned>(batches.size());
  scene->mRootNode = new aiNode(world.name.empty() ? std::string("world") : world.name);
  scene->mRootNode->mNumChildren = count;
  scene->mRootNode->mChildren = new aiNode*[count];
  scene->mNumMeshes = count;
  scene->mMeshes = new aiMesh*[count];
  scene->mNumMaterials = count;
  scene->mMaterials = new aiMaterial*[count];

  std::map<std::string, std::vector<Eigen::Vector3f>> colours_by_name;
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
    std::string material_name = batch.material.empty() ? ClassName(batch.class_id) : batch.material;
    {
      std::vector<Eigen::Vector3f>& seen = colours_by_name[material_name];
      auto found = std::find_if(seen.begin(), seen.end(), [&](const Eigen::Vector3f& c) {
        return (c - colour).cwiseAbs().maxCoeff() < 1e-6f;
      });
      if (found == seen.end()) {
        seen.push_back(colour);
        found = seen.end() - 1;
      }
      const long variant = found - seen.begin();
      if (variant > 0) material_name += "_" + std::to_string(variant + 1);
    }
    auto* material = new aiMaterial();
    const aiString ai_name = AiString(material_name);
    material->AddProperty(&ai_name, AI_MATKEY_NAME);
    const aiColor3D diffuse(colour.x(), colour.y(), colour.z());
    material->AddProperty(&diffuse, 1, AI_MATKEY_COLOR_DIFFUSE);
    const aiColor4D base(colour.x(), colour.y(), colour.z(), 1.0f);
    material->AddProperty(&base, 1, AI_MATKEY_BASE_COLOR);
    scene->mMaterials[k] = material;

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
      ai_mesh->mTextureCoords[0][v] = aiVector3D(vertex.uv[0], vertex.uv[1], 0.0f);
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
  return scene;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

Status ExportSceneMesh(const World& world, const SceneMesh& mesh, const std::string& out_path) {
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
  std::unique_ptr<aiScene> scene = MakeScene(world, mesh, y_up);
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
