// The `monofrontier` program given hostile input (DESIGN §8.3): every case
// prints "error: <where>: <what>" and exits 1, writes nothing outside --out
// and leaves no report of other results behind.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace monofrontier {
namespace {

namespace fs = std::filesystem;
using ::monofrontier::testing::SourcePath;
using ::monofrontier::testing::TempDir;

using ::monofrontier::testing::RunResult;

using ::monofrontier::testing::RunProgram;

void Write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// A PNG whose header claims 100000 x 100000 pixels.
std::string HugePng() {
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR", 8);
  for (uint32_t v : {100000u, 100000u}) {
    for (int shift = 24; shift >= 0; shift -= 8) png += static_cast<char>((v >> shift) & 0xff);
  }
  png += std::string("\x08\x02\0\0\0\0\0\0\0", 9);
  return png;
}

const std::string kReal = "tests/data/real/tum_fr1_xyz_24/";

TEST(HostileCli, UnknownCommandIsNamed) {
  const RunResult r = RunProgram("rendr worlds/corridor_t.yaml");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: unknown command 'rendr' (did you mean 'render'?)\n");
}

TEST(HostileCli, ImagesGlobInAMissingFolder) {
  const RunResult r = RunProgram("detect --images '/no/such/folder/*.png' --odometry " +
                          SourcePath(kReal + "odometry.txt") + " --calibration " +
                          SourcePath(kReal + "calibration.yaml") + " --out /tmp/mf_never");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: --images /no/such/folder/*.png: no folder /no/such/folder\n");
}

// A dataset frame whose header claims 100000 x 100000 pixels: the located
// error of that frame, before anything is decoded.
TEST(HostileCli, DetectAtAHugeFrameIsALocatedError) {
  TempDir tmp;
  const std::string dir = tmp.File("data");
  fs::create_directories(dir + "/rgb");
  for (const char* f : {"calibration.yaml", "odometry.txt"}) {
    fs::copy_file(SourcePath(kReal + f), dir + "/" + f);
  }
  std::ifstream in(SourcePath(kReal + "rgb.txt"));
  std::ofstream rgb(dir + "/rgb.txt");
  std::string line;
  int frame = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      rgb << line << "\n";
      continue;
    }
    const std::string stamp = line.substr(0, line.find(' '));
    const std::string name = frame == 5 ? "rgb/huge.png" : line.substr(line.find(' ') + 1);
    if (frame != 5) fs::copy_file(SourcePath(kReal + name), dir + "/" + name);
    rgb << stamp << " " << name << "\n";
    ++frame;
  }
  rgb.close();
  Write(dir + "/rgb/huge.png", HugePng());
  const RunResult r = RunProgram("detect --dataset " + dir + " --out " + tmp.File("o"));
  EXPECT_EQ(r.exit_code, 1);
  // After the progress lines of the frames before it.
  const size_t error = r.output.find("error: ");
  ASSERT_NE(error, std::string::npos) << r.output;
  EXPECT_EQ(r.output.substr(error), "error: " + dir +
                                        "/rgb/huge.png: image of 100000 x 100000 pixels is too "
                                        "large (at most 67108864 pixels)\n");
}

TEST(HostileCli, DetectFlagsOutOfRange) {
  TempDir tmp;
  const std::string dataset = " --dataset " + SourcePath(kReal) + " --out " + tmp.File("o");
  RunResult r = RunProgram("detect" + dataset + " --max-frames -5");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: detect: --max-frames must be >= 0 (0 = all), got -5\n");
  r = RunProgram("detect" + dataset + " --fps nan");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output,
            "error: detect: --fps must be a finite number >= 0 (0 = the calibration's), got nan\n");
  EXPECT_FALSE(fs::exists(tmp.File("o")));
}

TEST(HostileCli, NegativeOracleFrameAndSeed) {
  TempDir tmp;
  RunResult r = RunProgram("oracle " + SourcePath("scenarios/corridor_30deg_2m.yaml") +
                    " --frame -5 --out " + tmp.File("o.png"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: oracle: --frame must be >= 0, got -5\n");
  // -1 is no alias of the last frame (that is the flag left out).
  r = RunProgram("oracle " + SourcePath("scenarios/corridor_30deg_2m.yaml") + " --frame -1 --out " +
                 tmp.File("o.png"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: oracle: --frame must be >= 0, got -1\n");
  EXPECT_FALSE(fs::exists(tmp.File("o.png")));
  r = RunProgram("render " + SourcePath("worlds/corridor_t.yaml") + " --seed -1 --out " + tmp.File("r"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: render: --seed: must be a whole number >= 0, got -1\n");
  EXPECT_FALSE(fs::exists(tmp.File("r")));
}

// detect --images: the calibration given by flag is read as strictly as a
// dataset's (no fx, a duplicated fx, an unknown key).
TEST(HostileCli, DetectWithABadCalibrationFlag) {
  TempDir tmp;
  const std::string cal = tmp.File("calibration.yaml");
  const std::string args = "detect --images '" + SourcePath(kReal + "rgb/*.jpg") + "' --odometry " +
                           SourcePath(kReal + "odometry.txt") + " --calibration " + cal +
                           " --out " + tmp.File("o");
  Write(cal, "camera:\n  width: 640\n  height: 480\n  fy: 500\n  cx: 320\n  cy: 240\n");
  RunResult r = RunProgram(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: " + cal + ":2:3: camera.fx: missing (required)\n");
  Write(cal, "camera:\n  width: 640\n  height: 480\n  fx: 500\n  fx: 501\n  fy: 500\n  cx: 320\n"
             "  cy: 240\n");
  r = RunProgram(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: " + cal + ":5:3: camera.fx: duplicate key (first at line 4)\n");
  Write(cal, "camera:\n  width: 640\n  height: 480\n  fx: 500\n  fy: 500\n  cx: 320\n  cy: 240\n"
             "  fz: 3\n");
  r = RunProgram(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: " + cal + ":8:3: camera.fz: unknown key (did you mean 'fx'?)\n");
  EXPECT_FALSE(fs::exists(tmp.File("o")));
}

TEST(HostileCli, DatasetNeverWritesOutsideOut) {
  TempDir tmp;
  fs::create_directories(tmp.File("a/b"));
  const std::string scenario = tmp.File("a/b/escape.yaml");
  Write(scenario, "name: ../../escape\nworld: " + SourcePath("worlds/corridor_t.yaml") +
                      "\ntrajectory: {waypoints: {segments: [{wait: 1}]}}\n");
  const RunResult r = RunProgram("dataset " + scenario + " --out " + tmp.File("a/b/out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: " + scenario +
                          ":1:7: name: must be a non-empty name of letters, digits, '.', '_' or "
                          "'-' (not '.' or '..'), got '../../escape'\n");
  EXPECT_FALSE(fs::exists(tmp.File("escape")));
  EXPECT_FALSE(fs::exists(tmp.File("a/escape")));
}

// `suite` given a plain scenario named ../../escape (a one-run suite).
TEST(HostileCli, SuiteNeverWritesOutsideOut) {
  TempDir tmp;
  fs::create_directories(tmp.File("a/b"));
  const std::string scenario = tmp.File("a/b/escape.yaml");
  Write(scenario, "name: ../../escape\nworld: " + SourcePath("worlds/corridor_t.yaml") +
                      "\ntrajectory: {waypoints: {segments: [{wait: 1}]}}\n");
  const RunResult r =
      RunProgram("suite " + scenario + " --out " + tmp.File("a/b/out") + " --quiet --no-reports");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: " + scenario +
                          ":1:7: name: must be a non-empty name of letters, digits, '.', '_' or "
                          "'-' (not '.' or '..'), got '../../escape'\n");
  EXPECT_FALSE(fs::exists(tmp.File("escape")));
  EXPECT_FALSE(fs::exists(tmp.File("a/escape")));
  EXPECT_FALSE(fs::exists(tmp.File("a/b/out/runs")));
}

// An exception that escapes a command, from each kind of third-party call
// (the MONOFRONTIER_TEST_THROW hook makes the library really throw), is
// "error: <command>: <what>" and status 1 at the command boundary, never an
// abort.
TEST(HostileCli, NoExceptionEscapesTheCommandBoundary) {
  TempDir tmp;
  const std::string args = "oracle " + SourcePath("scenarios/corridor_30deg_2m.yaml") +
                           " --frame 3 --out " + tmp.File("o.png");
  const auto run = [&](const char* kind) {
    ::setenv("MONOFRONTIER_TEST_THROW", kind, 1);
    const RunResult r = RunProgram(args);
    ::unsetenv("MONOFRONTIER_TEST_THROW");
    EXPECT_EQ(r.exit_code, 1) << kind << ": " << r.output;
    return r.output;
  };
  EXPECT_EQ(run("opencv"),
            "error: oracle: OpenCV: could not find encoder for the specified extension\n");
  EXPECT_EQ(run("yaml"),
            "error: oracle: yaml-cpp: error at line 1, column 1: end of sequence flow not found\n");
  EXPECT_EQ(run("json"),
            "error: oracle: [json.exception.parse_error.101] parse error at line 1, column 7: "
            "syntax error while parsing value - unexpected end of input; expected '[', '{', or "
            "a literal\n");
  EXPECT_EQ(run("bad_alloc"), "error: oracle: out of memory\n");
  EXPECT_EQ(run("other"), "error: oracle: unknown exception\n");
  EXPECT_EQ(run("nonsense"), "error: oracle: MONOFRONTIER_TEST_THROW: unknown kind 'nonsense'\n");
  EXPECT_FALSE(fs::exists(tmp.File("o.png")));
  // Unset, the same command draws its frame.
  const RunResult r = RunProgram(args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(tmp.File("o.png")));
}

// A world whose only material is an image with a 100000 x 100000 header.
std::string HugeImageWorld(const TempDir& tmp) {
  Write(tmp.File("huge.png"), HugePng());
  const std::string world = tmp.File("huge_world.yaml");
  Write(world,
        "name: hostile\n"
        "materials:\n"
        "  poster: {kind: image, image: huge.png}\n"
        "walls:\n"
        "  - name: box\n"
        "    points: [[0, 0], [4, 0], [4, 3], [0, 3]]\n"
        "    closed: true\n"
        "    material: poster\n"
        "start: {x: 1, y: 1}\n");
  return world;
}

TEST(HostileCli, RenderOfAHugeImageMaterialIsALocatedError) {
  TempDir tmp;
  const std::string world = HugeImageWorld(tmp);
  const RunResult r = RunProgram("render " + world + " --out " + tmp.File("r"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: " + world + ":3:32: materials.poster.image: " + tmp.File("huge.png") +
                          ": image of 100000 x 100000 pixels is too large (at most 67108864 "
                          "pixels)\n");
}

// `run` of one scenario and `suite` of a suite into a folder a finished
// suite left: both fail at their first render (the image material), as an
// interrupted run would stop, and nothing old survives.
TEST(HostileCli, ARunIntoAnOldFolderLeavesNoStaleReport) {
  TempDir tmp;
  const std::string world = HugeImageWorld(tmp);
  const std::string scenario = tmp.File("s.yaml");
  Write(scenario, "name: fresh\nworld: " + world +
                      "\ntrajectory:\n  waypoints:\n    start: {x: 1, y: 1}\n"
                      "    segments: [{straight: 0.5}]\n");
  const std::string suite = tmp.File("suite.yaml");
  Write(suite, "name: fresh\nbase: s.yaml\nmatrix:\n  seeds: [1, 2]\n");
  for (const std::string& command : {"run " + scenario, "suite " + suite}) {
    const std::string out = tmp.File("out");
    fs::create_directories(out + "/runs/old_suite/old_run");
    fs::create_directories(out + "/runs/fresh/s1");  // an old run of the same name
    for (const char* f : {"results.json", "table.md", "report.html"}) Write(out + "/" + f, "old");
    Write(out + "/runs/old_suite/old_run/overlay_0000.png", "old");
    Write(out + "/runs/fresh/s1/overlay_0000.png", "old");
    const RunResult r = RunProgram(command + " --out " + out + " --quiet --no-reports");
    EXPECT_EQ(r.exit_code, 1) << command << ": " << r.output;
    EXPECT_NE(r.output.find(": materials.poster.image: " + tmp.File("huge.png") +
                            ": image of 100000 x 100000 pixels is too large (at most 67108864 "
                            "pixels)"),
              std::string::npos)
        << command << ": " << r.output;
    for (const char* f :
         {"results.json", "table.md", "report.html", "runs/old_suite", "runs/fresh/s1"}) {
      EXPECT_FALSE(fs::exists(out + "/" + f)) << command << ": " << f;
    }
    fs::remove_all(out);
  }
}

// Load-time errors of files a world names (a prop mesh, a texture image),
// and a plan image too large, from the program: the mesh's error carries the
// file:line:column of its `mesh:` field, the plan's names the world and the
// flag to change.
TEST(HostileCli, LoadTimeErrorsAreLocated) {
  TempDir tmp;
  Write(tmp.File("far.obj"), "v 0 0 0\nv 1e30 0 0\nv 0 -1e30 1\nf 1 2 3\n");
  Write(tmp.File("huge.ply"),
        "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
        "property float x\nproperty float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n");
  for (const std::string mesh : {"far.obj", "huge.ply"}) {
    const std::string world = tmp.File("w.yaml");
    Write(world, "name: t\nstart: {x: 1, y: 1}\nwalls:\n"
                 "  - {points: [[0, 0], [4, 0], [4, 3], [0, 3]], closed: true}\n"
                 "props:\n  - {mesh: " + mesh + ", position: [2, 1.5, 0]}\n");
    const RunResult r = RunProgram("render " + world + " --out " + tmp.File("r"));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    const std::string what =
        mesh == "far.obj" ? ": vertex 1 lies 1e+30 m from the prop origin after scale (at most 100 m)"
                          : ": 2000000000 vertices in the PLY header, more than the limit of 1000000";
    EXPECT_EQ(r.output, "error: " + world + ":6:12: props[0].mesh: " + tmp.File(mesh) + what + "\n");
  }
  const RunResult plan = RunProgram("render " + SourcePath("worlds/corridor_t.yaml") +
                                    " --topdown --pixels-per-metre 10000 --out " + tmp.File("p.png"));
  EXPECT_EQ(plan.exit_code, 1);
  EXPECT_EQ(plan.output, "error: " + SourcePath("worlds/corridor_t.yaml") +
                             ": plan image: 121780 x 81580 pixels is too large (at most 16384 per "
                             "side): lower --pixels-per-metre\n");
  EXPECT_FALSE(fs::exists(tmp.File("p.png")));
  for (const std::string bad : {"0", "-3", "inf", "nan"}) {
    const RunResult r = RunProgram("render " + SourcePath("worlds/corridor_t.yaml") +
                                   " --topdown --pixels-per-metre " + bad + " --out " +
                                   tmp.File("p.png"));
    EXPECT_EQ(r.exit_code, 1) << bad;
    EXPECT_EQ(r.output, "error: render: --pixels-per-metre must be a finite number > 0, got " +
                            bad + "\n");
  }
  EXPECT_FALSE(fs::exists(tmp.File("p.png")));
}

}  // namespace
}  // namespace monofrontier
