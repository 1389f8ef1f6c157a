// `monofrontier detect` and `bench detect` on a freshly rendered dataset
// (real renderer, real detector). Driver: Mesa 22.3 llvmpipe, Debian 12.

#include "tools/detect_command.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/files.h"
#include "detector/crf_model.h"
#include "detector/overlay.h"
#include "tests/test_util.h"
#include "tools/dataset_command.h"
#include "training/sequences_file.h"
#include "training/training.h"

namespace monofrontier::tools {
namespace {

namespace fs = std::filesystem;

// One shared 20-frame dataset and an untrained model file for all tests.
class DetectGlTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Per process: ctest runs each test of this suite in its own process,
    // in parallel.
    root_ = (fs::temp_directory_path() /
             ("monofrontier_detect_gl_test_" + std::to_string(::getpid())))
                .string();
    fs::remove_all(root_);
    ASSERT_TRUE(RenderExample(root_ + "/data", 20).ok());
    ASSERT_TRUE(detector::SaveCrfModel(detector::DefaultUntrainedModel(), root_ + "/model.yaml").ok());
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  // The worked example's first `frames` frames, rendered into `out`.
  static Status RenderExample(const std::string& out, int frames) {
    DatasetCommandOptions d;
    d.input = testing::SourcePath("scenarios/corridor_30deg_2m.yaml");
    d.out = out;
    d.max_frames = frames;
    std::ostringstream log;
    auto result = RunDataset(d, log);
    if (!result.ok()) return result.error();
    return Status::Ok();
  }

  static std::string Run() { return root_ + "/data/corridor_30deg_2m"; }
  // A private copy of the run to break.
  std::string CopyRun(const std::string& name) {
    const std::string dst = root_ + "/" + name;
    fs::remove_all(dst);
    fs::copy(Run(), dst, fs::copy_options::recursive);
    return dst;
  }
  DetectCommandOptions Options(const std::string& dataset, const std::string& out) {
    DetectCommandOptions o;
    o.dataset = dataset;
    o.model = root_ + "/model.yaml";
    o.out = out;
    return o;
  }
  static std::string root_;
};
std::string DetectGlTest::root_;

TEST_F(DetectGlTest, WritesTracksOverlaysAndVideo) {
  const std::string out = root_ + "/out";
  std::ostringstream log;
  auto summary = RunDetect(Options(Run(), out), log);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->frames, 20);
  EXPECT_GT(summary->ms_per_frame_median, 0.0);
  std::ifstream in(out + "/tracks.jsonl");
  std::string line;
  int per_frame = 0, ended = 0, headers = 0;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("format")) {  // the header line, first
      EXPECT_EQ(per_frame + ended, 0);
      EXPECT_EQ(j, nlohmann::json({{"format", "monofrontier-tracks"}, {"version", 1}}));
      ++headers;
      continue;
    }
    if (j.contains("track")) {
      ++ended;
      EXPECT_EQ(j["p_smoothed"].size(), j["frames"].size());
    } else {
      ++per_frame;
      EXPECT_GE(j["p"].get<double>(), 0.0);
      EXPECT_LE(j["p"].get<double>(), 1.0);
      EXPECT_EQ(j["line"].size(), 2u);
      EXPECT_TRUE(j["label"] == "frontier" || j["label"] == "non_frontier");
    }
  }
  EXPECT_EQ(headers, 1);
  EXPECT_GT(per_frame, 0);
  EXPECT_EQ(ended, summary->tracks);
  int overlays = 0;
  for (const auto& e : fs::directory_iterator(out + "/overlay")) overlays += e.is_regular_file();
  EXPECT_EQ(overlays, 20);
  EXPECT_GT(fs::file_size(out + "/overlay.avi"), 1000u);
  EXPECT_FALSE(fs::exists(out + "/overlay.tmp.avi"));
}

