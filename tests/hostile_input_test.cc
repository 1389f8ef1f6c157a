// Hostile but realistic inputs (DESIGN §8.3): every case found by hand and
// by the fuzzers (fuzz/README.md) is an error that says where and what,
// found before any large allocation, never a crash, a hang or a write
// outside the output folder.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/files.h"
#include "core/text.h"
#include "dataset/dataset.h"
#include "detector/crf_model.h"
#include "renderer/light_baking.h"
#include "renderer/material_textures.h"
#include "scenarios/scenario.h"
#include "scenarios/suite.h"
#include "scoring/tracks_file.h"
#include "tests/test_util.h"
#include "worlds/expression.h"
#include "worlds/props.h"
#include "worlds/world_loader.h"

namespace monofrontier {
namespace {

using ::monofrontier::testing::SourcePath;
using ::monofrontier::testing::TempDir;

void Write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// A PNG whose IHDR claims width x height (no pixel data follows).
std::string PngHeader(uint32_t width, uint32_t height) {
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR", 8);
  for (uint32_t v : {width, height}) {
    for (int shift = 24; shift >= 0; shift -= 8) png += static_cast<char>((v >> shift) & 0xff);
  }
  png += std::string("\x08\x02\0\0\0", 5);  // 8-bit RGB
  png += std::string(4, '\0');              // CRC (never checked: not decoded)
  return png;
}

// A JPEG of SOI, one APP0 and a baseline SOF0 that claims width x height.
std::string JpegHeader(uint16_t width, uint16_t height) {
  std::string jpg("\xff\xd8\xff\xe0\x00\x10JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00", 20);
  jpg += std::string("\xff\xc0\x00\x11\x08", 5);
  jpg += static_cast<char>(height >> 8);
  jpg += static_cast<char>(height & 0xff);
  jpg += static_cast<char>(width >> 8);
  jpg += static_cast<char>(width & 0xff);
  jpg += std::string("\x03\x01\x22\x00\x02\x11\x01\x03\x11\x01", 10);
  return jpg;
}

// ------------------------------------------------------------ bounded reader

TEST(ReadFile, EndlessStreamStopsAtTheLimit) {
  const Result<std::string> r = ReadFile("/dev/zero", 1 << 20);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "/dev/zero: file too large (more than 1048576 bytes)");
  const Result<std::string> d = ReadFile("/dev/zero");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message, "/dev/zero: file too large (more than 67108864 bytes)");
}

TEST(ReadFile, LargeRegularFileIsRefusedByItsSize) {
  TempDir tmp;
  const std::string path = tmp.File("big.yaml");
  {
    std::ofstream out(path, std::ios::binary);
    out.seekp((200 << 20) - 1);  // a sparse 200 MB file: nothing to read if refused by size
    out.put('x');
  }
  const Result<std::string> r = ReadFile(path, 1 << 20);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, path + ": file too large (more than 1048576 bytes)");
  Write(path, "abc");
  ASSERT_TRUE(ReadFile(path, 3).ok());
  EXPECT_EQ(*ReadFile(path, 3), "abc");
  EXPECT_FALSE(ReadFile(path, 2).ok());
}

TEST(ReadFile, EveryLoaderReadsThroughTheLimit) {
  const std::string what = "/dev/zero: file too large (more than 1048576 bytes)";
  EXPECT_EQ(scenarios::LoadScenario("/dev/zero").error().message, what);
  EXPECT_EQ(scenarios::LoadSuite("/dev/zero").error().message, what);
  EXPECT_EQ(scenarios::LoadScenarioOrSuite("/dev/zero").error().message, what);
  EXPECT_EQ(worlds::LoadWorld("/dev/urandom").error().message,
            "/dev/urandom: file too large (more than 16777216 bytes)");
  EXPECT_EQ(detector::LoadCrfModel("/dev/zero").error().message,
            "/dev/zero: file too large (more than 16777216 bytes)");
  EXPECT_EQ(dataset::ReadCalibration("/dev/zero").error().message, what);
  EXPECT_EQ(dataset::ReadTumTrajectory("/dev/zero").error().message,
            "/dev/zero: file too large (more than 67108864 bytes)");
}

