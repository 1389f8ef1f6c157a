#include "worlds/mesh_export.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/files.h"
#include "renderer/material_textures.h"
#include "tools/commands.h"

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

// The glb's JSON chunk and binary chunk.
struct Glb {
  nlohmann::json json;
  std::string bin;
};
Glb ReadGlb(const std::string& path) {
  auto bytes = ReadFile(path);
  EXPECT_TRUE(bytes.ok());
  Glb glb;
  if (!bytes.ok() || bytes->size() < 28) return glb;
  uint32_t json_length = 0, bin_length = 0;
  std::memcpy(&json_length, bytes->data() + 12, 4);
  glb.json = nlohmann::json::parse(bytes->substr(20, json_length));
  const size_t bin_at = 20 + json_length;
  std::memcpy(&bin_length, bytes->data() + bin_at, 4);
  glb.bin = bytes->substr(bin_at + 8, bin_length);
  return glb;
}

std::string BufferView(const Glb& glb, int index) {
  const nlohmann::json& view = glb.json["bufferViews"][index];
  return glb.bin.substr(view.value("byteOffset", 0), view["byteLength"].get<size_t>());
}

// The float vectors of accessor `index` (tightly packed, as assimp writes).
std::vector<std::vector<float>> Accessor(const Glb& glb, int index, int components) {
  const nlohmann::json& a = glb.json["accessors"][index];
  const std::string view = BufferView(glb, a["bufferView"].get<int>());
  const size_t offset = a.value("byteOffset", 0);
  std::vector<std::vector<float>> out(a["count"].get<size_t>(), std::vector<float>(components));
  for (size_t i = 0; i < out.size(); ++i) {
    std::memcpy(out[i].data(), view.data() + offset + i * components * sizeof(float),
                components * sizeof(float));
  }
  return out;
}

World TexturedWorld() {
  World world = ExportWorld();
  Material tiles;
  tiles.name = "tiles";
  tiles.kind = Material::Kind::kTiles;
  tiles.color = {0.6, 0.6, 0.55};
  tiles.color2 = {0.3, 0.3, 0.3};
  tiles.scale_m = 0.5;
  tiles.contrast = 0.1;
  world.materials["tiles"] = tiles;
  world.floor.material = "tiles";
  return world;
}

TEST(MeshExport, GlbEmbedsTheRendererTexturesAndMapsThemAsTheRendererDoes) {
  testing::TempDir dir;
  const World world = TexturedWorld();
  auto mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  auto options = tools::RendererTextures(world, *mesh, 7, 64);
  ASSERT_TRUE(options.ok()) << options.error().message;
  ASSERT_EQ(options->textures.count("tiles"), 1u);
  const std::string path = dir.File("scene.glb");
  const Status status = ExportSceneMesh(world, *mesh, path, *options);
  ASSERT_TRUE(status.ok()) << status.error().message;
  EXPECT_EQ(Listing(dir.path()), std::vector<std::string>{"scene.glb"});  // images inside

  const Glb glb = ReadGlb(path);
  const nlohmann::json& j = glb.json;
  ASSERT_TRUE(j.contains("images"));
  EXPECT_EQ(j["images"].size(), options->textures.size());
  bool found_tiles = false;
  for (const nlohmann::json& m : j["materials"]) {
    if (m["name"] != "tiles") continue;
    found_tiles = true;
    const nlohmann::json& pbr = m["pbrMetallicRoughness"];
    // The image holds the colours; the factor is the batch tint (1, 1, 1).
    // (glTF's default factor, 1, is left out of the file.)
    const nlohmann::json factor = pbr.value("baseColorFactor", nlohmann::json{1.0, 1.0, 1.0, 1.0});
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(factor[k].get<double>(), 1.0, 1e-6);
    const int texture = pbr["baseColorTexture"]["index"].get<int>();
    const int image = j["textures"][texture]["source"].get<int>();
    EXPECT_EQ(j["images"][image]["mimeType"], "image/png");
    const std::string png = BufferView(glb, j["images"][image]["bufferView"].get<int>());
    const cv::Mat bgr = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
    ASSERT_EQ(bgr.rows, 64);
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    // Exactly the renderer's texture for this material, seed and size.
    auto expected = renderer::MakeMaterialTexture(world.materials.at("tiles"), 7, 64);
    ASSERT_TRUE(expected.ok());
    EXPECT_EQ(cv::norm(rgb, *expected, cv::NORM_INF), 0.0);
    if (j["textures"][texture].contains("sampler")) {
      const nlohmann::json& sampler = j["samplers"][j["textures"][texture]["sampler"].get<int>()];
      EXPECT_EQ(sampler.value("wrapS", 10497), 10497);  // REPEAT
      EXPECT_EQ(sampler.value("wrapT", 10497), 10497);
    }
  }
  EXPECT_TRUE(found_tiles);

  // The floor's UVs: metres divided by the texture's repeat (4 tiles of
  // 0.5 m = 2 m), v as the renderer's (row 0 of the image at v = 0).
  bool found_floor = false;
  const double repeat = renderer::TextureRepeatMetres(world.materials.at("tiles"));
  for (const nlohmann::json& m : j["meshes"]) {
    const nlohmann::json& primitive = m["primitives"][0];
    if (j["materials"][primitive["material"].get<int>()]["name"] != "tiles") continue;
    found_floor = true;
    const auto positions = Accessor(glb, primitive["attributes"]["POSITION"].get<int>(), 3);
    const auto uvs = Accessor(glb, primitive["attributes"]["TEXCOORD_0"].get<int>(), 2);
    const MeshBatch* floor = nullptr;
    for (const MeshBatch& b : mesh->batches) {
      if (b.material == "tiles") floor = &b;
    }
    ASSERT_NE(floor, nullptr);
    ASSERT_EQ(uvs.size(), floor->vertices.size());
    for (size_t v = 0; v < uvs.size(); ++v) {
      // glTF (x, y, z) = world (x, z, -y): the same vertex order.
      EXPECT_NEAR(positions[v][0], floor->vertices[v].position[0], 1e-6);
      EXPECT_NEAR(uvs[v][0], floor->vertices[v].uv[0] / repeat, 1e-6);
      EXPECT_NEAR(uvs[v][1], floor->vertices[v].uv[1] / repeat, 1e-6);
    }
  }
  EXPECT_TRUE(found_floor);
}