// --base-triangulation (DESIGN §2.2) on 60 frames (2 s) of the worked
// example, kinect_v1 frames of the realistic corridor: the branch corner's
// line stops where the far floor begins, ~57 px above its base. With the
// option the same tracks, lines and tops come out; lower ends only ever
// move down their own line, never in a track's first 8 frames (no view 8
// frames back yet), and the corner's ends come within ~12 px of its base.
TEST_F(DetectGlTest, BaseTriangulationMovesTheCornersLowerEndsToItsBase) {
  ASSERT_TRUE(RenderExample(root_ + "/data60", 60).ok());
  const std::string run = root_ + "/data60/corridor_30deg_2m";
  std::ostringstream log;
  struct Line {
    double bu, bv, tu, tv;
  };
  auto read = [](const std::string& path) {
    std::map<std::pair<int, int>, Line> lines;  // (frame, id)
    std::ifstream in(path);
    std::string text;
    while (std::getline(in, text)) {
      const nlohmann::json j = nlohmann::json::parse(text);
      if (!j.contains("line") || !j.contains("id")) continue;
      const auto& l = j["line"];  // [bottom, top]
      lines[{j["frame"].get<int>(), j["id"].get<int>()}] = {
          l[0][0].get<double>(), l[0][1].get<double>(), l[1][0].get<double>(), l[1][1].get<double>()};
    }
    return lines;
  };
  // Per frame, the frontier edges' base (u, v), v clipped to the last row.
  std::vector<std::vector<std::pair<double, double>>> bases;
  {
    std::ifstream in(run + "/edges.jsonl");
    std::string text;
    while (std::getline(in, text)) {
      bases.emplace_back();
      const nlohmann::json frame = nlohmann::json::parse(text);
      for (const auto& e : frame["edges"]) {
        if (e["label"] != "frontier") continue;
        bases.back().emplace_back(e["image"][0][0].get<double>(),
                                  std::min(e["image"][0][1].get<double>(), 479.5));
      }
    }
  }
  ASSERT_EQ(bases.size(), 60u);
  // Median signed error of the lower ends within 4 px of a frontier base.
  auto median_error = [&](const std::map<std::pair<int, int>, Line>& lines, size_t* n) {
    std::vector<double> e;
    for (const auto& [key, l] : lines) {
      for (const auto& [u, v] : bases.at(key.first)) {
        if (std::abs(u - l.bu) < 4) e.push_back(l.bv - v);
      }
    }
    *n = e.size();
    if (e.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  };
  DetectCommandOptions plain = Options(run, root_ + "/bt_off"), on = Options(run, root_ + "/bt_on");
  plain.overlays = on.overlays = false;
  on.base_triangulation = true;
  ASSERT_TRUE(RunDetect(plain, log).ok());
  ASSERT_TRUE(RunDetect(on, log).ok());
  const auto a = read(plain.out + "/tracks.jsonl"), b = read(on.out + "/tracks.jsonl");
  ASSERT_EQ(a.size(), b.size());
  std::map<int, int> first_frame;
  for (const auto& [key, line] : a) {
    if (!first_frame.count(key.second)) first_frame[key.second] = key.first;
  }
  int moved = 0;
  for (const auto& [key, la] : a) {
    ASSERT_TRUE(b.count(key)) << key.first << " " << key.second;
    const Line& lb = b.at(key);
    EXPECT_EQ(lb.tu, la.tu);
    EXPECT_EQ(lb.tv, la.tv);
    if (lb.bv == la.bv && lb.bu == la.bu) continue;
    ++moved;
    EXPECT_GE(key.first - first_frame[key.second], 8) << key.first << " " << key.second;
    EXPECT_GT(lb.bv, la.bv + 3.9);
    // On the same image line: the cross product of (moved end - top) and (end - top).
    const double cross = (lb.bu - la.tu) * (la.bv - la.tv) - (lb.bv - la.tv) * (la.bu - la.tu);
    EXPECT_NEAR(cross / std::hypot(la.bu - la.tu, la.bv - la.tv), 0.0, 1e-3);
  }
  EXPECT_GT(moved, 10);
  size_t na = 0, nb = 0;
  const double ea = median_error(a, &na), eb = median_error(b, &nb);
  EXPECT_GE(na, 40u);
  EXPECT_EQ(na, nb);
  EXPECT_LT(ea, -40.0) << "the corner's detected ends are no longer cut short: re-measure";
  EXPECT_GT(eb, -20.0);
  EXPECT_LT(eb, 10.0);
}

// --show-floor: one P(floor) image per frame, 255 = floor, of the frame's
// size: above the horizon the segmenter's prior 0.02 (5/255), the floor
// ahead of the robot well above it; the overlays are tinted blue there.
// --faint-lines (DESIGN §2.1) on 60 frames of the worked example: kinect_v1
// frames of the realistic corridor, whose corners between walls of one
// paint lie under the fine pass's noise threshold. Counted per frame: the
// oracle's edges at least 40 px tall that a detected line matches (within
// 8 px across over half the shorter one, as DESIGN §5.2). The frontier
// corner, 2 m ahead at 30°, is found by both (59 and 60 of 60 frames); the
// far corners of the corridor, 3–4 m away, only with the faint-edge pass
// (53 -> 102 of 120 edge-frames). The pass also adds lines that match no
// edge of the oracle (26 -> 75 line-frames), which the CRF has to reject.
TEST_F(DetectGlTest, FaintLinesFindTheSamePaintCornersOfKinectFrames) {
  ASSERT_TRUE(RenderExample(root_ + "/faint60", 60).ok());
  const std::string run = root_ + "/faint60/corridor_30deg_2m";
  std::ostringstream log;
  struct Segment {
    double u, top, bottom;
  };
  auto read_lines = [](const std::string& path) {
    std::map<int, std::vector<Segment>> lines;  // per frame
    std::ifstream in(path);
    std::string text;
    while (std::getline(in, text)) {
      const nlohmann::json j = nlohmann::json::parse(text);
      if (!j.contains("line") || !j.value("detected", false)) continue;
      const auto& l = j["line"];  // [bottom, top]
      lines[j["frame"].get<int>()].push_back(
          {0.5 * (l[0][0].get<double>() + l[1][0].get<double>()), l[1][1].get<double>(),
           l[0][1].get<double>()});
    }
    return lines;
  };
  struct Counts {
    int frontier_seen = 0, frontier_found = 0, other_seen = 0, other_found = 0, lines = 0,
        unmatched = 0;
  };
  auto count = [&](const std::map<int, std::vector<Segment>>& lines) {
    Counts c;
    std::ifstream in(run + "/edges.jsonl");
    std::string text;
    while (std::getline(in, text)) {
      const nlohmann::json frame = nlohmann::json::parse(text);
      const int f = frame["frame"].get<int>();
      const auto it = lines.find(f);
      std::vector<char> used(it == lines.end() ? 0 : it->second.size(), 0);
      for (const auto& e : frame["edges"]) {
        const double u = e["image"][0][0].get<double>();
        const double bottom = std::min(479.5, e["image"][0][1].get<double>());
        const double top = std::max(-0.5, e["image"][1][1].get<double>());
        if (bottom - top < 40) continue;
        bool found = false;
        if (it != lines.end()) {
          for (size_t k = 0; k < it->second.size(); ++k) {
            const Segment& s = it->second[k];
            const double overlap = std::min(bottom, s.bottom) - std::max(top, s.top);
            if (std::abs(s.u - u) <= 8 && overlap >= 0.5 * std::min(bottom - top, s.bottom - s.top)) {
              found = true;
              used[k] = 1;
            }
          }
        }
        const bool frontier = e["label"] == "frontier";
        (frontier ? c.frontier_seen : c.other_seen) += 1;
        (frontier ? c.frontier_found : c.other_found) += found;
      }
      for (char u : used) c.unmatched += !u;
      c.lines += static_cast<int>(used.size());
    }
    return c;
  };
  DetectCommandOptions plain = Options(run, root_ + "/faint_off"), on = Options(run, root_ + "/faint_on");
  plain.overlays = on.overlays = false;
  on.faint_lines = true;
  ASSERT_TRUE(RunDetect(plain, log).ok());
  ASSERT_TRUE(RunDetect(on, log).ok());
  const Counts a = count(read_lines(plain.out + "/tracks.jsonl"));
  const Counts b = count(read_lines(on.out + "/tracks.jsonl"));
  std::printf("frontier edge-frames found %d/%d -> %d/%d, other %d/%d -> %d/%d, lines %d -> %d, "
              "unmatched %d -> %d\n",
              a.frontier_found, a.frontier_seen, b.frontier_found, b.frontier_seen, a.other_found,
              a.other_seen, b.other_found, b.other_seen, a.lines, b.lines, a.unmatched, b.unmatched);
  ASSERT_EQ(a.frontier_seen, b.frontier_seen);
  ASSERT_GE(a.frontier_seen, 50);
  EXPECT_GE(b.frontier_found, a.frontier_found);
  EXPECT_GE(b.frontier_found, 55);
  EXPECT_LE(a.other_found, 70);
  EXPECT_GE(b.other_found, 90);
  EXPECT_LE(b.unmatched - a.unmatched, 70);
}

TEST_F(DetectGlTest, ShowFloorWritesTheFloorProbability) {
  const std::string out = root_ + "/out_floor";
  std::ostringstream log;
  DetectCommandOptions o = Options(Run(), out);
  o.show_floor = true;
  auto summary = RunDetect(o, log);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out + "/floor")) {
    if (e.is_regular_file()) names.push_back(e.path().filename().string());
  }
  ASSERT_EQ(names.size(), 20u);
  std::sort(names.begin(), names.end());
  const std::string last = names.back();  // 0.633333.png at 30 frames/s
  const cv::Mat p = cv::imread(out + "/floor/" + last, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.type(), CV_8UC1);
  EXPECT_EQ(p.size(), cv::Size(640, 480));
  EXPECT_GT(cv::mean(p(cv::Rect(0, 400, 640, 80)))[0], 100.0);  // floor ahead: 144 measured
  EXPECT_NEAR(cv::mean(p(cv::Rect(0, 0, 640, 100)))[0], 5.0, 0.6);  // above the horizon
  // Blue rises where P(floor) is high: the tinted overlay against the frame
  // itself (rows 400-479, P(floor) 0.56 there; +0.6·P·(255 − blue) expected).
  const cv::Mat tinted = cv::imread(out + "/overlay/" + last);
  const cv::Mat frame = cv::imread(Run() + "/rgb/" + last);
  ASSERT_FALSE(tinted.empty());
  ASSERT_FALSE(frame.empty());
  const cv::Rect band(0, 400, 640, 80);
  EXPECT_GT(cv::mean(tinted(band))[0], cv::mean(frame(band))[0] + 15.0);
}