// A 200 MB scenario was read whole before its size error: now refused by
// its size, before a byte is read (a sparse file: nothing to read).
TEST(ReadFile, HugeScenarioIsRefusedBeforeReading) {
  TempDir tmp;
  const std::string path = tmp.File("huge.yaml");
  {
    std::ofstream out(path, std::ios::binary);
    out << "name: s\n";
    out.seekp((200 << 20) - 1);
    out.put('\n');
  }
  const std::string what = path + ": file too large (more than 1048576 bytes)";
  EXPECT_EQ(scenarios::LoadScenario(path).error().message, what);
  EXPECT_EQ(scenarios::LoadScenarioOrSuite(path).error().message, what);
  EXPECT_EQ(scenarios::LoadSuite(path).error().message, what);
}

TEST(ReadFile, DatasetRgbListFromAnEndlessStream) {
  TempDir tmp;
  const std::string real = SourcePath("tests/data/real/tum_fr1_xyz_24/");
  Write(tmp.File("calibration.yaml"), *ReadFile(real + "calibration.yaml"));
  Write(tmp.File("odometry.txt"), *ReadFile(real + "odometry.txt"));
  std::filesystem::create_symlink("/dev/zero", tmp.File("rgb.txt"));
  const auto r = dataset::DatasetReader::Open(tmp.path(), dataset::ReaderOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, tmp.File("rgb.txt") + ": file too large (more than 67108864 bytes)");
}

// --------------------------------------------------------------- image reader

TEST(ReadImageFile, HugePngHeaderIsRefusedBeforeDecoding) {
  TempDir tmp;
  const std::string path = tmp.File("huge.png");
  Write(path, PngHeader(100000, 100000));
  const ImageHeader header = ReadImageHeader(path);
  EXPECT_EQ(header.width, 100000);
  EXPECT_EQ(header.height, 100000);
  const Result<cv::Mat> r = ReadImageFile(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            path + ": image of 100000 x 100000 pixels is too large (at most 67108864 pixels)");
}

TEST(ReadImageFile, HugeJpegHeaderIsRefusedBeforeDecoding) {
  TempDir tmp;
  const std::string path = tmp.File("huge.jpg");
  Write(path, JpegHeader(60000, 50000));
  const Result<cv::Mat> r = ReadImageFile(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            path + ": image of 60000 x 50000 pixels is too large (at most 67108864 pixels)");
}

TEST(ReadImageFile, RealImagesReadAndOthersAreClearErrors) {
  TempDir tmp;
  const std::string real =
      SourcePath("tests/data/real/tum_fr1_xyz_24/rgb/1305031109.175464.jpg");
  const ImageHeader header = ReadImageHeader(real);
  EXPECT_EQ(header.width, 640);
  EXPECT_EQ(header.height, 480);
  const Result<cv::Mat> ok = ReadImageFile(real, cv::IMREAD_COLOR);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->size(), cv::Size(640, 480));
  EXPECT_FALSE(ReadImageFile(real, cv::IMREAD_COLOR, 640 * 480 - 1).ok());
  const std::string png = tmp.File("small.png");
  ASSERT_TRUE(cv::imwrite(png, cv::Mat(3, 5, CV_8UC3, cv::Scalar(1, 2, 3))));
  EXPECT_EQ(ReadImageHeader(png).width, 5);
  EXPECT_EQ(ReadImageHeader(png).height, 3);
  EXPECT_EQ(ReadImageFile(tmp.File("none.png"), cv::IMREAD_COLOR).error().message,
            "cannot read image " + tmp.File("none.png") + " (missing or not an image)");
  Write(tmp.File("broken.png"), PngHeader(4, 4));
  EXPECT_FALSE(ReadImageFile(tmp.File("broken.png"), cv::IMREAD_COLOR).ok());
}

