#include "worlds/props.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace monofrontier::worlds {

// ---------------------------------------------------------------------------
// Props.

void PropPartsBounds(const std::vector<PropPart>& parts, Eigen::Vector3d* lo,
                     Eigen::Vector3d* hi) {
  *lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  *hi = -*lo;
  for (const PropPart& part : parts) {
    for (const Eigen::Vector3d& p : part.positions) {
      *lo = lo->cwiseMin(p);
      *hi = hi->cwiseMax(p);
    }
  }
}

namespace {

// The counts a PLY header declares ("element vertex 2000000000"), or -1 when
// the file is not PLY. Only the header (at most 64 KiB) is read.
void PlyHeaderCounts(const std::string& path, long long* vertices, long long* faces) {
  *vertices = *faces = -1;
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return;
  std::string head(65536, '\0');
  head.resize(std::fread(head.data(), 1, head.size(), file));
  std::fclose(file);
  if (head.rfind("ply", 0) != 0) return;
  *vertices = *faces = 0;
  std::istringstream in(head);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string keyword, element;
    long long count = 0;
    words >> keyword;
    if (keyword == "end_header") break;
    if (keyword != "element" || !(words >> element >> count)) continue;
    if (element == "vertex") *vertices = count;
    if (element == "face") *faces = count;
  }
}

}  // namespace

Result<std::vector<PropPart>> LoadPropParts(const Prop& prop, int index) {
  const std::string field = (prop.mesh_where.empty() ? "" : prop.mesh_where + ": ") + "props[" +
                            std::to_string(index) + "].mesh: ";
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(prop.mesh_path, ec);
  if (!ec && bytes > static_cast<uintmax_t>(kMaxMeshFileBytes)) {
    return Error{field + prop.mesh_path + ": file too large (more than " +
                 std::to_string(kMaxMeshFileBytes) + " bytes)"};
  }
  long long ply_vertices = 0, ply_faces = 0;
  PlyHeaderCounts(prop.mesh_path, &ply_vertices, &ply_faces);
  if (ply_vertices > kMaxMeshVertices || ply_vertices < -1) {
    return Error{field + prop.mesh_path + ": " + std::to_string(ply_vertices) +
                 " vertices in the PLY header, more than the limit of " +
                 std::to_string(kMaxMeshVertices)};
  }
  if (ply_faces > kMaxMeshTriangles || ply_faces < -1) {
    return Error{field + prop.mesh_path + ": " + std::to_string(ply_faces) +
                 " faces in the PLY header, more than the limit of " +
                 std::to_string(kMaxMeshTriangles)};
  }
  Assimp::Importer importer;
  const aiScene* scene = nullptr;
  try {
    // No aiProcess_FlipUVs: the glTF2 importer of assimp 5.2 flips V already.
    scene = importer.ReadFile(prop.mesh_path, aiProcess_Triangulate | aiProcess_GenSmoothNormals |
                                                  aiProcess_JoinIdenticalVertices |
                                                  aiProcess_PreTransformVertices);
  } catch (const std::bad_alloc&) {
    return Error{field + "cannot load " + prop.mesh_path + ": out of memory"};
  } catch (const std::exception& e) {
    return Error{field + "cannot load " + prop.mesh_path + ": " + e.what()};
  }
  if (scene == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    return Error{field + "cannot load " + prop.mesh_path + ": " + importer.GetErrorString()};
  }
  // y-up files: x stays, y_file -> z_world, z_file -> -y_world.
  const auto axes = [&](const aiVector3D& v) -> Eigen::Vector3d {
    return prop.z_up ? Eigen::Vector3d(v.x, v.y, v.z) : Eigen::Vector3d(v.x, -v.z, v.y);
  };
  const Eigen::Vector3d& scale = prop.scale;
  const bool mirrored = scale.x() * scale.y() * scale.z() < 0;
  std::vector<PropPart> parts;
  size_t triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    PropPart part;
    part.positions.reserve(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      part.positions.push_back(axes(mesh->mVertices[v]).cwiseProduct(scale));
      const double reach = part.positions.back().cwiseAbs().maxCoeff();
      if (!(reach <= kMaxMeshExtentM)) {
        return Error{field + prop.mesh_path + ": vertex " + std::to_string(v) + " lies " +
                     FormatOptionValue(reach) + " m from the prop origin after scale (at most " +
                     FormatOptionValue(kMaxMeshExtentM) + " m)"};
      }
      Eigen::Vector3d normal(0, 0, 1);
      if (mesh->HasNormals()) {
        normal = axes(mesh->mNormals[v]).cwiseQuotient(scale);
        if (normal.norm() > 1e-12) normal.normalize();
        else normal = Eigen::Vector3d(0, 0, 1);
      }
      part.normals.push_back(normal);
      if (mesh->HasTextureCoords(0)) {
        part.uvs.emplace_back(mesh->mTextureCoords[0][v].x, mesh->mTextureCoords[0][v].y);
      }
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      part.indices.push_back(face.mIndices[0]);
      part.indices.push_back(face.mIndices[mirrored ? 2 : 1]);
      part.indices.push_back(face.mIndices[mirrored ? 1 : 2]);
    }
    if (part.indices.empty()) continue;
    triangles += part.indices.size() / 3;
    if (triangles > static_cast<size_t>(kMaxMeshTriangles)) {
      return Error{field + prop.mesh_path + ": more than " + std::to_string(kMaxMeshTriangles) +
                   " triangles"};
    }
    if (mesh->HasVertexColors(0) && mesh->mNumVertices > 0) {
      // MeshVertex has no colour: a vertex-coloured mesh (PLY) gets its mean.
      Eigen::Vector3d sum(0, 0, 0);
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiColor4D& c = mesh->mColors[0][v];
        sum += Eigen::Vector3d(c.r, c.g, c.b);
      }
      part.color = (sum / mesh->mNumVertices).cast<float>();
    } else if (mesh->mMaterialIndex < scene->mNumMaterials) {
      const aiMaterial* material = scene->mMaterials[mesh->mMaterialIndex];
      aiColor4D base;
      aiColor3D diffuse;
      if (material->Get(AI_MATKEY_BASE_COLOR, base) == AI_SUCCESS) {
        part.color = Eigen::Vector3f(base.r, base.g, base.b);
      } else if (material->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS) {
        part.color = Eigen::Vector3f(diffuse.r, diffuse.g, diffuse.b);
      }
    }
    parts.push_back(std::move(part));
  }
  if (triangles == 0) return Error{field + prop.mesh_path + " has no triangles"};
  return parts;
}

Eigen::Vector3d PropToWorld(const Prop& prop, const Eigen::Vector3d& p) {
  const double c = std::cos(prop.yaw), s = std::sin(prop.yaw);
  return Eigen::Vector3d(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()) + prop.position;
}

}  // namespace monofrontier::worlds
