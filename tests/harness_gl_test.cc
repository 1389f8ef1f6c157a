// The harness end to end on real renders (harness/harness.h): results are
// identical whatever --jobs, merged shards equal the unsharded run, and the
// output folder holds what the report needs.
#include "harness/harness.h"

#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "core/files.h"
#include "tests/test_util.h"
#include "training/sequences_file.h"

namespace monofrontier::harness {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Three short ci runs (40 frames each) of different cells.
HarnessOptions Small(const std::string& out) {
  HarnessOptions o;
  o.input = testing::SourcePath("scenarios/ci.yaml");
  o.out = out;
  o.runs = {"ci/corridor_a30_d2_s2000", "ci/door_a0_d2_s2000", "ci/door_closed_a15_d2_s2000"};
  o.methods = {"crf", "sparse_map", "random_labels"};
  o.max_frames = 40;
  o.overlays = 1;
  o.reports = false;
  o.progress = false;
  return o;
}

// A results.json or run.json without its wall-clock "timing" objects (the
// only fields that differ from one execution to the next) nor the shard.
json WithoutTiming(json j) {
  j.erase("timing");
  j.erase("shard");
  if (j.contains("methods")) {
    for (json& m : j["methods"]) m.erase("ms_per_frame");
  }
  return j;
}

json ReadJson(const std::string& path) {
  auto text = ReadFile(path);
  EXPECT_TRUE(text.ok()) << path;
  return text.ok() ? json::parse(*text) : json();
}

TEST(HarnessGl, SameResultsWhateverJobsAndShards) {
  testing::TempDir dir;
  std::ostringstream log;
  HarnessOptions one = Small(dir.File("jobs1"));
  auto a = RunHarness(one, log);
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->runs, 3);
  EXPECT_EQ(a->frames, 120);

  HarnessOptions two = Small(dir.File("jobs2"));
  two.jobs = 2;
  auto b = RunHarness(two, log);
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(WithoutTiming(b->results).dump(), WithoutTiming(a->results).dump());

  std::vector<std::string> shard_dirs;
  for (int k = 1; k <= 2; ++k) {
    HarnessOptions s = Small(dir.File("shard" + std::to_string(k)));
    s.shard_index = k;
    s.shard_count = 2;
    auto r = RunHarness(s, log);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->runs, k == 1 ? 2 : 1);  // suite runs 2 and 6 / run 1
    shard_dirs.push_back(s.out);
  }
  MergeOptions merge;
  merge.inputs = shard_dirs;
  merge.out = dir.File("merged");
  merge.reports = false;
  auto m = MergeResults(merge, log);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(WithoutTiming(*m).dump(), WithoutTiming(a->results).dump());

  for (const json& run : a->results["runs"]) {
    const std::string rel = run["dir"].get<std::string>() + "/run.json";
    const json ra = ReadJson(dir.File("jobs1/" + rel));
    EXPECT_EQ(WithoutTiming(ReadJson(dir.File("jobs2/" + rel))).dump(), WithoutTiming(ra).dump())
        << rel;
    EXPECT_EQ(WithoutTiming(ReadJson(dir.File("merged/" + rel))).dump(), WithoutTiming(ra).dump())
        << rel;
    for (const char* file : {"topdown.png", "overlay_0039.jpg", "sparse_map.png"}) {
      EXPECT_TRUE(fs::exists(dir.File("merged/" + run["dir"].get<std::string>() + "/" + file)))
          << file;
    }
  }

  // Merging a shard twice, or an incomplete split, is refused.
  merge.inputs = {shard_dirs[0], shard_dirs[0]};
  merge.out = dir.File("twice");
  auto twice = MergeResults(merge, log);
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().message,
            shard_dirs[0] + "/results.json: shard 1/2 is also " + shard_dirs[0]);
  merge.inputs = {shard_dirs[1]};
  merge.out = dir.File("half");
  auto half = MergeResults(merge, log);
  ASSERT_FALSE(half.ok());
  EXPECT_EQ(half.error().message,
            "merge: shard 1/2 is missing (merge needs every shard of the split)");
}