TEST(MeshExport, WithoutTexturesTheGlbKeepsBaseColoursAndMetreUvs) {
  testing::TempDir dir;
  const World world = TexturedWorld();
  auto mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  const std::string path = dir.File("scene.glb");
  ASSERT_TRUE(ExportSceneMesh(world, *mesh, path).ok());
  const Glb glb = ReadGlb(path);
  EXPECT_FALSE(glb.json.contains("images"));
  for (const nlohmann::json& m : glb.json["meshes"]) {
    const nlohmann::json& primitive = m["primitives"][0];
    const nlohmann::json& material = glb.json["materials"][primitive["material"].get<int>()];
    if (material["name"] != "tiles") continue;
    EXPECT_NEAR(material["pbrMetallicRoughness"]["baseColorFactor"][0].get<double>(), 0.6, 1e-6);
    const auto uvs = Accessor(glb, primitive["attributes"]["TEXCOORD_0"].get<int>(), 2);
    float max_u = 0;
    for (const auto& uv : uvs) max_u = std::max(max_u, uv[0]);
    EXPECT_NEAR(max_u, 4.0, 1e-5);  // the floor is 4 m long: UVs in metres
  }
}

TEST(MeshExport, MaterialNamesSplitByEmissionAndFixture) {
  World world = ExportWorld();
  SceneMesh mesh;
  MeshBatch a;
  a.material = "paint";
  a.vertices.resize(3);
  a.indices = {0, 1, 2};
  MeshBatch b = a, c = a, d = a;
  b.emission = {1, 1, 1};  // a diffuser
  c.light = 0;             // a fixture's housing
  d.indices.clear();       // skipped
  mesh.batches = {a, b, c, a, d};
  EXPECT_EQ(ExportedMaterialNames(world, mesh),
            (std::vector<std::string>{"paint", "paint_2", "paint_3", "paint", ""}));
}

TEST(MeshExport, BadTextureIsAnError) {
  testing::TempDir dir;
  const World world = ExportWorld();
  auto mesh = BuildSceneMesh(world);
  ASSERT_TRUE(mesh.ok());
  MeshExportOptions options;
  options.textures["paint"].rgb = cv::Mat(4, 4, CV_8UC1, cv::Scalar(0));
  const std::string path = dir.File("scene.glb");
  Status status = ExportSceneMesh(world, *mesh, path, options);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            path + ": texture of material \"paint\" is not an 8-bit RGB image");
  options.textures["paint"].rgb = cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  options.textures["paint"].repeat_m = 0;
  status = ExportSceneMesh(world, *mesh, path, options);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            path + ": texture of material \"paint\" has repeat_m 0.000000, expected > 0");
  EXPECT_TRUE(Listing(dir.path()).empty());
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
