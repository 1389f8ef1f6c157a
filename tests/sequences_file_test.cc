// Training sequences on disk (training/sequences_file.h): a round trip keeps
// every value (NaN as null), the text is deterministic, and every malformed
// line is refused with its file, line and field.

#include "training/sequences_file.h"

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/files.h"
#include "detector/crf_model.h"
#include "tests/test_util.h"
#include "training/training.h"

namespace monofrontier::training {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<detector::TrainingSequence> TwoTracks() {
  detector::TrainingSequence a;
  detector::Observation z;
  a.observations.push_back(z);  // invalid, every geometric cue NaN
  z.valid = true;
  z.floor_spread = 0.25;
  z.flow_spread = -1.5;
  z.parallax = 0.75;
  z.parallax_contrast = kNaN;
  z.floor_beyond = 0.125;
  z.floor_side_max = 1.0;
  z.top_height = 0.875;
  a.observations.push_back(z);
  a.labels = {0, 1};
  detector::TrainingSequence b;
  b.observations.push_back(z);
  b.labels = {1};
  return {a, b};
}

TEST(SequencesFile, RoundTripKeepsEveryValue) {
  const std::string text = FormatSequences(TwoTracks(), {7, 9});
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "{\"format\":\"monofrontier-sequence\",\"version\":2,\"track\":7,\"labels\":[0,1],"
            "\"steps\":[[0.0,0.0,0,null,null,null,null,null],[0.25,-1.5,1,0.75,null,0.125,1.0,0.875]]}");
  auto back = ParseSequences(text, "x.jsonl");
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), 2u);
  const detector::TrainingSequence& a = (*back)[0];
  ASSERT_EQ(a.observations.size(), 2u);
  EXPECT_EQ(a.labels, (std::vector<int>{0, 1}));
  EXPECT_FALSE(a.observations[0].valid);
  EXPECT_TRUE(std::isnan(a.observations[0].parallax));
  EXPECT_TRUE(a.observations[1].valid);
  EXPECT_EQ(a.observations[1].floor_spread, 0.25);
  EXPECT_EQ(a.observations[1].flow_spread, -1.5);
  EXPECT_EQ(a.observations[1].parallax, 0.75);
  EXPECT_TRUE(std::isnan(a.observations[1].parallax_contrast));
  EXPECT_EQ(a.observations[1].floor_beyond, 0.125);
  EXPECT_EQ(a.observations[1].floor_side_max, 1.0);
  EXPECT_EQ(a.observations[1].top_height, 0.875);
  EXPECT_TRUE(std::isnan(a.observations[0].top_height));
  EXPECT_EQ((*back)[1].labels, (std::vector<int>{1}));
  // Deterministic: formatting the parsed sequences gives the same bytes.
  EXPECT_EQ(FormatSequences(*back, {7, 9}), text);
}

// Files written before top_height (version 1, seven fields per step) are
// still read, the cue not measured; version 1 with eight fields is not.
TEST(SequencesFile, VersionOneFilesAreReadWithoutTopHeight) {
  auto v1 = ParseSequences(
      "{\"format\":\"monofrontier-sequence\",\"version\":1,\"track\":3,\"labels\":[1],"
      "\"steps\":[[0.25,-1.5,1,0.75,null,0.125,1.0]]}\n",
      "old.jsonl");
  ASSERT_TRUE(v1.ok()) << v1.error().message;
  ASSERT_EQ(v1->size(), 1u);
  const detector::Observation& z = (*v1)[0].observations[0];
  EXPECT_EQ(z.floor_side_max, 1.0);
  EXPECT_EQ(z.floor_beyond, 0.125);
  EXPECT_TRUE(std::isnan(z.top_height));
  auto wrong = ParseSequences(
      "{\"format\":\"monofrontier-sequence\",\"version\":1,\"labels\":[1],"
      "\"steps\":[[0.25,-1.5,1,0.75,null,0.125,1.0,0.5]]}\n",
      "old.jsonl");
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().message, "old.jsonl:1: steps[0]: expected an array of 7 values");
}

