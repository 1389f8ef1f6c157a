// Harness options and shard parsing (harness/harness.h): every user error
// word for word. No GL: these fail before any run starts.
#include "harness/harness.h"

#include <filesystem>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "core/files.h"
#include "tests/test_util.h"

namespace monofrontier::harness {
namespace {

HarnessOptions Valid() {
  HarnessOptions o;
  o.input = testing::SourcePath("scenarios/ci.yaml");
  o.out = "/tmp/unused";
  return o;
}

TEST(HarnessOptions, DefaultsAreValid) { EXPECT_TRUE(Valid().Check().ok()); }

TEST(HarnessOptions, ErrorsSayWhatIsExpected) {
  HarnessOptions o = Valid();
  o.methods = {"crf", "ptam"};
  EXPECT_EQ(o.Check().error().message,
            "--methods: unknown method \"ptam\" (known: crf, crf_deepflow, crf_farneback, "
            "crf_dualtvl1, crf_floor_only, crf_flow_only, crf_oracle_floor, crf_oracle_lines, "
            "crf_oracle_flow, crf_oracle_odometry, crf_oracle_all, sparse_map, "
            "always_frontier, random_labels)");
  o = Valid();
  o.label_version = 3;
  EXPECT_EQ(o.Check().error().message, "--labels: must be 1 or 2, got 3");
  o.methods = {"crf", "crf"};
  EXPECT_EQ(o.Check().error().message, "--methods: \"crf\" is listed twice");
  o.methods = {};
  EXPECT_EQ(o.Check().error().message, "--methods: at least one method is required");
  o = Valid();
  o.jobs = 0;
  EXPECT_EQ(o.Check().error().message, "--jobs: must be within 1..64, got 0");
  o = Valid();
  o.overlays = 11;
  EXPECT_EQ(o.Check().error().message, "--overlays: must be within 0..10, got 11");
  o = Valid();
  o.out.clear();
  EXPECT_EQ(o.Check().error().message, "--out DIR is required");
}

TEST(CellLabel, FrontierTypeAndTheSuitesOtherAxes) {
  auto paper = scenarios::LoadSuite(testing::SourcePath("scenarios/paper.yaml"));
  ASSERT_TRUE(paper.ok()) << paper.error().message;
  EXPECT_EQ(CellLabel(paper->front()), "corridor");
  auto ci = scenarios::LoadSuite(testing::SourcePath("scenarios/ci.yaml"));
  ASSERT_TRUE(ci.ok()) << ci.error().message;
  EXPECT_EQ(CellLabel(ci->back()), "door_closed");
  auto stress = scenarios::LoadSuite(testing::SourcePath("scenarios/stress.yaml"));
  ASSERT_TRUE(stress.ok()) << stress.error().message;
  std::set<std::string> labels;
  for (const scenarios::SuiteRun& r : *stress) labels.insert(CellLabel(r));
  EXPECT_EQ(labels, (std::set<std::string>{"corridor speed-0.2", "corridor speed-0.5",
                                           "door speed-0.2", "door speed-0.5", "desk speed-0.2",
                                           "desk speed-0.5"}));
}

TEST(ParseShard, AcceptsKOfN) {
  int k = 0, n = 0;
  ASSERT_TRUE(ParseShard("3/8", &k, &n).ok());
  EXPECT_EQ(k, 3);
  EXPECT_EQ(n, 8);
  ASSERT_TRUE(ParseShard("1/1", &k, &n).ok());
  EXPECT_EQ(k, 1);
}

TEST(ParseShard, RejectsMalformedAndOutOfRange) {
  int k = 0, n = 0;
  for (const char* bad : {"0/4", "5/4", "3", "a/b", "-1/4", "2/", "/2", "1/0", ""}) {
    const Status s = ParseShard(bad, &k, &n);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_EQ(s.error().message,
              std::string("--shard: expected K/N with 1 <= K <= N, got \"") + bad + "\"");
  }
}

TEST(RunHarness, UnknownRunNameIsAnErrorBeforeRendering) {
  HarnessOptions o = Valid();
  o.runs = {"ci/door_a0_d2_s2000", "ci/nope"};
  std::ostringstream log;
  auto r = RunHarness(o, log);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            "--runs: " + o.input + " has no run named \"ci/nope\"");
}

TEST(MergeResults, MissingInputSaysWhatToRun) {
  testing::TempDir dir;
  MergeOptions o;
  o.inputs = {dir.File("nothing")};
  o.out = dir.File("merged");
  std::ostringstream log;
  auto r = MergeResults(o, log);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("nothing/results.json"), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("(run `monofrontier suite` first)"), std::string::npos);
}

