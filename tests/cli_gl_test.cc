// The `monofrontier` program as a user runs it: outputs, formats, errors.
// Driver: Mesa 22.3 llvmpipe through OSMesa, Debian 12.

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "core/files.h"
#include "tests/test_util.h"
#include "tools/commands.h"

namespace monofrontier {
namespace {

namespace fs = std::filesystem;

using ::monofrontier::testing::RunProgram;
using ::monofrontier::testing::RunResult;

TEST(CliRender, WritesTheFiveOutputsInTumFormats) {
  testing::TempDir tmp;
  const RunResult r = RunProgram("render " + testing::SourcePath("worlds/corridor_t.yaml") +
                          " --pose 1,1,0 --out " + tmp.File("out"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat rgb = cv::imread(tmp.File("out/rgb.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat depth = cv::imread(tmp.File("out/depth.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat cls = cv::imread(tmp.File("out/class.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat inst = cv::imread(tmp.File("out/instance.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  ASSERT_EQ(depth.type(), CV_16UC1);
  ASSERT_EQ(cls.type(), CV_8UC1);
  ASSERT_EQ(inst.type(), CV_16UC1);
  EXPECT_EQ(rgb.size(), cv::Size(640, 480));
  // TUM depth: metres x 5000. Bottom row floor at 0.30 * 525 / 239.5 m.
  EXPECT_NEAR(depth.at<uint16_t>(479, 320) / 5000.0, 0.30 * 525.0 / 239.5, 2e-4);
  EXPECT_EQ(cls.at<uint8_t>(479, 320), 1);  // floor
  const YAML::Node camera = YAML::LoadFile(tmp.File("out/camera.yaml"));
  EXPECT_EQ(camera["intrinsics"]["width"].as<int>(), 640);
  EXPECT_DOUBLE_EQ(camera["intrinsics"]["fx"].as<double>(), 525.0);
  EXPECT_DOUBLE_EQ(camera["base_pose"]["x"].as<double>(), 1.0);
  // Camera optical centre 0.30 m above the floor at the robot's position.
  EXPECT_NEAR(camera["world_from_camera"]["translation"][2].as<double>(), 0.30, 1e-12);
  const YAML::Node instances = YAML::LoadFile(tmp.File("out/instances.yaml"));
  ASSERT_TRUE(instances.IsSequence());
  EXPECT_EQ(instances[0]["id"].as<int>(), 1);
  // No temporary files are left behind by the atomic writes.
  for (const auto& entry : fs::directory_iterator(tmp.File("out"))) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

TEST(CliRender, TopdownWritesThePlan) {
  testing::TempDir tmp;
  const RunResult r = RunProgram("render " + testing::SourcePath("worlds/office.yaml") +
                          " --topdown --out " + tmp.File("plan.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "wrote " + tmp.File("plan.png") + "\n");
  const cv::Mat plan = cv::imread(tmp.File("plan.png"));
  EXPECT_GT(plan.cols, 200);
}

TEST(CliRender, MissingWorldFileIsAClearError) {
  const RunResult r = RunProgram("render /nonexistent/world.yaml");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: cannot read /nonexistent/world.yaml: No such file or directory\n");
}

TEST(CliRender, BadPoseIsAClearError) {
  const RunResult r =
      RunProgram("render " + testing::SourcePath("worlds/desk.yaml") + " --pose 1,2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: --pose: expected X,Y,YAW_DEG (metres, metres, degrees), got '1,2'\n");
  const RunResult nan = RunProgram("render " + testing::SourcePath("worlds/desk.yaml") + " --pose 1,a,0");
  EXPECT_EQ(nan.output, "error: --pose Y: expected a number, got 'a'\n");
}

TEST(CliRender, UnknownBackendIsRejectedByTheParser) {
  const RunResult r = RunProgram("render " + testing::SourcePath("worlds/desk.yaml") + " --gl glx");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: render: --gl: glx not in {osmesa,egl}\n");
}

// Flag errors found by the parser are errors as every other (DESIGN §8.3):
// "error: <command>: <what>", status 1; --help and --version still succeed.
TEST(CliFlags, ParseErrorsNameTheCommandAndExitWithStatus1) {
  const std::string world = testing::SourcePath("worlds/desk.yaml");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"detect --max-frames abc", "detect: Could not convert: --max-frames = abc"},
      {"detect --dataset x --bogus", "detect: The following argument was not expected: --bogus"},
      {"render " + world + " extra", "render: The following argument was not expected: extra"},
      {"score --tracks t.jsonl", "score: --dataset is required"},
      {"score --dataset", "score: --dataset: 1 required TEXT missing"},
      {"suite x.yaml --labels 3", "suite: --labels: 3 not in {1,2}"},
      {"bench soak", "bench soak: dataset is required"},
      {"bench", "bench: A subcommand is required"},
      {"", "monofrontier: A subcommand is required"},
      {"--bogus", "monofrontier: A subcommand is required"},
  };
  for (const auto& [args, what] : cases) {
    const RunResult r = RunProgram(args);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(r.output, "error: " + what + "\n") << args;
  }
  const RunResult help = RunProgram("render --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--pixels-per-metre"), std::string::npos) << help.output;
  const RunResult version = RunProgram("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.output, std::string(MONOFRONTIER_VERSION) + "\n");
}

// NAME=VALUE flags: one form and message for --set, --method-model and
// --external, checked before anything runs.
TEST(CliFlags, NameValueFlagsNeedBothSides) {
  const std::string world = testing::SourcePath("worlds/desk.yaml");
  const std::string suite = testing::SourcePath("scenarios/ci.yaml");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"render " + world + " --set a=", "--set: expected NAME=VALUE, got \"a=\""},
      {"render " + world + " --set =1", "--set: expected NAME=VALUE, got \"=1\""},
      {"suite " + suite + " --method-model crf", "--method-model: expected NAME=FILE, got \"crf\""},
      {"suite " + suite + " --method-model crf=", "--method-model: expected NAME=FILE, got \"crf=\""},
      {"suite " + suite + " --method-model crf=a.yaml --method-model crf=b.yaml",
       "--method-model: \"crf\" is given twice"},
      {"suite " + suite + " --external mine", "--external: expected NAME=COMMAND, got \"mine\""},
  };
  for (const auto& [args, what] : cases) {
    const RunResult r = RunProgram(args);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(r.output, "error: " + what + "\n") << args;
  }
}

TEST(CliBench, LastLineIsFramesPerSecond) {
  const RunResult r =
      RunProgram("bench render " + testing::SourcePath("worlds/corridor_t.yaml") + " --frames 5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t last = r.output.rfind("frames_per_s=");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(r.output.back(), '\n');
  EXPECT_GT(std::stod(r.output.substr(last + 13)), 0.0);
  EXPECT_EQ(r.output.find('\n', last), r.output.size() - 1);
}

TEST(CliBench, ZeroFramesIsAnError) {
  const RunResult r =
      RunProgram("bench render " + testing::SourcePath("worlds/corridor_t.yaml") + " --frames 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "error: bench render: --frames must be >= 1, got 0\n");
}

TEST(CliExport, WritesGlbAndRejectsUnknownExtension) {
  testing::TempDir tmp;
  const RunResult ok = RunProgram("export " + testing::SourcePath("worlds/door_open.yaml") +
                           " --out " + tmp.File("door.glb"));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_GT(fs::file_size(tmp.File("door.glb")), 1000u);
  const RunResult bad = RunProgram("export " + testing::SourcePath("worlds/door_open.yaml") +
                            " --out " + tmp.File("door.stl"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_FALSE(fs::exists(tmp.File("door.stl")));
}

TEST(CliExport, EmbedsTexturesUnlessAskedNot) {
  testing::TempDir tmp;
  const std::string world = testing::SourcePath("worlds/realistic/corridor_t.yaml");
  ASSERT_EQ(RunProgram("export " + world + " --out " + tmp.File("a.glb")).exit_code, 0);
  ASSERT_EQ(RunProgram("export " + world + " --no-textures --out " + tmp.File("b.glb")).exit_code, 0);
  std::ifstream a(tmp.File("a.glb"), std::ios::binary), b(tmp.File("b.glb"), std::ios::binary);
  const std::string with((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string without((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_NE(with.find("\"image/png\""), std::string::npos);
  EXPECT_EQ(without.find("\"image/png\""), std::string::npos);
  EXPECT_GT(with.size(), without.size() + 8 * 1000);  // eight materials' PNGs
  const RunResult bad = RunProgram("export " + world + " --texture-size 0 --out " + tmp.File("c.glb"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.output, "error: export: --texture-size must be in [1, 4096], got 0\n");
}

TEST(CliBenchRealism, RejectsABadSizeAndListsPoses) {
  const std::string world = testing::SourcePath("worlds/realistic/corridor_t.yaml");
  const RunResult bad = RunProgram("bench realism " + world + " --size 170x120");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.output,
            "error: bench realism: --size 170x120: both sides must be multiples of the 4-pixel "
            "blocks of the luminance error (width / 40)\n");
  const RunResult syntax = RunProgram("bench realism " + world + " --size 160");
  EXPECT_EQ(syntax.exit_code, 1);
  EXPECT_EQ(syntax.output, "error: bench realism: --size: expected WxH, e.g. 320x240, got '160'\n");
  const RunResult poses = RunProgram("bench realism " + world + " --list-poses");
  EXPECT_EQ(poses.exit_code, 0);
  EXPECT_EQ(poses.output, "start\neast_end\njunction\n");
}

TEST(CliSet, ParameterOverrideChangesTheRender) {
  testing::TempDir tmp;
  const std::string world = testing::SourcePath("worlds/door_open.yaml");
  ASSERT_EQ(RunProgram("render " + world + " --out " + tmp.File("a")).exit_code, 0);
  const RunResult r = RunProgram("render " + world + " --set corridor_width=2.3 --out " + tmp.File("b"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat a = cv::imread(tmp.File("a/class.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread(tmp.File("b/class.png"), cv::IMREAD_UNCHANGED);
  EXPECT_GT(cv::countNonZero(a != b), 100);
  const RunResult bad = RunProgram("render " + world + " --set corridor_width");
  EXPECT_EQ(bad.output, "error: --set: expected NAME=VALUE, got \"corridor_width\"\n");
}

TEST(CliInfo, ListsBothBackends) {
  const RunResult r = RunProgram("info");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("gl osmesa: vendor="), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gl egl: vendor="), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("llvmpipe"), std::string::npos);
  EXPECT_NE(r.output.find("assimp 5.2"), std::string::npos);
}

}  // namespace
}  // namespace monofrontier

namespace monofrontier {
namespace {

TEST(CliRenderCamera, DistortionAndMountFlagsReachTheRender) {
  testing::TempDir tmp;
  const std::string world = testing::SourcePath("worlds/corridor_l.yaml");
  const RunResult r = RunProgram("render " + world + " --distortion -0.3,0.1,0.001,0,0 " +
                                 "--camera-height 0.5 --pitch-deg 10 --out " + tmp.File("d"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node camera = YAML::LoadFile(tmp.File("d/camera.yaml"));
  EXPECT_DOUBLE_EQ(camera["distortion"][0].as<double>(), -0.3);
  EXPECT_DOUBLE_EQ(camera["distortion"][2].as<double>(), 0.001);
  EXPECT_DOUBLE_EQ(camera["mount"]["height"].as<double>(), 0.5);
  EXPECT_NEAR(camera["mount"]["pitch_deg"].as<double>(), 10.0, 1e-9);
  EXPECT_NEAR(camera["world_from_camera"]["translation"][2].as<double>(), 0.5, 1e-12);
  const cv::Mat rgb = cv::imread(tmp.File("d/rgb.png"));
  EXPECT_EQ(rgb.size(), cv::Size(640, 480));
}

TEST(CliRenderCamera, IntrinsicsFlagChangesImageSize) {
  testing::TempDir tmp;
  const std::string world = testing::SourcePath("worlds/corridor_l.yaml");
  const RunResult r = RunProgram("render " + world + " --intrinsics 262.5,262.5,159.5,119.5,320,240 --out " +
                                 tmp.File("small"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat depth = cv::imread(tmp.File("small/depth.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(depth.size(), cv::Size(320, 240));
  // Half the focal length, half the rows: the bottom-row floor depth is
  // 0.30 * fy / (v - cy) = 0.30 * 262.5 / 119.5 m.
  EXPECT_NEAR(depth.at<uint16_t>(239, 160) / 5000.0, 0.30 * 262.5 / 119.5, 2e-4);
}

TEST(CliRenderCamera, MalformedCameraFlagsAreClearErrors) {
  const std::string world = testing::SourcePath("worlds/corridor_l.yaml");
  EXPECT_EQ(RunProgram("render " + world + " --distortion 1,2").output,
            "error: --distortion: expected K1,K2,P1,P2,K3 (OpenCV order), got '1,2'\n");
  EXPECT_EQ(RunProgram("render " + world + " --intrinsics 525,525,319.5,239.5,640.5,480").output,
            "error: --intrinsics: WIDTH and HEIGHT must be whole pixels, got "
            "'525,525,319.5,239.5,640.5,480'\n");
  EXPECT_EQ(RunProgram("render " + world + " --intrinsics -1,525,319.5,239.5,640,480").output,
            "error: camera focal length: fx and fy must be > 0, got -1, 525\n");
  EXPECT_EQ(RunProgram("render " + world + " --camera-height 0").output,
            "error: mount.height: must be > 0 metres, got 0\n");
}

TEST(CliRenderSensor, KinectFramesAreDeterministicAndDifferFromIdeal) {
  testing::TempDir tmp;
  const std::string world = testing::SourcePath("worlds/corridor_l.yaml");
  const RunResult ideal = RunProgram("render " + world + " --out " + tmp.File("ideal"));
  ASSERT_EQ(ideal.exit_code, 0) << ideal.output;
  for (const char* dir : {"k1", "k2"}) {
    const RunResult r = RunProgram("render " + world + " --sensor kinect_v1 --sensor-frames 3 " +
                                   "--seed 4 --out " + tmp.File(dir));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.rfind("sensor kinect_v1: 3 frames, exposure gain ", 0), 0u) << r.output;
  }
  const cv::Mat a = cv::imread(tmp.File("k1/rgb.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread(tmp.File("k2/rgb.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat plain = cv::imread(tmp.File("ideal/rgb.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(a.size(), plain.size());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, plain, cv::NORM_L1) / a.total(), 1.0);
  // Ground truth is untouched.
  const cv::Mat depth_k = cv::imread(tmp.File("k1/depth.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat depth_i = cv::imread(tmp.File("ideal/depth.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::norm(depth_k, depth_i, cv::NORM_INF), 0.0);
  // An explicit ideal is the plain render.
  const RunResult explicit_ideal =
      RunProgram("render " + world + " --sensor ideal --out " + tmp.File("ideal2"));
  ASSERT_EQ(explicit_ideal.exit_code, 0) << explicit_ideal.output;
  EXPECT_EQ(cv::norm(cv::imread(tmp.File("ideal2/rgb.png"), cv::IMREAD_UNCHANGED), plain,
                     cv::NORM_INF),
            0.0);
}

TEST(CliRenderSensor, BadSensorFlagsAreClearErrors) {
  const std::string world = testing::SourcePath("worlds/corridor_l.yaml");
  EXPECT_EQ(RunProgram("render " + world + " --sensor kinnect").output,
            "error: render: --sensor: unknown sensor profile 'kinnect' (known: ideal, kinect_v1, "
            "kinect_v1_motion_blur, low_light; did you mean 'kinect_v1'?)\n");
  EXPECT_EQ(RunProgram("render " + world + " --sensor kinect_v1 --sensor-frames 0").output,
            "error: render: --sensor-frames must be >= 1, got 0\n");
}

}  // namespace
}  // namespace monofrontier

namespace monofrontier {
namespace {

TEST(CliOracle, DrawsAFrameAndRejectsAFramePastTheEnd) {
  testing::TempDir tmp;
  const std::string scenario = testing::SourcePath("scenarios/corridor_30deg_2m.yaml");
  const RunResult r = RunProgram("oracle " + scenario + " --frame 40 --out " + tmp.File("o.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("oracle: frame 40 of "), std::string::npos) << r.output;
  EXPECT_GT(cv::imread(tmp.File("o.png")).cols, 300);
  const RunResult bad = RunProgram("oracle " + scenario + " --frame 100000 --out " + tmp.File("p.png"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("error: oracle: --frame 100000 is past the last frame ("),
            std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(tmp.File("p.png")));
}

TEST(CliDataset, PlainProgressLinesWhenNotATerminal) {
  testing::TempDir tmp;
  const RunResult r = RunProgram("dataset " + testing::SourcePath("scenarios/corridor_30deg_2m.yaml") +
                                 " --max-frames 3 --out " + tmp.File("d"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // stderr is a pipe here: no carriage returns, one final plain line.
  EXPECT_EQ(r.output.find('\r'), std::string::npos);
  EXPECT_NE(r.output.find("dataset: 1/1 done"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frames_per_s="), std::string::npos);
  EXPECT_TRUE(fs::exists(tmp.File("d/corridor_30deg_2m/scenario.yaml")));
}

// `suite --bounds`: exit status 3 with what, where and by how much; 0 when
// the bounds hold; 1 (before any run) for a bad bounds file; `merge --bounds`
// checks the pooled bounds too. JUnit written beside.
TEST(CliSuiteBounds, ExitStatusThreeZeroAndOne) {
  testing::TempDir tmp;
  const std::string suite = "suite " + testing::SourcePath("scenarios/ci.yaml") +
                            " --runs ci/door_a0_d2_s2000 --max-frames 8 --overlays 0 --quiet "
                            "--no-reports";
  ASSERT_TRUE(WriteFileAtomic(tmp.File("tight.yaml"),
                              "methods:\n  crf:\n    every_cell: {min_line_recall: 1}\n").ok());
  ASSERT_TRUE(WriteFileAtomic(tmp.File("loose.yaml"),
                              "methods:\n  crf:\n    pooled: {max_fp_rate: 1}\n"
                              "    every_cell: {max_fp_rate: 1, max_fn_rate: 1}\n").ok());
  ASSERT_TRUE(WriteFileAtomic(tmp.File("bad.yaml"), "methods:\n  crf: {pooled: {max_fn_rate: 2}}\n").ok());
  RunResult r = RunProgram(suite + " --out " + tmp.File("a") + " --bounds " + tmp.File("tight.yaml") +
                           " --junit " + tmp.File("a/junit.xml"));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("bound violated: crf, cell door 0° 2 m: line recall "), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("bounds: 0 of 1 held (" + tmp.File("tight.yaml") +
                          "; pooled bounds not checked on a part of the suite)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(ReadFile(tmp.File("a/junit.xml"))->find("<failure message=\"crf, cell door 0° 2 m: line recall"),
            std::string::npos);

  r = RunProgram(suite + " --out " + tmp.File("b") + " --bounds " + tmp.File("loose.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("bounds: 2 of 2 held"), std::string::npos) << r.output;
  r = RunProgram("merge " + tmp.File("b") + " --out " + tmp.File("m") + " --no-reports --bounds " +
                 tmp.File("loose.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("bounds: 3 of 3 held"), std::string::npos) << r.output;

  r = RunProgram(suite + " --out " + tmp.File("c") + " --bounds " + tmp.File("bad.yaml"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output, "error: " + tmp.File("bad.yaml") +
                          ":2:31: methods.crf.pooled.max_fn_rate: must be a fraction K/N or a "
                          "number in [0, 1], got '2'\n");
  EXPECT_FALSE(fs::exists(tmp.File("c")));
}

}  // namespace
}  // namespace monofrontier