TEST(SequencesFile, MalformedLinesAreLocated) {
  const std::string good = FormatSequences(TwoTracks(), {});
  const auto error = [](const std::string& text) {
    auto r = ParseSequences(text, "s.jsonl");
    return r.ok() ? std::string("ok") : r.error().message;
  };
  EXPECT_EQ(error(good), "ok");
  EXPECT_EQ(error(good + "{\"format\":\"monofrontier-sequence\",\"version\":3}\n"),
            "s.jsonl:3: version: must be 1 or 2, got 3");
  EXPECT_EQ(error("\n{\"format\":\"other\"}\n"), "s.jsonl:2: format: must be \"monofrontier-sequence\", got \"other\"");
  EXPECT_EQ(error("{\"format\":\"monofrontier-sequence\",\"version\":1,\"labels\":[0,2],\"steps\":[]}"),
            "s.jsonl:1: labels[1]: must be 0 or 1, got 2");
  EXPECT_EQ(error("{\"format\":\"monofrontier-sequence\",\"version\":2,\"labels\":[0],"
                  "\"steps\":[[0,0,0,null,null,null,null]]}"),
            "s.jsonl:1: steps[0]: expected an array of 8 values");
  EXPECT_EQ(error("{\"format\":\"monofrontier-sequence\",\"version\":1,\"labels\":[0],"
                  "\"steps\":[[0,\"a\",0,null,null,null,null]]}"),
            "s.jsonl:1: steps[0][1]: expected a number or null");
  EXPECT_EQ(error("{\"format\":\"monofrontier-sequence\",\"version\":1,\"labels\":[0,1],"
                  "\"steps\":[[0,0,0,null,null,null,null]]}"),
            "s.jsonl:1: labels and steps differ in length (2 and 1)");
  EXPECT_EQ(error("{\"format\":\"monofrontier-sequence\",\"version\":1,\"labels\":[0],"
                  "\"steps\":[[null,0,1,null,null,null,null]]}"),
            "s.jsonl:1: steps[0]: a valid step needs both floor_spread and flow_spread");
  EXPECT_EQ(error("{\"format\":\"monofrontier-sequence\",\"version\":1,\"labels\":[0]}"),
            "s.jsonl:1: steps: missing (required) or not an array");
  EXPECT_EQ(error("{not json"), error("{not json"));  // stable
  EXPECT_EQ(error("{not json").rfind("s.jsonl:1: not JSON: ", 0), 0u);
}

TEST(SequencesFile, ReadNamesTheMissingFile) {
  auto r = ReadSequencesFile("/no/such/dir/x.jsonl");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/no/such/dir/x.jsonl"), std::string::npos);
}


// Sequences whose z1 is informative (frontier steps 0.2, others 0, noise
// 0.05) when `informative`, else independent of the state.
std::vector<detector::TrainingSequence> Draw(uint32_t seed, int count, int length,
                                             bool informative) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<detector::TrainingSequence> out;
  for (int i = 0; i < count; ++i) {
    detector::TrainingSequence s;
    const int state = i % 2;
    for (int t = 0; t < length; ++t) {
      detector::Observation z;
      z.valid = true;
      z.floor_spread = (informative && state == 1 ? 0.2 : 0.0) + 0.05 * noise(rng);
      z.flow_spread = noise(rng);
      s.observations.push_back(z);
      s.labels.push_back(state);
    }
    out.push_back(std::move(s));
  }
  return out;
}

detector::CrfFitOptions TwoCues() {
  detector::CrfFitOptions o;
  o.features = {"floor_spread", "flow_spread"};
  return o;
}

// train --sequences: the files are the runs (split by stem), and the fit is
// exactly FitCrf on the training runs' sequences.
TEST(TrainFromSequences, FitsTheTrainingFilesExactly) {
  testing::TempDir dir;
  std::vector<std::string> files;
  std::vector<detector::TrainingSequence> train_set;
  int train_files = 0;
  for (int run = 0; run < 12; ++run) {
    const std::string stem = "door_a" + std::to_string(run) + "_d2_s1";
    const auto seqs = Draw(100 + run, 6, 20, true);
    const std::string file = dir.File(stem + ".jsonl");
    ASSERT_TRUE(WriteFileAtomic(file, FormatSequences(seqs, {})).ok());
    files.push_back(file);
    if (!detector::IsValidationRun(stem, 0.25)) {
      ++train_files;
      // What the file holds, as read back (nlohmann writes round-trip doubles).
      auto back = ParseSequences(FormatSequences(seqs, {}), file);
      ASSERT_TRUE(back.ok());
      for (auto& s : *back) train_set.push_back(s);
    }
  }
  ASSERT_GT(train_files, 0);
  ASSERT_LT(train_files, 12);
  TrainingOptions o;
  o.sequence_files = files;
  o.fit = TwoCues();
  std::ostringstream log;
  auto r = TrainCrf(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->train_runs, train_files);
  EXPECT_EQ(r->validation_runs, 12 - train_files);
  EXPECT_EQ(r->train_tracks, 6 * train_files);
  detector::CrfFitOptions fit = TwoCues();
  fit.decision_threshold = o.detector.frontier_threshold;
  auto direct = detector::FitCrf(train_set, fit);
  ASSERT_TRUE(direct.ok());
  EXPECT_EQ(detector::CrfModelToString(r->report.model), detector::CrfModelToString(direct->model));
  // Fold 4 of 4 is the same split; the folds of 3 hold out every run once.
  TrainingOptions folded = o;
  folded.validation_folds = 4;
  folded.validation_fold = 4;
  auto f4 = TrainCrf(folded, log);
  ASSERT_TRUE(f4.ok()) << f4.error().message;
  EXPECT_EQ(detector::CrfModelToString(f4->report.model), detector::CrfModelToString(r->report.model));
  int held_out = 0;
  folded.validation_folds = 3;
  for (int k = 1; k <= 3; ++k) {
    folded.validation_fold = k;
    auto fk = TrainCrf(folded, log);
    if (fk.ok()) {
      held_out += fk->validation_runs;
    } else {
      // A fold holding every run leaves nothing to train on, and says so.
      EXPECT_NE(fk.error().message.find("(--validation-fold " + std::to_string(k) + "/3)"),
                std::string::npos)
          << fk.error().message;
      held_out += 12;
    }
  }
  EXPECT_EQ(held_out, 12);
  folded.validation_fold = 4;
  EXPECT_EQ(TrainCrf(folded, log).error().message,
            "train: --validation-fold must be K/N with 2 <= N <= 100 and 1 <= K <= N, got 4/3");
  // A malformed file stops the training, naming it.
  ASSERT_TRUE(WriteFileAtomic(files[0], "{}\n").ok());
  auto bad = TrainCrf(o, log);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message.rfind(files[0] + ":1: format: missing (required)", 0), 0u)
      << bad.error().message;
}