TEST_F(DetectGlTest, ShowFloorWithoutOverlaysStillWritesTheFloor) {
  const std::string out = root_ + "/out_floor_only";
  std::ostringstream log;
  DetectCommandOptions o = Options(Run(), out);
  o.show_floor = true;
  o.overlays = false;
  ASSERT_TRUE(RunDetect(o, log).ok());
  int images = 0;
  for (const auto& e : fs::directory_iterator(out + "/floor")) images += e.is_regular_file();
  EXPECT_EQ(images, 20);
  EXPECT_FALSE(fs::exists(out + "/overlay"));
}

TEST(DrawFloor, TintsByTheProbabilityAndRefusesOtherSizes) {
  cv::Mat image(2, 2, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat p(2, 2, CV_32FC1, cv::Scalar(0.0f));
  p.at<float>(0, 1) = 1.0f;
  ASSERT_TRUE(detector::DrawFloor(&image, p, 0.5));
  EXPECT_EQ(image.at<cv::Vec3b>(0, 0), cv::Vec3b(100, 100, 100));
  // 0.5·100 + 0.5·(255, 60, 0)
  EXPECT_EQ(image.at<cv::Vec3b>(0, 1), cv::Vec3b(178, 80, 50));
  EXPECT_FALSE(detector::DrawFloor(&image, cv::Mat(3, 2, CV_32FC1, cv::Scalar(1.0f))));
  EXPECT_EQ(image.at<cv::Vec3b>(1, 1), cv::Vec3b(100, 100, 100));
}

TEST_F(DetectGlTest, ImagesGlobWithOdometryAndCalibration) {
  std::ostringstream log;
  DetectCommandOptions o;
  o.images = Run() + "/rgb/*.png";  // TUM-style numeric names are the timestamps
  o.odometry = Run() + "/odometry.txt";
  o.calibration = Run() + "/calibration.yaml";
  o.model = root_ + "/model.yaml";
  o.out = root_ + "/out_images";
  o.overlays = false;
  auto summary = RunDetect(o, log);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->frames, 20);
}

