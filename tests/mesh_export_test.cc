#include "worlds/mesh_export.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace monofrontier::worlds {
namespace {

namespace fs = std::filesystem;

// One straight wall 4 m x 2.5 m x 0.1 m along x and a 4 x 1 m floor.
World ExportWorld() {
  World world;
  world.name = "export_test";
  world.ceiling.enabled = false;
  world.floor.polygon = {{0, -1}, {4, -1}, {4, 0}, {0, 0}};
  Wall wall;
  wall.points = {{0, 0}, {4, 0}};
  wall.thickness = 0.1;
  wall.height = 2.5;
  wall.material = "paint";
  world.walls.push_back(wall);
  Material paint;
  paint.name = "paint";
  paint.color = {0.5, 0.25, 1.0};
  world.materials["paint"] = paint;
  return world;
}

struct Counts {
  size_t vertices = 0, faces = 0;
  aiVector3D lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
};

Counts Count(const aiScene* scene) {
  Counts counts;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    counts.vertices += mesh->mNumVertices;
    counts.faces += mesh->mNumFaces;
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      counts.lo = aiVector3D(std::min(counts.lo.x, p.x), std::min(counts.lo.y, p.y),
                             std::min(counts.lo.z, p.z));
      counts.hi = aiVector3D(std::max(counts.hi.x, p.x), std::max(counts.hi.y, p.y),
                             std::max(counts.hi.z, p.z));
    }
  }
  return counts;
}

void ExpectNear(const aiVector3D& a, float x, float y, float z) {
  constexpr float kTol = 1e-5f;  // metres
  EXPECT_NEAR(a.x, x, kTol);
  EXPECT_NEAR(a.y, y, kTol);
  EXPECT_NEAR(a.z, z, kTol);
}

std::vector<std::string> Listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(MeshExport, GlbRoundTripIsYUp) {
  testing::TempDir dir;
  const World world = ExportWorld();
  auto mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  size_t vertices = 0, faces = 0;
  for (const MeshBatch& b : mesh->batches) {
    vertices += b.vertices.size();
    faces += b.indices.size() / 3;
  }
  const std::string path = dir.File("scene.glb");
  const Status status = ExportSceneMesh(world, *mesh, path);
  ASSERT_TRUE(status.ok()) << status.error().message;
  EXPECT_EQ(Listing(dir.path()), std::vector<std::string>{"scene.glb"});

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  EXPECT_EQ(scene->mNumMeshes, mesh->batches.size());
  const Counts counts = Count(scene);
  EXPECT_EQ(counts.vertices, vertices);
  EXPECT_EQ(counts.faces, faces);
  // World [0,4] x [-1,0.05] x [0,2.5] (z up) -> (x, z, -y).
  ExpectNear(counts.lo, 0, 0, -0.05f);
  ExpectNear(counts.hi, 4, 2.5f, 1);
  // Material colour and names.
  bool found_paint = false;
  for (unsigned m = 0; m < scene->mNumMaterials; ++m) {
    aiString name;
    scene->mMaterials[m]->Get(AI_MATKEY_NAME, name);
    if (std::string(name.C_Str()) != "paint") continue;
    found_paint = true;
    aiColor4D base;
    ASSERT_EQ(scene->mMaterials[m]->Get(AI_MATKEY_BASE_COLOR, base), AI_SUCCESS);
    EXPECT_NEAR(base.r, 0.5, 1e-5);
    EXPECT_NEAR(base.g, 0.25, 1e-5);
    EXPECT_NEAR(base.b, 1.0, 1e-5);
  }
  EXPECT_TRUE(found_paint);
  bool found_node = false;
  for (unsigned c = 0; c < scene->mRootNode->mNumChildren; ++c) {
    if (std::string(scene->mRootNode->mChildren[c]->mName.C_Str()) == "walls[0]") found_node = true;
  }
  EXPECT_TRUE(found_node);
}

TEST(MeshExport, ObjRoundTripKeepsZUpAndReferencesItsMtl) {
  testing::TempDir dir;
  const World world = ExportWorld();
  auto mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  size_t faces = 0;
  for (const MeshBatch& b : mesh->batches) faces += b.indices.size() / 3;
  const std::string path = dir.File("sub/scene.obj");  // parent is created
  const Status status = ExportSceneMesh(world, *mesh, path);
  ASSERT_TRUE(status.ok()) << status.error().message;
  EXPECT_EQ(Listing(dir.File("sub")), (std::vector<std::string>{"scene.mtl", "scene.obj"}));
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("mtllib scene.mtl"), std::string::npos);

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  const Counts counts = Count(scene);
  EXPECT_EQ(counts.faces, faces);
  EXPECT_EQ(counts.vertices, 3 * faces);  // the OBJ importer unshares vertices
  ExpectNear(counts.lo, 0, -1, 0);
  ExpectNear(counts.hi, 4, 0.05f, 2.5f);
}

TEST(MeshExport, GltfAndPlyWriteTheirFiles) {
  testing::TempDir dir;
  const World world = ExportWorld();
  auto mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  ASSERT_TRUE(ExportSceneMesh(world, *mesh, dir.File("scene.gltf")).ok());
  ASSERT_TRUE(ExportSceneMesh(world, *mesh, dir.File("scene.ply")).ok());
  EXPECT_EQ(Listing(dir.path()),
            (std::vector<std::string>{"scene.bin", "scene.gltf", "scene.ply"}));
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(dir.File("scene.ply"), 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  const Counts counts = Count(scene);
  ExpectNear(counts.hi, 4, 0.05f, 2.5f);
}

TEST(MeshExport, UnknownExtensionIsAnError) {
  testing::TempDir dir;
  const World world = ExportWorld();
  auto mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  const std::string path = dir.File("scene.stl");
  const Status status = ExportSceneMesh(world, *mesh, path);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            path + ": unknown mesh file extension \".stl\" (supported: .glb, .gltf, .obj, .ply)");
  EXPECT_TRUE(Listing(dir.path()).empty());
}

TEST(MeshExport, EmptyMeshIsAnError) {
  testing::TempDir dir;
  const std::string path = dir.File("scene.glb");
  const Status status = ExportSceneMesh(World{}, SceneMesh{}, path);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message, path + ": nothing to export, the scene mesh has no triangles");
}

}  // namespace
}  // namespace monofrontier::worlds
