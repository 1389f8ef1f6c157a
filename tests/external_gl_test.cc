// External methods end to end on real renders (harness/external.h, DESIGN
// §5.9): the shipped detector run as an external program scores exactly like
// the built-in crf; every way an external program can fail is recorded for
// that run and method while the others go on; the export holds only what a
// robot has; --jobs, --shard and --keep-external.
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "core/files.h"
#include "harness/harness.h"
#include "tests/test_util.h"
#include "tools/dataset_command.h"
#include "tools/detect_command.h"
#include "tools/score_command.h"

namespace monofrontier::harness {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json ReadJson(const std::string& path) {
  auto text = ReadFile(path);
  EXPECT_TRUE(text.ok()) << path;
  return text.ok() ? json::parse(*text) : json();
}

const json* Method(const json& results, const std::string& name, const std::string& mode) {
  for (const json& m : results["methods"]) {
    if (m["name"] == name && m["mode"] == mode) return &m;
  }
  return nullptr;
}

ExternalMethod External(const std::string& flag) {
  auto e = ParseExternalMethod(flag);
  EXPECT_TRUE(e.ok()) << e.error().message;
  return e.ok() ? *e : ExternalMethod{};
}

// `runs` of the ci suite, without reports or overlays.
HarnessOptions CiRuns(const std::string& out, std::vector<std::string> runs) {
  HarnessOptions o;
  o.input = testing::SourcePath("scenarios/ci.yaml");
  o.out = out;
  o.runs = std::move(runs);
  o.overlays = 0;
  o.reports = false;
  o.progress = false;
  return o;
}

// The check of DESIGN §5.9: `monofrontier detect` as an external method gives
// per-cell figures identical to the built-in crf (all but the floor IoU, which
// a tracks file does not carry), on one ci run (61 frames), with an output
// folder whose path holds spaces and quotes.
TEST(ExternalGl, SelfCheckDetectGivesTheBuiltInCrfFigures) {
  testing::TempDir dir;
  HarnessOptions o = CiRuns(dir.File("out with spaces 'single' \"double\""), {"ci/door_a0_d2_s2000"});
  o.methods = {"crf"};
  o.externals = {External("self=" + testing::ProgramPath() +
                          " detect --dataset {dataset} --out {out}")};
  std::ostringstream log;
  auto r = RunHarness(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  for (const char* mode : {"filtering", "smoothing"}) {
    const json* crf = Method(r->results, "crf", mode);
    const json* self = Method(r->results, "self", mode);
    ASSERT_TRUE(crf && self) << mode;
    EXPECT_FALSE(self->contains("failures")) << self->dump();
    ASSERT_EQ((*crf)["cells"].size(), (*self)["cells"].size());
    for (size_t i = 0; i < (*crf)["cells"].size(); ++i) {
      json a = (*crf)["cells"][i], b = (*self)["cells"][i];
      EXPECT_TRUE(a["floor_iou"].is_number());
      EXPECT_TRUE(b["floor_iou"].is_null());
      a.erase("floor_iou");
      b.erase("floor_iou");
      EXPECT_EQ(a, b) << mode;
      EXPECT_GT(a["tracks_neg"].get<int>() + a["tracks_pos"].get<int>(), 0);
    }
    EXPECT_EQ((*crf)["cue_auc"], (*self)["cue_auc"]) << mode;
  }
  // The program's stderr is kept beside the run's results; the export is gone.
  EXPECT_TRUE(fs::exists(o.out + "/runs/ci/door_a0_d2_s2000/self.stderr.txt"));
  EXPECT_FALSE(fs::exists(o.out + "/external"));
}

// Tiny shell programs standing for broken detectors.
std::vector<ExternalMethod> BrokenDetectors() {
  const std::string header = "{\\\"format\\\": \\\"monofrontier-tracks\\\", \\\"version\\\": 1}";
  auto writes = [&](const std::string& name, const std::string& lines) {
    return External(name + "=/bin/sh -c 'printf \"%s\\n\" " + lines +
                    " > \"$1/tracks.jsonl\"' sh {out}");
  };
  return {
      External("exit2=/bin/sh -c 'echo broken >&2; exit 2'"),
      External("slow=sleep 30"),
      External("missing=true"),
      writes("malformed", "\"" + header + "\" \"{\\\"frame\\\": 0, \\\"id\\\": 1, \\\"p\\\": 1}\""),
      writes("range", "\"" + header +
                          "\" \"{\\\"frame\\\": 99, \\\"id\\\": 1, \\\"line\\\": [[1, 2], [1, 1]], "
                          "\\\"p\\\": 1}\""),
      writes("version", "\"{\\\"format\\\": \\\"monofrontier-tracks\\\", \\\"version\\\": 7}\""),
      writes("empty", "\"" + header + "\""),
  };
}

TEST(ExternalGl, FailuresAreRecordedPerRunAndMethodAndTheRestGoesOn) {
  testing::TempDir dir;
  HarnessOptions o = CiRuns(dir.File("out"), {"ci/corridor_a0_d2_s2000", "ci/door_a0_d2_s2000"});
  o.methods = {"crf"};
  o.externals = BrokenDetectors();
  o.external_timeout_s = 2;
  o.max_frames = 4;
  o.jobs = 2;
  o.reports = true;
  std::ostringstream log;
  auto r = RunHarness(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const std::map<std::string, std::string> expected = {
      {"exit2", "exit status 2 (stderr: exit2.stderr.txt)"},
      {"slow", "timed out after 2 s (stderr: slow.stderr.txt)"},
      {"missing", "cannot read {out}/tracks.jsonl: No such file or directory"},
      {"malformed", "{out}/tracks.jsonl:2: line: missing (required)"},
      {"range", "{out}/tracks.jsonl:2: frame: 99 is out of range: the dataset has 4 frames (0..3)"},
      {"version",
       "{out}/tracks.jsonl:1: version: unknown tracks.jsonl version 7 (this monofrontier reads "
       "version 1)"},
  };
  for (const auto& [name, reason] : expected) {
    const json* m = Method(r->results, name, "filtering");
    ASSERT_NE(m, nullptr) << name;
    ASSERT_TRUE(m->contains("failures")) << name;
    ASSERT_EQ((*m)["failures"].size(), 2u) << name;
    for (const json& f : (*m)["failures"]) EXPECT_EQ(f["reason"], reason) << name;
    EXPECT_EQ((*m)["totals"]["failed_runs"], 2) << name;
    EXPECT_EQ((*m)["totals"]["tracks_neg"], 0) << name;
  }
  // The built-in method and a valid (empty) tracks file are scored.
  const json* crf = Method(r->results, "crf", "filtering");
  EXPECT_FALSE(crf->contains("failures"));
  EXPECT_GT((*crf)["totals"]["lines_visible"].get<int>(), 0);
  const json* empty = Method(r->results, "empty", "filtering");
  EXPECT_FALSE(empty->contains("failures"));
  EXPECT_EQ((*empty)["totals"]["lines_visible"], (*crf)["totals"]["lines_visible"]);
  EXPECT_EQ((*empty)["totals"]["lines_matched"], 0);
  // The reason is in run.json, the tables and the report; stderr is kept.
  const json run = ReadJson(o.out + "/runs/ci/door_a0_d2_s2000/run.json");
  bool in_run = false;
  for (const json& m : run["methods"]) in_run |= m["name"] == "exit2" && m["failure"] == expected.at("exit2");
  EXPECT_TRUE(in_run);
  const std::string table = *ReadFile(o.out + "/table.md");
  EXPECT_NE(table.find("- ci/door_a0_d2_s2000: exit status 2 (stderr: exit2.stderr.txt)"),
            std::string::npos);
  EXPECT_NE(table.find("(1 failed)"), std::string::npos);
  EXPECT_NE(ReadFile(o.out + "/report.html")->find("exit status 2 (stderr: exit2.stderr.txt)"),
            std::string::npos);
  EXPECT_EQ(*ReadFile(o.out + "/runs/ci/door_a0_d2_s2000/exit2.stderr.txt"), "broken\n");
  EXPECT_FALSE(fs::exists(o.out + "/external"));
}

TEST(ExternalGl, TheExportHoldsOnlyWhatARobotHasAndIsKeptOnRequest) {
  testing::TempDir dir;
  // Suite indices 0 and 1.
  HarnessOptions o = CiRuns(dir.File("out"), {"ci/corridor_a0_d2_s2000", "ci/corridor_a30_d2_s2000"});
  o.methods = {};
  o.externals = {External("mine=/bin/sh -c 'printf \"%s\\n\" \"{\\\"format\\\": "
                          "\\\"monofrontier-tracks\\\", \\\"version\\\": 1}\" > "
                          "\"$1/tracks.jsonl\"; ls -a \"$2\" \"$2/rgb\" > listing.txt' sh {out} "
                          "{dataset}")};
  o.shard_index = 2;  // the second of the two runs
  o.shard_count = 2;
  o.max_frames = 3;
  o.keep_external = true;
  std::ostringstream log;
  auto r = RunHarness(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->runs, 1);
  const std::string work = o.out + "/external/ci/corridor_a30_d2_s2000/mine";
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(work + "/dataset")) {
    files.push_back(fs::relative(e.path(), work + "/dataset").string());
  }
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"calibration.yaml", "odometry.txt", "rgb",
                                             "rgb.txt", "rgb/0.000000.png", "rgb/0.066667.png",
                                             "rgb/0.133333.png"}));
  EXPECT_TRUE(fs::exists(work + "/out/tracks.jsonl"));
  EXPECT_TRUE(fs::exists(work + "/listing.txt"));  // written in its own working folder
  EXPECT_FALSE(fs::exists(o.out + "/external/ci/corridor_a0_d2_s2000"));  // not this shard's
}