// merge reads results.json and run.json with the report's reader
// (scoring::ReadJsonFile): the file, the line and column of a syntax error.
TEST(MergeResults, BrokenJsonIsALocatedError) {
  testing::TempDir dir;
  MergeOptions o;
  o.inputs = {dir.File("shard")};
  o.out = dir.File("merged");
  const std::string results = dir.File("shard/results.json");
  std::ostringstream log;
  ASSERT_TRUE(WriteFileAtomic(results, "{\"suite\": \"ci\",\n").ok());
  EXPECT_EQ(MergeResults(o, log).error().message,
            results + ": parse error at line 2, column 1: syntax error while parsing object key - "
                      "unexpected end of input; expected string literal");
  ASSERT_TRUE(WriteFileAtomic(results, "[1, 2]").ok());
  EXPECT_EQ(MergeResults(o, log).error().message, results + ": expected a JSON object");
  ASSERT_TRUE(WriteFileAtomic(results, "{\"suite\": \"ci\", \"runs\": [{\"name\": \"ci/a\", "
                                       "\"dir\": \"runs/ci/a\"}]}").ok());
  const std::string run = dir.File("shard/runs/ci/a/run.json");
  ASSERT_TRUE(WriteFileAtomic(run, "{\"name\": ").ok());
  EXPECT_EQ(MergeResults(o, log).error().message,
            run + ": parse error at line 1, column 10: syntax error while parsing value - "
                  "unexpected end of input; expected '[', '{', or a literal");
  ASSERT_TRUE(WriteFileAtomic(run, std::string(65, '[') + std::string(65, ']')).ok());
  EXPECT_EQ(MergeResults(o, log).error().message, run + ": JSON nested deeper than 64 levels");
  ASSERT_TRUE(WriteFileAtomic(run, "{}").ok());
  EXPECT_EQ(MergeResults(o, log).error().message, run + ": name: missing (required)");
  EXPECT_FALSE(std::filesystem::exists(o.out + "/results.json"));
}

TEST(ExternalMethods, ParseAndCheck) {
  auto m = ParseExternalMethod("mine=python3 'my det.py' --dataset {dataset}");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->name, "mine");
  EXPECT_EQ(m->command, "python3 'my det.py' --dataset {dataset}");
  EXPECT_EQ(ParseExternalMethod("mine").error().message,
            "--external: expected NAME=COMMAND, got \"mine\"");
  EXPECT_EQ(ParseExternalMethod("=x").error().message,
            "--external: expected NAME=COMMAND, got \"=x\"");
  EXPECT_EQ(ParseExternalMethod("my det=x").error().message,
            "--external my det: name must be letters, digits, '_', '-' or '.'");
  EXPECT_EQ(ParseExternalMethod("crf=x").error().message,
            "--external crf: name is a built-in method's (choose another)");
  EXPECT_EQ(ParseExternalMethod("mine=x 'y").error().message,
            "--external mine: unterminated ' quote");

  HarnessOptions o;
  o.input = "suite.yaml";
  o.out = "out";
  o.methods = {};
  EXPECT_EQ(o.Check().error().message, "--methods: at least one method is required");
  o.externals = {*m};
  EXPECT_TRUE(o.Check().ok());  // external methods alone
  o.externals = {*m, *m};
  EXPECT_EQ(o.Check().error().message, "--external mine: the name is used twice");
  o.externals = {*m};
  o.external_timeout_s = 0;
  EXPECT_EQ(o.Check().error().message, "--external-timeout: must be > 0 s, got 0");
}

}  // namespace
}  // namespace monofrontier::harness