TEST(RunGroup, IsTheWorldAndTheSensorProfile) {
  EXPECT_EQ(RunGroup("corridor_a10_d2.5_s10002_sensor-kinect_v1"), "corridor (kinect_v1)");
  EXPECT_EQ(RunGroup("door_a0_d2_s10000"), "door");
  EXPECT_EQ(RunGroup("corridor_t_a5_d3_s1"), "corridor_t");
  EXPECT_EQ(RunGroup("desk_approach"), "desk_approach");  // no angle: its own group
  EXPECT_EQ(RunGroup("office_a30"), "office");
  EXPECT_EQ(RunGroup("office_a30_sensor-"), "office");
}

// The validation figures per group are the decisions of the fitted model on
// each group's runs, and they add up to the pooled ones.
TEST(TrainFromSequences, ValidationPerGroupOfRuns) {
  testing::TempDir dir;
  std::vector<std::string> files;
  std::map<std::string, std::vector<detector::TrainingSequence>> held_out;
  for (int run = 0; run < 16; ++run) {
    const std::string stem = (run % 2 ? "door_a" : "desk_a") + std::to_string(run) + "_d2_s1" +
                             (run % 4 == 3 ? "_sensor-kinect_v1" : "");
    const auto seqs = Draw(300 + run, 5, 20, true);
    const std::string file = dir.File(stem + ".jsonl");
    ASSERT_TRUE(WriteFileAtomic(file, FormatSequences(seqs, {})).ok());
    files.push_back(file);
    if (detector::IsValidationRun(stem, 0.25)) {
      auto back = ParseSequences(FormatSequences(seqs, {}), file);
      ASSERT_TRUE(back.ok());
      for (auto& q : *back) held_out[RunGroup(stem)].push_back(q);
    }
  }
  ASSERT_GE(held_out.size(), 2u);
  TrainingOptions o;
  o.sequence_files = files;
  o.fit = TwoCues();
  std::ostringstream log;
  auto r = TrainCrf(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->validation_by_group.size(), held_out.size());
  int negatives = 0, positives = 0, fp = 0, fn = 0;
  auto expected = held_out.begin();
  for (const auto& [group, decisions] : r->validation_by_group) {
    EXPECT_EQ(group, expected->first);
    const detector::TrackDecisions direct = detector::EvaluateDecisions(
        r->report.model, expected->second, o.detector.frontier_threshold);
    EXPECT_EQ(decisions.counts, direct.counts) << group;
    negatives += decisions.negatives();
    positives += decisions.positives();
    fp += decisions.false_positives();
    fn += decisions.false_negatives();
    ++expected;
  }
  EXPECT_EQ(negatives, r->validation.negatives());
  EXPECT_EQ(positives, r->validation.positives());
  EXPECT_EQ(fp, r->validation.false_positives());
  EXPECT_EQ(fn, r->validation.false_negatives());
}

// Track weighting: when short tracks carry the evidence and a few long ones
// are noise, weighing every track the same raises the informative cue's
// lambda; without it the long tracks' steps dominate the fit.
TEST(TrainFromSequences, TrackWeightingLetsShortTracksCount) {
  std::vector<detector::TrainingSequence> data = Draw(1, 100, 5, true);
  for (auto& s : Draw(2, 10, 200, false)) data.push_back(std::move(s));
  detector::CrfFitOptions plain = TwoCues(), weighted = TwoCues();
  weighted.track_weighting = true;
  auto a = detector::FitCrf(data, plain);
  auto b = detector::FitCrf(data, weighted);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_GT(b->model.features[0].lambda, 1.5 * a->model.features[0].lambda)
      << a->Brief() << "\n" << b->Brief();
}

}  // namespace
}  // namespace monofrontier::training