// `monofrontier score` on an exported run and the tracks `detect` wrote for
// it gives the harness's crf figures for that run (30 frames of one
// scenario); metres driven come from the ground-truth file, so the latency in
// metres agrees to 1e-6.
TEST(ExternalGl, ScoreOfAnExportedRunGivesTheHarnessFigures) {
  testing::TempDir dir;
  const std::string scenario = testing::SourcePath("scenarios/corridor_30deg_2m.yaml");
  HarnessOptions o = CiRuns(dir.File("harness"), {});
  o.input = scenario;
  o.methods = {"crf"};
  o.max_frames = 30;
  std::ostringstream log;
  auto h = RunHarness(o, log);
  ASSERT_TRUE(h.ok()) << h.error().message;

  tools::DatasetCommandOptions d;
  d.input = scenario;
  d.out = dir.File("data");
  d.max_frames = 30;
  ASSERT_TRUE(tools::RunDataset(d, log).ok());
  tools::DetectCommandOptions detect;
  detect.dataset = dir.File("data/corridor_30deg_2m");
  detect.out = dir.File("detect");
  detect.overlays = false;
  auto tracks = tools::RunDetect(detect, log);
  ASSERT_TRUE(tracks.ok()) << tracks.error().message;
  tools::ScoreCommandOptions score;
  score.dataset = detect.dataset;
  score.tracks = dir.File("detect/tracks.jsonl");
  score.name = "crf";
  auto s = tools::RunScore(score, log);
  ASSERT_TRUE(s.ok()) << s.error().message;
  for (const char* mode : {"filtering", "smoothing"}) {
    json a = (*Method(h->results, "crf", mode))["cells"].at(0);
    json b = (*Method(*s, "crf", mode))["cells"].at(0);
    for (json* c : {&a, &b}) {
      c->erase("floor_iou");
      c->erase("alt_labels");  // the files hold one label version
    }
    ASSERT_EQ(a["latency_m_median"].is_null(), b["latency_m_median"].is_null());
    if (!a["latency_m_median"].is_null()) {
      EXPECT_NEAR(a["latency_m_median"].get<double>(), b["latency_m_median"].get<double>(), 1e-6);
    }
    a.erase("latency_m_median");
    b.erase("latency_m_median");
    EXPECT_EQ(a, b) << mode;
    EXPECT_GT(a["tracks_neg"].get<int>() + a["tracks_pos"].get<int>(), 0);
  }
}

}  // namespace
}  // namespace monofrontier::harness