TEST(MaterialTexture, HugeImageNamesTheFieldPosition) {
  TempDir tmp;
  worlds::Material m;
  m.name = "poster";
  m.kind = worlds::Material::Kind::kImage;
  m.image_path = tmp.File("huge.png");
  m.image_where = "worlds/x.yaml:4:12";
  Write(m.image_path, PngHeader(100000, 100000));
  const Result<cv::Mat> t = renderer::MakeMaterialTexture(m, 0, 16);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().message, "worlds/x.yaml:4:12: materials.poster.image: " + m.image_path +
                                   ": image of 100000 x 100000 pixels is too large (at most "
                                   "67108864 pixels)");
}

// ----------------------------------------------------------------- file names

TEST(OutputPath, NamesStayInsideTheOutputFolder) {
  EXPECT_TRUE(IsSafeFileName("corridor_30deg_2m"));
  EXPECT_TRUE(IsSafeFileName("a.b-c_1"));
  for (const char* bad : {"", ".", "..", "a/b", "/abs", "a b", "a\\b", "x\n"}) {
    EXPECT_FALSE(IsSafeFileName(bad)) << bad;
  }
  EXPECT_TRUE(IsSafeRelativeName("ci/door_a0_d2_s1"));
  for (const char* bad : {"../../escape", "/etc", "a//b", "a/", "ci/..", "./x"}) {
    EXPECT_FALSE(IsSafeRelativeName(bad)) << bad;
  }
  EXPECT_EQ(*OutputPath("out", "runs/ci/a"), "out/runs/ci/a");
  EXPECT_EQ(OutputPath("out", "../../escape").error().message,
            "output name '../../escape': must be a non-empty name of letters, digits, '.', '_' "
            "or '-' (not '.' or '..')");
}

TEST(ScenarioName, PathLikeNamesAreLocatedErrors) {
  for (const std::string name : {"../../escape", "/tmp/x", "a b"}) {
    const Result<scenarios::Scenario> s = scenarios::LoadScenarioFromString(
        "name: '" + name + "'\nworld: ../worlds/corridor_t.yaml\n"
        "trajectory: {waypoints: {segments: [{wait: 1}]}}\n",
        SourcePath("scenarios/test.yaml"));
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_EQ(s.error().message,
              SourcePath("scenarios/test.yaml") +
                  ":1:7: name: must be a non-empty name of letters, digits, '.', '_' or '-' (not "
                  "'.' or '..'), got '" + name + "'");
  }
}

// ------------------------------------------------------------------- numbers

TEST(ParseDecimal, OnlyWholeFiniteDecimals) {
  double v = 0;
  EXPECT_TRUE(ParseDecimal("1305031109.175464", &v));
  EXPECT_DOUBLE_EQ(v, 1305031109.175464);
  EXPECT_TRUE(ParseDecimal("-2e-3", &v));
  EXPECT_DOUBLE_EQ(v, -2e-3);
  EXPECT_TRUE(ParseDecimal("+7", &v));
  EXPECT_DOUBLE_EQ(v, 7);
  for (const char* bad : {"0x10", "inf", "nan", "1.5s", "1e999", "", "-", "x"}) {
    EXPECT_FALSE(ParseDecimal(bad, &v)) << bad;
  }
}

// ---------------------------------------------------------------- datasets

class HostileDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string real = SourcePath("tests/data/real/tum_fr1_xyz_24/");
    for (const char* f : {"calibration.yaml", "odometry.txt", "rgb.txt"}) {
      Write(tmp_.File(f), *ReadFile(real + f));
    }
  }
  std::string OpenError() {
    const auto r = dataset::DatasetReader::Open(tmp_.path(), dataset::ReaderOptions{});
    return r.ok() ? "<opened>" : r.error().message;
  }
  TempDir tmp_;
};

TEST_F(HostileDataset, HexadecimalTimestampIsAnError) {
  Write(tmp_.File("rgb.txt"), "# list\n0x10 rgb/1305031109.175464.jpg\n");
  EXPECT_EQ(OpenError(), tmp_.File("rgb.txt") +
                             ":2: expected 'timestamp path', got '0x10 rgb/1305031109.175464.jpg'");
}