TEST(HarnessGl, ResultsHoldTheCellsAndTheRunDetail) {
  testing::TempDir dir;
  std::ostringstream log;
  HarnessOptions o = Small(dir.File("out"));
  o.runs = {"ci/door_closed_a15_d2_s2000"};
  o.methods = {"crf", "always_frontier"};
  auto r = RunHarness(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const json& results = r->results;
  EXPECT_EQ(results["suite"], "ci");
  ASSERT_EQ(results["methods"].size(), 4u);  // crf and always_frontier, filtering + smoothing
  const json& cell = results["methods"][0]["cells"][0];
  EXPECT_EQ(cell["frontier_type"], "door_closed");
  EXPECT_DOUBLE_EQ(cell["angle_deg"].get<double>(), 15.0);
  EXPECT_DOUBLE_EQ(cell["distance_m"].get<double>(), 2.0);
  // The always-frontier labeller (same tracks) is wrong on every negative
  // track and never misses; the closed door's edges give negatives.
  const json& always = results["methods"][2];
  EXPECT_EQ(always["name"], "always_frontier");
  EXPECT_EQ(always["cells"][0]["tracks_neg"], cell["tracks_neg"]);
  EXPECT_EQ(always["cells"][0]["tracks_pos"], cell["tracks_pos"]);
  EXPECT_EQ(always["cells"][0]["fp"], always["cells"][0]["tracks_neg"]);
  EXPECT_EQ(always["cells"][0]["fn"], 0);
  EXPECT_GT(always["cells"][0]["tracks_neg"].get<int>(), 0);
  // The run's detail: tracks with their series, the pictures.
  const json run = ReadJson(dir.File("out/runs/ci/door_closed_a15_d2_s2000/run.json"));
  EXPECT_EQ(run["frames"], 40);
  ASSERT_FALSE(run["methods"][0]["tracks"].empty());
  const json& track = run["methods"][0]["tracks"][0];
  EXPECT_EQ(track["frames"].size(), track["p_filtered"].size());
  EXPECT_EQ(track["frames"].size(), track["truth_at"].size());
  EXPECT_TRUE(fs::exists(dir.File("out/runs/ci/door_closed_a15_d2_s2000/topdown.png")));
  EXPECT_TRUE(fs::exists(dir.File("out/results.json")));
}


// --sequences-out writes one training sequence per scored track, labelled as
// run.json labels it; --method-model gives one method its own model and is
// recorded in results.json; a model that is not one of --methods is refused.
TEST(HarnessGl, SequencesOutAndMethodModels) {
  testing::TempDir dir;
  std::ostringstream log;
  HarnessOptions o = Small(dir.File("out"));
  o.runs = {"ci/door_a0_d2_s2000"};
  o.methods = {"crf", "crf_oracle_floor"};
  o.sequences_out = dir.File("seq");
  o.method_models = {{"crf_oracle_floor", testing::SourcePath("detector/models/default.yaml")}};
  auto r = RunHarness(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->results["method_models"]["crf_oracle_floor"],
            testing::SourcePath("detector/models/default.yaml"));
  const json run = ReadJson(dir.File("out/runs/ci/door_a0_d2_s2000/run.json"));
  for (int m = 0; m < 2; ++m) {
    const json& method = run["methods"][m];
    auto seq = training::ReadSequencesFile(
        dir.File("seq/" + method["name"].get<std::string>() + "/door_a0_d2_s2000.jsonl"));
    ASSERT_TRUE(seq.ok()) << seq.error().message;
    const json& tracks = method["tracks"];
    ASSERT_EQ(seq->size(), tracks.size());
    ASSERT_FALSE(tracks.empty());
    // Ended tracks come in id order in run.json; every sequence's labels are
    // its track's carried labels.
    size_t matched = 0;
    for (const detector::TrainingSequence& s : *seq) {
      for (const json& t : tracks) {
        if (t["labels"].get<std::vector<int>>() == s.labels) {
          ++matched;
          break;
        }
      }
      EXPECT_EQ(s.observations.size(), s.labels.size());
    }
    EXPECT_EQ(matched, seq->size());
  }
  o.method_models = {{"crf_oracle_lines", testing::SourcePath("detector/models/default.yaml")}};
  auto bad = RunHarness(o, log);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "--method-model: \"crf_oracle_lines\" is not one of --methods");
}

}  // namespace
}  // namespace monofrontier::harness