TEST_F(DetectGlTest, MissingFrameNamesTheFile) {
  const std::string run = CopyRun("missing");
  fs::remove(run + "/rgb/0.166667.png");
  std::ostringstream log;
  EXPECT_EQ(RunDetect(Options(run, root_ + "/o1"), log).error().message,
            "cannot read image " + run + "/rgb/0.166667.png (missing or not an image)");
}

TEST_F(DetectGlTest, TimestampsOutOfOrderAreRejected) {
  const std::string run = CopyRun("order");
  std::ofstream(run + "/rgb.txt") << "0.000000 rgb/0.000000.png\n0.066667 rgb/0.066667.png\n"
                                     "0.033333 rgb/0.033333.png\n";
  std::ostringstream log;
  EXPECT_EQ(RunDetect(Options(run, root_ + "/o2"), log).error().message,
            run + "/rgb.txt:3: timestamp 0.033333 is not after the previous one (0.066667); "
                  "frames must be in time order");
}

TEST_F(DetectGlTest, OdometryNotCoveringAFrameNamesIt) {
  const std::string run = CopyRun("odom");
  std::ifstream in(run + "/odometry.txt");
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  in.close();
  std::ofstream(run + "/odometry.txt") << header << "\n" << first << "\n";
  std::ostringstream log;
  EXPECT_EQ(RunDetect(Options(run, root_ + "/o3"), log).error().message,
            run + "/rgb/0.033333.png: odometry does not cover time 0.033333 s (it spans 0.000000 "
                  "to 0.000000 s)");
}