TEST_F(HostileDataset, OdometryValueWithTrailingCharactersIsAnError) {
  Write(tmp_.File("odometry.txt"), "1305031109.17 0 0 0 0 0 0 1x\n");
  EXPECT_EQ(OpenError(), tmp_.File("odometry.txt") +
                             ":1: expected 'timestamp tx ty tz qx qy qz qw', got "
                             "'1305031109.17 0 0 0 0 0 0 1x'");
}

TEST_F(HostileDataset, CalibrationWithoutFxIsAnError) {
  Write(tmp_.File("calibration.yaml"),
        "camera:\n  width: 640\n  height: 480\n  fy: 500\n  cx: 320\n  cy: 240\n");
  EXPECT_EQ(OpenError(), tmp_.File("calibration.yaml") + ":2:3: camera.fx: missing (required)");
}

TEST_F(HostileDataset, CalibrationWithADuplicatedKeyIsAnError) {
  Write(tmp_.File("calibration.yaml"),
        "camera:\n  width: 640\n  height: 480\n  fx: 500\n  fx: 501\n  fy: 500\n  cx: 320\n"
        "  cy: 240\n");
  EXPECT_EQ(OpenError(), tmp_.File("calibration.yaml") + ":5:3: camera.fx: duplicate key (first at line 4)");
}

TEST_F(HostileDataset, CalibrationWithAnUnknownKeyIsAnError) {
  Write(tmp_.File("calibration.yaml"),
        "camera:\n  width: 640\n  height: 480\n  fx: 500\n  fy: 500\n  cx: 320\n  cy: 240\n"
        "  fz: 3\n");
  EXPECT_EQ(OpenError(),
            tmp_.File("calibration.yaml") + ":8:3: camera.fz: unknown key (did you mean 'fx'?)");
  Write(tmp_.File("calibration.yaml"),
        "camera: {width: 640, height: 480, fx: 500, fy: 500, cx: 320, cy: 240}\nframerate: 30\n");
  EXPECT_EQ(OpenError(), tmp_.File("calibration.yaml") +
                             ":2:1: framerate: unknown key (expected one of: camera, mount, fps)");
}

TEST_F(HostileDataset, ShippedCalibrationStillReads) { EXPECT_EQ(OpenError(), "<opened>"); }

// ---------------------------------------------------------------- scenarios

std::string ResolveError(const std::string& trajectory_fields) {
  const std::string yaml =
      "name: slow\nworld: ../worlds/corridor_t.yaml\nseed: 1\ntrajectory:\n  approach:\n"
      "    target: {kind: wall_end, owner: north_west, near: [5.1, 1.8]}\n"
      "    angle_deg: 30\n    distance: 2.0\n" +
      trajectory_fields;
  const Result<scenarios::Scenario> s =
      scenarios::LoadScenarioFromString(yaml, SourcePath("scenarios/test.yaml"));
  if (!s.ok()) return s.error().message;
  const auto r = scenarios::ResolveScenario(*s);
  if (r.ok()) return "<resolved " + std::to_string(r->poses.size()) + ">";
  std::string message = r.error().message;
  const std::string prefix = SourcePath("scenarios/");
  if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
  return message;
}

TEST(FramesPerRun, TinySpeedIsAnErrorBeforeAnyPoseIsSampled) {
  EXPECT_EQ(ResolveError("    speed: 1e-9\n"),
            "test.yaml:4:1: trajectory: takes 1905911855.25 s, 57177355658 frames at 30 fps, more "
            "than the "
            "limit of 100000 frames per run (raise the speeds and accelerations, or shorten the "
            "path)");
}