TEST_F(DetectGlTest, WrongImageSizeAgainstCalibration) {
  const std::string run = CopyRun("size");
  cv::imwrite(run + "/rgb/0.000000.png", cv::Mat(240, 320, CV_8UC3, cv::Scalar(1, 2, 3)));
  std::ostringstream log;
  EXPECT_EQ(RunDetect(Options(run, root_ + "/o4"), log).error().message,
            "image " + run + "/rgb/0.000000.png is 320x240 but calibration.yaml says 640x480");
}

TEST_F(DetectGlTest, CorruptModelIsAClearError) {
  std::ofstream(root_ + "/bad_model.yaml") << "format: monofrontier-crf-model\nversion: 1\nprior: [0.5\n";
  DetectCommandOptions o = Options(Run(), root_ + "/o5");
  o.model = root_ + "/bad_model.yaml";
  std::ostringstream log;
  const auto r = RunDetect(o, log);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind(root_ + "/bad_model.yaml:", 0), 0u) << r.error().message;
}

TEST_F(DetectGlTest, BenchPrintsMsPerFrameLast) {
  BenchDetectOptions b;
  b.dataset = Run();
  b.model = root_ + "/model.yaml";
  std::ostringstream log;
  auto ms = RunBenchDetect(b, log);
  ASSERT_TRUE(ms.ok()) << ms.error().message;
  EXPECT_GT(*ms, 0.0);
  const std::string text = log.str();
  const size_t last = text.rfind("ms_per_frame=");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(text.find('\n', last), text.size() - 1);
}

// The detector over several runs at once gives the sequences of one worker,
// in run order, and --sequences-out writes each run's file so that it reads
// back as the same sequences.
TEST_F(DetectGlTest, TrainingSequencesAreTheSameForAnyJobsAndAreWritten) {
  const std::vector<std::string> runs = {CopyRun("seq_a"), CopyRun("seq_b"), CopyRun("seq_c")};
  const std::string out1 = root_ + "/seq_out1", out2 = root_ + "/seq_out2";
  detector::DetectorOptions options;
  auto one = training::CollectTrainingSequences(runs, options, 0, 1, out1);
  ASSERT_TRUE(one.ok()) << one.error().message;
  auto two = training::CollectTrainingSequences(runs, options, 0, 2, out2);
  ASSERT_TRUE(two.ok()) << two.error().message;
  ASSERT_GT(one->size(), 3u);
  EXPECT_EQ(training::FormatSequences(*one, {}), training::FormatSequences(*two, {}));
  std::vector<detector::TrainingSequence> read;
  for (const char* name : {"seq_a", "seq_b", "seq_c"}) {
    const std::string f1 = out1 + "/" + name + ".jsonl", f2 = out2 + "/" + name + ".jsonl";
    auto a = ReadFile(f1);
    auto b = ReadFile(f2);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_EQ(*a, *b) << name;
    auto part = training::ReadSequencesFile(f1);
    ASSERT_TRUE(part.ok()) << part.error().message;
    for (auto& s : *part) read.push_back(std::move(s));
  }
  // The files hold every track of the three runs, in order, with its labels
  // (the file format keeps a step's cues only where they were measured).
  ASSERT_EQ(read.size(), one->size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].labels, (*one)[i].labels) << i;
    ASSERT_EQ(read[i].observations.size(), (*one)[i].observations.size()) << i;
  }
  auto bad = training::CollectTrainingSequences(runs, options, 0, 0, "");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "train: --jobs must be >= 1, got 0");
}