TEST(FramesPerRun, SlowApproachAndWaypointSpeedsAreErrors) {
  // 1e-6 m/s once succeeded after 29 s at 1.5 GB of poses.
  EXPECT_EQ(ResolveError("    speed: 1e-6\n"),
            "test.yaml:4:1: trajectory: takes 1905911.85526 s, 57177356 frames at 30 fps, more "
            "than the limit of 100000 frames per run (raise the speeds and accelerations, or "
            "shorten the path)");
  const Result<scenarios::Scenario> s = scenarios::LoadScenarioFromString(
      "name: slow\nworld: ../worlds/corridor_t.yaml\ntrajectory:\n  waypoints:\n"
      "    segments: [{straight: 2.0, speed: 1e-9}]\n",
      SourcePath("scenarios/test.yaml"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  const auto r = scenarios::ResolveScenario(*s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            SourcePath("scenarios/test.yaml") +
                ":3:1: trajectory: takes 2000000000 s, 60000000000 frames at 30 fps, more than the "
                "limit of 100000 frames per run (raise the speeds and accelerations, or shorten "
                "the path)");
}

TEST(FramesPerRun, TinyAccelerationIsAnError) {
  EXPECT_EQ(ResolveError("    accel: 1e-12\n"),
            "test.yaml:4:1: trajectory: takes 2761095.32994 s, 82832860 frames at 30 fps, more "
            "than the limit of 100000 frames per run (raise the speeds and accelerations, or "
            "shorten the path)");
}

TEST(FramesPerRun, ExplicitLimitAndNominalRun) {
  const Result<scenarios::Scenario> s =
      scenarios::LoadScenario(SourcePath("scenarios/corridor_30deg_2m.yaml"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  const auto whole = scenarios::ResolveScenario(*s);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  const long long frames = static_cast<long long>(whole->poses.size());
  EXPECT_TRUE(scenarios::ResolveScenario(*s, frames).ok());
  const auto cut = scenarios::ResolveScenario(*s, frames - 1);
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.error().message.find("more than the limit of " + std::to_string(frames - 1) +
                                     " frames per run"),
            std::string::npos)
      << cut.error().message;
}

// ------------------------------------------------------------------- worlds

std::string WorldError(const std::string& yaml) {
  const Result<worlds::World> w = worlds::LoadWorldFromString(yaml, "test.yaml");
  return w.ok() ? "<loaded>" : w.error().message;
}

const std::string kHead = "name: t\nstart: {x: 1, y: 1}\nwalls:\n";

TEST(WorldLimits, AbsurdSizesAreLocatedErrors) {
  EXPECT_EQ(WorldError(kHead + "  - {points: [[0, 0], [4, 0]], thickness: 1e6}\n"),
            "test.yaml:4:43: walls[0].thickness: must be in (0, 10], got 1000000");
  EXPECT_EQ(WorldError(kHead + "  - {points: [[0, 0], [4, 0]], height: 1e6}\n"),
            "test.yaml:4:40: walls[0].height: must be in (0, 100], got 1000000");
  EXPECT_EQ(WorldError(kHead + "  - {points: [[0, 0], [4, 0]], height: 1e300}\n"),
            "test.yaml:4:40: walls[0].height: must be in (0, 100], got 1e+300");
  EXPECT_EQ(WorldError(kHead + "  - {points: [[-1e5, -1e5], [1e5, 1e5]]}\n"),
            "test.yaml:4:16: walls[0].points[0][0]: must be in [-500, 500], got -100000");
  EXPECT_EQ(WorldError(kHead + "  - {points: [[0, 0], [4, 0]]}\n"
                               "doors:\n  - {wall: 0, offset: 1, leaf_thickness: 1e300}\n"),
            "test.yaml:6:42: doors[0].leaf_thickness: must be in (0, 10], got 1e+300");
  const Result<worlds::World> prop = worlds::LoadWorldFromString(
      kHead + "  - {points: [[0, 0], [4, 0]]}\nprops:\n  - {mesh: meshes/cabinet.obj, scale: 1e300}\n",
      SourcePath("worlds/test.yaml"));
  ASSERT_FALSE(prop.ok());
  EXPECT_EQ(prop.error().message, SourcePath("worlds/test.yaml") +
                                      ":6:39: props[0].scale: must be in (0, 100], got 1e+300");
}

// The world's bounding box (wall and floor points, desk centres, prop
// positions) is at most kMaxWorldExtentM per side; the point that first
// crosses it is the error.
TEST(WorldLimits, ExtentPastTheLimitIsALocatedError) {
  const std::string box = "  - {points: [[0, 0], [150, 0], [150, 3], [0, 3]], closed: true}\n";
  EXPECT_EQ(WorldError(kHead + box), "<loaded>");
  EXPECT_EQ(WorldError(kHead + "  - {points: [[0, 0], [150, 0], [150.5, 3], [0, 3]], closed: true}\n"),
            "test.yaml:4:33: walls[0].points[2]: the world would span 150.5 x 3 m, more than the "
            "limit of 150 m per side");
  EXPECT_EQ(WorldError(kHead + box + "  - {points: [[20, -148], [20, 3]]}\n"),
            "test.yaml:5:15: walls[1].points[0]: the world would span 150 x 151 m, more than the "
            "limit of 150 m per side");
  EXPECT_EQ(WorldError(kHead + box + "floor: {polygon: [[0, 0], [150, 0], [150, 300]]}\n"),
            "test.yaml:5:37: floor.polygon[2]: the world would span 150 x 300 m, more than the "
            "limit of 150 m per side");
  EXPECT_EQ(WorldError(kHead + box + "desks:\n  - {center: [-1, 1]}\n"),
            "test.yaml:6:14: desks[0].center: the world would span 151 x 3 m, more than the limit "
            "of 150 m per side");
  const std::string world = SourcePath("worlds/test.yaml");
  const Result<worlds::World> prop = worlds::LoadWorldFromString(
      kHead + box + "props:\n  - {mesh: meshes/cabinet.obj, position: [1, 200, 0]}\n", world);
  ASSERT_FALSE(prop.ok());
  EXPECT_EQ(prop.error().message, world + ":6:42: props[0].position: the world would span 150 x "
                                          "200 m, more than the limit of 150 m per side");
  // A prop with no position stands at the origin, inside the box.
  EXPECT_TRUE(worlds::LoadWorldFromString(kHead + box + "props:\n  - {mesh: meshes/cabinet.obj}\n",
                                          world)
                  .ok());
}

// A prop of `mesh` (absolute path) at the origin, as the loader makes it.
worlds::Prop MeshProp(const std::string& mesh) {
  worlds::Prop p;
  p.mesh_path = mesh;
  p.mesh_where = "w.yaml:9:11";
  return p;
}

TEST(PropMesh, PlyHeaderClaimingBillionsOfVerticesIsRefusedBeforeLoading) {
  TempDir tmp;
  const std::string ply = tmp.File("huge.ply");
  Write(ply,
        "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
        "property float x\nproperty float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n");
  const auto parts = worlds::LoadPropParts(MeshProp(ply), 0);
  ASSERT_FALSE(parts.ok());
  EXPECT_EQ(parts.error().message, "w.yaml:9:11: props[0].mesh: " + ply +
                                       ": 2000000000 vertices in the PLY header, more than the "
                                       "limit of 1000000");
}

TEST(PropMesh, FarVerticesAreAnError) {
  TempDir tmp;
  const std::string obj = tmp.File("far.obj");
  Write(obj, "v 0 0 0\nv 1e30 0 0\nv 0 -1e30 1\nf 1 2 3\n");
  const auto parts = worlds::LoadPropParts(MeshProp(obj), 0);
  ASSERT_FALSE(parts.ok());
  EXPECT_EQ(parts.error().message, "w.yaml:9:11: props[0].mesh: " + obj +
                                       ": vertex 1 lies 1e+30 m from the prop origin after scale "
                                       "(at most 100 m)");
  Write(obj, "v 0 0 0\nv 1 0 0\nv 0 1 1\nf 1 2 3\n");
  EXPECT_TRUE(worlds::LoadPropParts(MeshProp(obj), 0).ok());
}

// ----------------------------------------------------------- tessellation

TEST(TessellatedTrianglesEstimate, GrowsWithTheCellsCrossedAndIsInfForInf) {
  worlds::MeshBatch batch;
  auto vertex = [](double x, double y, double z) {
    worlds::MeshVertex v{};
    v.position[0] = static_cast<float>(x);
    v.position[1] = static_cast<float>(y);
    v.position[2] = static_cast<float>(z);
    return v;
  };
  batch.vertices = {vertex(0.1, 0.1, 0), vertex(0.2, 0.1, 0), vertex(0.1, 0.2, 0)};
  batch.indices = {0, 1, 2};
  EXPECT_EQ(renderer::TessellatedTrianglesEstimate(batch, 1.0), 6.0);  // one cell
  batch.vertices = {vertex(0, 0, 0), vertex(1e6, 0, 0), vertex(0, 0, 1e6)};
  EXPECT_GT(renderer::TessellatedTrianglesEstimate(batch, 1.0), 1e12);
  batch.vertices[1] = vertex(1e38, 0, 0);
  batch.vertices[2] = vertex(-1e38, 0, 1e38);
  const double huge = renderer::TessellatedTrianglesEstimate(batch, 0.05);
  EXPECT_GT(huge, 4e6);
}

// -------------------------------------------------------------- expressions

TEST(ExpressionDepth, SixtyFourLevelsAreAllowed) {
  const std::string text64 = std::string(64, '(') + "1" + std::string(64, ')');
  const Result<double> ok = worlds::EvaluateExpression(text64, {});
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(*ok, 1.0);
  const std::string text65 = std::string(65, '(') + "1" + std::string(65, ')');
  EXPECT_FALSE(worlds::EvaluateExpression(text65, {}).ok());
}

// ------------------------------------------------------------ clear errors

TEST(ClearErrors, UnderflowingLiteralSaysSo) {
  EXPECT_EQ(WorldError(kHead + "  - {points: [[0, 0], [4, 0]], height: 1e-400}\n"),
            "test.yaml:4:40: walls[0].height: must be 0 or at least 2.2e-308 in magnitude (the "
            "smallest double), got '1e-400'");
}

TEST(ClearErrors, BareUnknownNameSaysItIsNoParameter) {
  EXPECT_EQ(WorldError(kHead + "  - {points: [[0, 0], [4, 0]], height: zzz}\n"),
            "test.yaml:4:40: walls[0].height: must be a number or a parameter name, got 'zzz' (no "
            "parameter of that name)");
}

std::string ScenarioError(const std::string& extra) {
  const Result<scenarios::Scenario> s = scenarios::LoadScenarioFromString(
      "name: s\nworld: ../worlds/corridor_t.yaml\n" + extra +
          (extra.find("trajectory") == std::string::npos
               ? "trajectory: {waypoints: {segments: [{wait: 1}]}}\n"
               : ""),
      SourcePath("scenarios/test.yaml"));
  std::string message;
  if (!s.ok()) {
    message = s.error().message;
  } else {
    const Status check = s->Check();
    message = check.ok() ? "<ok>" : check.error().message;
  }
  const std::string prefix = SourcePath("scenarios/");
  if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
  return message;
}

TEST(ClearErrors, SeedRangeIsTheRealOne) {
  EXPECT_EQ(ScenarioError("seed: 5000000000\n"),
            "test.yaml:3:7: seed: must be an integer in [0, 1000000000], got 5000000000");
  EXPECT_EQ(ScenarioError("seed: -1\n"),
            "test.yaml:3:7: seed: must be an integer in [0, 1000000000], got -1");
}

TEST(ClearErrors, HugeAngleIsReportedAsGiven) {
  EXPECT_EQ(ScenarioError("trajectory:\n  approach:\n    target: {edge: 0}\n"
                          "    angle_deg: 1e308\n"),
            "test.yaml:6:16: trajectory.approach.angle_deg: must be in [-80, 80], got 1e+308");
}

TEST(ClearErrors, MountHeightIsBlamedOnTheMount) {
  EXPECT_EQ(ScenarioError("mount: {height: 100}\n"),
            "test.yaml:3:17: mount.height: must be in (0, 5], got 100");
}

// ------------------------------------------------- fuzzer regression inputs

TEST(FuzzRegressions, EndlessYamlDocumentsAreOneLocatedError) {
  // yaml-cpp's LoadAll returned empty documents without end on this input.
  const std::string path = SourcePath("fuzz/regressions/world/yaml_loadall_endless_documents.yaml");
  const Result<worlds::World> w = worlds::LoadWorld(path);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().message,
            path + ":5:82: more than one YAML document (a world file holds exactly one)");
}

// nlohmann-json copies and prints values recursively: a tracks.jsonl line
// nested 200 000 deep overflowed the stack (a segmentation fault in
// `score` and in the harness scoring an external method).
TEST(FuzzRegressions, DeeplyNestedJsonIsALocatedError) {
  EXPECT_EQ(JsonNestingDepth("{\"a\": [1, {\"b\": \"[[[{{\\\"\"}], 2]}"), 3);
  EXPECT_EQ(JsonNestingDepth(std::string(1000, '[')), kMaxJsonDepth + 1);
  const int n = 200000;
  const std::string deep = std::string(n, '[') + std::string(n, ']');
  const std::string header = "{\"format\": \"monofrontier-tracks\", \"version\": 1}\n";
  TempDir tmp;
  const std::string path = tmp.File("tracks.jsonl");
  for (const std::string& text :
       {"{\"format\": \"monofrontier-tracks\", \"version\": " + deep + "}\n",
        header + "{\"frame\": 0, \"id\": 1, \"line\": [[1, 2], " + deep + "], \"p\": 0.5}\n",
        header + "{\"track\": 1, \"frames\": [0], \"p_filtered\": [" + deep + "]}\n"}) {
    Write(path, text);
    const auto r = scoring::ReadTracksFile(path, 24);
    ASSERT_FALSE(r.ok());
    const int line = text.rfind(header, 0) == 0 ? 2 : 1;
    EXPECT_EQ(r.error().message,
              path + ":" + std::to_string(line) + ": JSON nested deeper than 64 levels");
  }
  // 64 levels still read (as the field's own error here).
  Write(path, header + "{\"frame\": 0, \"id\": 1, \"line\": [[1, 2], [3, 4]], \"p\": " +
                  std::string(62, '[') + std::string(62, ']') + "}\n");
  const auto ok_depth = scoring::ReadTracksFile(path, 24);
  ASSERT_FALSE(ok_depth.ok());
  EXPECT_EQ(ok_depth.error().message.find("nested deeper"), std::string::npos)
      << ok_depth.error().message;
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(SourcePath("fuzz/regressions/tracks"))) {
    const auto read = scoring::ReadTracksFile(entry.path().string(), 24);
    ASSERT_FALSE(read.ok()) << entry.path();
    EXPECT_NE(read.error().message.find(": JSON nested deeper than 64 levels"), std::string::npos)
        << read.error().message;
    ++files;
  }
  EXPECT_EQ(files, 3);
  // The seeds read.
  for (const auto& entry : std::filesystem::directory_iterator(SourcePath("fuzz/seeds/tracks"))) {
    const auto read = scoring::ReadTracksFile(entry.path().string(), 24);
    EXPECT_TRUE(read.ok()) << entry.path() << ": " << read.error().message;
  }
}

TEST(FuzzRegressions, EveryWorldAndExpressionInputIsAnError) {
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(SourcePath("fuzz/regressions/world"))) {
    EXPECT_FALSE(worlds::LoadWorld(entry.path().string()).ok()) << entry.path();
    ++files;
  }
  for (const auto& entry :
       std::filesystem::directory_iterator(SourcePath("fuzz/regressions/expression"))) {
    const Result<std::string> text = ReadFile(entry.path().string());
    ASSERT_TRUE(text.ok());
    const Result<double> v = worlds::EvaluateExpression(*text, {});
    // 64 levels are allowed; deeper or unclosed nesting is an error.
    EXPECT_EQ(v.ok(), entry.path().filename() == "nested_64.txt") << entry.path();
    ++files;
  }
  EXPECT_GE(files, 9);
}

}  // namespace
}  // namespace monofrontier