TEST(DetectCommandOptions, InputsMustBeExactlyOne) {
  DetectCommandOptions o;
  EXPECT_EQ(o.Check().error().message,
            "detect: give exactly one of --dataset DIR, --video FILE, --images GLOB");
  o.video = "a.avi";
  EXPECT_EQ(o.Check().error().message,
            "detect: --video and --images need --odometry FILE and --calibration FILE");
}

TEST(TrainCommandOptions, ValidationFractionAndFeaturesAreCheckedBeforeAnyWork) {
  TrainCommandOptions o;
  o.input = "does/not/exist.yaml";
  o.out = "unused.yaml";
  EXPECT_TRUE(o.Check().ok());
  EXPECT_EQ(o.validation_fraction, 0.25);
  o.validation_fraction = 1.0;
  EXPECT_EQ(o.Check().error().message,
            "train: --validation-fraction must be within [0, 1), got 1");
  o.validation_fraction = -0.5;
  EXPECT_EQ(o.Check().error().message,
            "train: --validation-fraction must be within [0, 1), got -0.5");
  o.validation_fraction = 0.0;
  EXPECT_TRUE(o.Check().ok());
  // k-fold validation: "K/N", 2 <= N <= 100, 1 <= K <= N.
  for (const char* bad : {"5/4", "0/4", "1/1", "a/4", "4", "/4", "3/", "1/101", "-1/4"}) {
    o.validation_fold = bad;
    EXPECT_EQ(o.Check().error().message,
              std::string("train: --validation-fold must be K/N with 2 <= N <= 100 and 1 <= K "
                          "<= N, got \"") + bad + "\"");
  }
  o.validation_fold = "3/4";
  EXPECT_TRUE(o.Check().ok());
  int fold = 0, folds = 0;
  ASSERT_TRUE(ParseValidationFold("3/4", &fold, &folds).ok());
  EXPECT_EQ(fold, 3);
  EXPECT_EQ(folds, 4);
  o.validation_fold.clear();
  o.sequences = true;
  o.sequences_out = "out/seq";
  EXPECT_EQ(o.Check().error().message,
            "train: --sequences-out writes what the detector observes; with --sequences the "
            "input is already sequence files");
  o.sequences_out.clear();
  o.base_triangulation = true;
  EXPECT_EQ(o.Check().error().message,
            "train: --base-triangulation is a detector option; with --sequences no detector runs "
            "(the sequence files hold what it observed)");
  o.base_triangulation = false;
  o.clip_windows = true;
  EXPECT_EQ(o.Check().error().message,
            "train: --clip-windows is a detector option; with --sequences no detector runs "
            "(the sequence files hold what it observed)");
  o.sequences = false;
  EXPECT_TRUE(o.Check().ok());
  o.clip_windows = false;
  // The fit's options are named by their flags, before any work.
  {
    TrainCommandOptions b = o;
    b.bins = 0;
    std::ostringstream quiet;
    EXPECT_EQ(RunTrain(b, quiet).error().message, "train: --bins: must be within 1..1000, got 0");
    b.bins = 20;
    b.l2_weight = -1.0;
    EXPECT_EQ(RunTrain(b, quiet).error().message, "train: --l2: must be >= 0, got -1");
    b.l2_weight = 0.01;
    b.lambda_steps = {25, 10};
    EXPECT_EQ(RunTrain(b, quiet).error().message,
              "train: --lambda-steps[1]: must be greater than the previous boundary 25, got 10");
    EXPECT_EQ(quiet.str(), "");
  }
  // An unknown cue fails before the suite would be rendered.
  o.features = {"floor_spread", "floor_sprd"};
  std::ostringstream log;
  const Status status = RunTrain(o, log);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message.rfind("train: --features[1]: unknown cue 'floor_sprd' (known: "
                                         "floor_spread, ",
                                         0),
            0u)
      << status.error().message;
  EXPECT_EQ(log.str(), "");
}

}  // namespace
}  // namespace monofrontier::tools
