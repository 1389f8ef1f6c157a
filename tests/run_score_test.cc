// Scoring of runs (scoring/run_score.h): Wilson intervals, per-track
// decisions and latency, per-frame counts, the run.json round trip with its
// error texts, and the aggregation into the paper's cells.
#include "scoring/run_score.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace monofrontier::scoring {
namespace {

using nlohmann::json;

TEST(WilsonInterval, MatchesTheClosedForm) {
  // k = 1, n = 10: centre (0.1 + 1.92/10)/(1 + 3.8415/10), textbook values.
  const auto [lo, hi] = WilsonInterval(1, 10);
  EXPECT_NEAR(lo, 0.017875, 1e-5);
  EXPECT_NEAR(hi, 0.404155, 1e-5);
  const auto [lo0, hi0] = WilsonInterval(0, 20);
  EXPECT_DOUBLE_EQ(lo0, 0.0);
  EXPECT_NEAR(hi0, 0.161125, 1e-5);
  const auto [lon, hin] = WilsonInterval(20, 20);
  EXPECT_NEAR(lon, 1.0 - 0.161125, 1e-5);
  EXPECT_DOUBLE_EQ(hin, 1.0);
}

TEST(WilsonInterval, EmptyDenominatorIsZeroZero) {
  const auto [lo, hi] = WilsonInterval(0, 0);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 0.0);
}

dataset::EdgeRecord Edge(int id, double u, bool frontier) {
  dataset::EdgeRecord e;
  e.id = id;
  e.kind = EdgeKind::kWallEnd;
  e.image_bottom = {u, 400};
  e.image_top = {u, 100};
  e.frontier = frontier;
  return e;
}

detector::LineSegment Line(double u) {
  detector::LineSegment l;
  l.bottom = {u, 390};
  l.top = {u, 110};
  return l;
}

// A track on edge 7 over frames 0..5; the edge becomes frontier at frame 2.
struct Fixture {
  TrackTruth truth{MatchOptions{}};
  detector::TrackHistory history;
  std::vector<double> path_m{0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  Fixture() {
    history.id = 3;
    for (int f = 0; f < 6; ++f) {
      truth.AddFrame(f, {3}, {Line(200.5)}, {Edge(7, 200, f >= 2)});
      history.frames.push_back(f);
    }
  }
};

TEST(ScoreTrack, DecisionsTruthAndLatency) {
  Fixture fx;
  fx.history.p_filtered = {0.2, 0.6, 0.4, 0.7, 0.8, 0.9};
  fx.history.p_smoothed = {0.3, 0.4, 0.6, 0.7, 0.8, 0.9};
  const TrackRecord r = ScoreTrack(fx.history, fx.truth, fx.path_m, 0.5);
  EXPECT_EQ(r.edge_id, 7);
  EXPECT_TRUE(r.truth);
  EXPECT_TRUE(r.filtering);
  EXPECT_TRUE(r.smoothing);  // 4 of 6 smoothed labels frontier
  // Filtered labels are frontier for good from frame 3 on: 3 frames, 0.3 m.
  ASSERT_TRUE(r.latency_frames.has_value());
  EXPECT_EQ(*r.latency_frames, 3);
  EXPECT_NEAR(*r.latency_m, 0.3, 1e-9);
  EXPECT_THAT(r.truth_at, ::testing::ElementsAre(0, 0, 1, 1, 1, 1));
  EXPECT_THAT(r.labels, ::testing::ElementsAre(0, 0, 1, 1, 1, 1));
  // Per frame, filtering: frame 1 is a false positive, frame 2 a false negative.
  EXPECT_EQ(r.frames_filtering.pos, 4);
  EXPECT_EQ(r.frames_filtering.neg, 2);
  EXPECT_EQ(r.frames_filtering.fp, 1);
  EXPECT_EQ(r.frames_filtering.fn, 1);
  EXPECT_EQ(r.frames_smoothing.fp, 0);
  EXPECT_EQ(r.frames_smoothing.fn, 0);
}

TEST(ScoreTrack, WrongDecisionHasNoLatencyAndSmoothingMajority) {
  Fixture fx;
  fx.history.p_filtered = {0.9, 0.9, 0.9, 0.9, 0.9, 0.4};
  fx.history.p_smoothed = {0.9, 0.9, 0.9, 0.4, 0.4, 0.4};  // 3 of 6: the last frame decides
  const TrackRecord r = ScoreTrack(fx.history, fx.truth, fx.path_m, 0.5);
  EXPECT_TRUE(r.truth);
  EXPECT_FALSE(r.filtering);
  EXPECT_FALSE(r.smoothing);
  EXPECT_FALSE(r.latency_frames.has_value());
  EXPECT_FALSE(r.latency_m.has_value());
}

TEST(ScoreTrack, LatencyCountsFromFirstSightOfTheEdge) {
  // Edge 7 visible (frontier) from frame 0; the track is born at frame 2.
  TrackTruth truth{MatchOptions{}};
  detector::TrackHistory h;
  h.id = 4;
  for (int f = 0; f < 6; ++f) {
    if (f >= 2) {
      truth.AddFrame(f, {4}, {Line(200)}, {Edge(7, 200, true)});
      h.frames.push_back(f);
    } else {
      truth.AddFrame(f, {}, {}, {Edge(7, 200, true)});
    }
  }
  h.p_filtered = {0.3, 0.6, 0.7, 0.8};
  h.p_smoothed = h.p_filtered;
  const TrackRecord r = ScoreTrack(h, truth, {0.0, 0.1, 0.2, 0.3, 0.4, 0.5}, 0.5);
  ASSERT_TRUE(r.latency_frames.has_value());
  EXPECT_EQ(*r.latency_frames, 3);  // settled at frame 3, first seen at frame 0
  EXPECT_NEAR(*r.latency_m, 0.3, 1e-9);
}

TEST(ScoreTrack, TruthIsTheLabelAtTheLastFrameNotEver) {
  // The edge is frontier first, then the opening is seen to close (e.g. the
  // space behind is seen): the track's truth is the last label.
  TrackTruth truth{MatchOptions{}};
  detector::TrackHistory h;
  h.id = 5;
  for (int f = 0; f < 4; ++f) {
    truth.AddFrame(f, {5}, {Line(300)}, {Edge(2, 300, f < 2)});
    h.frames.push_back(f);
  }
  h.p_filtered = {0.9, 0.9, 0.9, 0.9};
  h.p_smoothed = h.p_filtered;
  const TrackRecord r = ScoreTrack(h, truth, {}, 0.5);
  EXPECT_FALSE(r.truth);
  EXPECT_TRUE(r.filtering);  // a false positive
  EXPECT_THAT(r.truth_at, ::testing::ElementsAre(1, 1, 0, 0));
  EXPECT_EQ(r.frames_filtering.fp, 2);
  EXPECT_EQ(r.frames_filtering.pos, 2);
}

TEST(ScoreTrack, UnmatchedTrackIsNegative) {
  TrackTruth truth{MatchOptions{}};
  detector::TrackHistory h;
  h.id = 9;
  h.frames = {4, 5};
  h.p_filtered = {0.7, 0.8};
  h.p_smoothed = {0.7, 0.8};
  truth.AddFrame(4, {9}, {Line(50)}, {Edge(1, 300, true)});  // 250 px away: no match
  const TrackRecord r = ScoreTrack(h, truth, {}, 0.5);
  EXPECT_EQ(r.edge_id, -1);
  EXPECT_FALSE(r.truth);
  EXPECT_TRUE(r.filtering);  // a spurious line called frontier: a false positive
  EXPECT_THAT(r.truth_at, ::testing::ElementsAre(-1, -1));
  EXPECT_EQ(r.frames_filtering.fp, 2);
}

RunRecord MakeRun(const std::string& name, const std::string& type, double angle,
                  std::vector<std::pair<bool, bool>> truth_decision) {
  RunRecord run;
  run.name = name;
  run.frontier_type = type;
  run.angle_deg = angle;
  run.distance_m = 2.0;
  run.seed = 5;
  run.frames = 10;
  run.fps = 30;
  run.world = "w";
  run.topdown = "topdown.png";
  MethodRecord m;
  m.name = "crf";
  int id = 1;
  for (const auto& [truth, decision] : truth_decision) {
    TrackRecord t;
    t.id = id++;
    t.truth = truth;
    t.filtering = decision;
    t.smoothing = decision;
    t.frames = {0, 1};
    t.p_filtered = {0.5, decision ? 0.9 : 0.1};
    t.p_smoothed = t.p_filtered;
    t.labels = {truth, truth};
    t.truth_at = {truth, truth};
    t.frames_filtering = {truth ? 2 : 0, truth ? 0 : 2, truth ? 0 : 1 + decision,
                          truth ? 1 - decision : 0};
    t.frames_smoothing = t.frames_filtering;
    if (truth && decision) {
      t.latency_frames = 1;
      t.latency_m = 0.25;
    }
    m.tracks.push_back(t);
  }
  m.lines_visible = 10;
  m.lines_matched = 4;
  m.floor_intersection = 30;
  m.floor_union = 40;
  run.methods.push_back(m);
  return run;
}

TEST(RunRecordJson, RoundTripIsExact) {
  RunRecord run = MakeRun("paper/door_a10_d2_s1", "door", 10, {{true, true}, {false, true}});
  run.overlays = {{3, "overlay_0003.jpg"}};
  const json j = RunRecordToJson(run);
  auto back = RunRecordFromJson(j, "run.json");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(RunRecordToJson(*back).dump(), j.dump());
}

TEST(RunRecordJson, SparseMapEdgesRoundTrip) {
  RunRecord run = MakeRun("paper/desk_a0_d3_s2", "desk", 0, {});
  MethodRecord m;
  m.name = "sparse_map";
  m.edges = {{3, EdgeKind::kDeskEdge, true, false, 40}, {8, EdgeKind::kDoorJamb, false, true, 12}};
  m.frontier_cells = 120;
  m.frontier_cells_into_walls = 30;
  m.true_frontier_edges = 1;
  m.missed_unseen_floor = 1;
  m.map_points = 77;
  m.map_points_walls = 20;
  m.map_points_floor = 50;
  m.ms_per_frame = 2.5;
  run.methods.push_back(m);
  run.sparse_map_image = "sparse_map.png";
  const json j = RunRecordToJson(run);
  auto back = RunRecordFromJson(j, "run.json");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(RunRecordToJson(*back).dump(), j.dump());
  const json r = AggregateResults({*back}, ResultsMeta{});
  ASSERT_EQ(r["methods"].size(), 3u);  // crf filtering, crf smoothing, sparse_map map
  const json& map = r["methods"][2];
  EXPECT_EQ(map["mode"], "map");
  EXPECT_EQ(map["totals"]["fp"], 1);
  EXPECT_EQ(map["totals"]["fn"], 1);
  EXPECT_DOUBLE_EQ(map["totals"]["into_walls_rate"].get<double>(), 0.25);
  EXPECT_EQ(r["sparse_map"]["missed_unseen_floor"], 1);
  EXPECT_EQ(r["sparse_map"]["map_points_walls"], 20);
  EXPECT_DOUBLE_EQ(map["ms_per_frame"].get<double>(), 2.5);
}

TEST(RunRecordJson, ErrorsNameTheFileAndTheField) {
  json j = RunRecordToJson(MakeRun("a/b", "door", 0, {{true, true}}));
  j["methods"][0]["tracks"][0]["id"] = "three";
  auto r = RunRecordFromJson(j, "out/runs/a/b/run.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            "out/runs/a/b/run.json: methods[0].tracks[0].id: expected an integer, got \"three\"");
  j = RunRecordToJson(MakeRun("a/b", "door", 0, {{true, true}}));
  j.erase("frames");
  r = RunRecordFromJson(j, "run.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "run.json: frames: missing (required)");
  j = RunRecordToJson(MakeRun("a/b", "door", 0, {{true, true}}));
  j["methods"][0]["tracks"][0]["frame_counts"]["smoothing"] = {1, 2};
  r = RunRecordFromJson(j, "run.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            "run.json: methods[0].tracks[0].frame_counts.smoothing: expected 4 counts");
  j = RunRecordToJson(MakeRun("a/b", "door", 0, {{true, true}}));
  j["methods"][0]["tracks"][0]["edge_kind"] = "wall_edn";
  r = RunRecordFromJson(j, "run.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            "run.json: methods[0].tracks[0].edge_kind: unknown edge kind \"wall_edn\"");
}

// results.json has one definition: what AggregateResults writes reads back
// (ResultsFromJson, the report's reader) and writes again to the same JSON.
TEST(ResultsJson, RoundTripIsExact) {
  RunRecord sparse = MakeRun("paper/desk_a0_d3_s2", "desk", 0, {{true, false}});
  MethodRecord m;
  m.name = "sparse_map";
  m.edges = {{3, EdgeKind::kDeskEdge, true, false, 40}};
  m.frontier_cells = 10;
  m.frontier_cells_into_walls = 2;
  sparse.methods.push_back(m);
  const std::vector<RunRecord> runs = {
      MakeRun("paper/door_a10_d2_s1", "door", 10, {{true, true}, {false, true}}), sparse};
  ResultsMeta meta;
  meta.suite = "paper";
  meta.methods = {"crf", "sparse_map"};
  const json written = AggregateResults(runs, meta);
  const Result<Results> read = ResultsFromJson(written);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(json(*read).dump(), written.dump());
  EXPECT_EQ(ResultsFromJson(json::array()).error().message, "expected a JSON object");
  json bad = written;
  bad["methods"][0]["cells"][0]["fp"] = 99;
  EXPECT_EQ(ResultsFromJson(bad).error().message,
            "methods[0].cells[0].fp: must be <= tracks_neg = 1, got 99");
}

TEST(AggregateResults, CellsInPaperOrderWithRatesAndIntervals) {
  std::vector<RunRecord> runs = {
      MakeRun("s/desk_a0", "desk", 0, {{true, true}}),
      MakeRun("s/door_a10", "door", 10, {{true, false}, {false, false}, {false, true}}),
      MakeRun("s/door_a0", "door", 0, {{false, false}}),
      MakeRun("s/corridor_a0", "corridor", 0, {{true, true}, {false, false}}),
  };
  ResultsMeta meta;
  meta.suite = "s";
  const json r = AggregateResults(runs, meta);
  ASSERT_EQ(r["methods"].size(), 2u);
  EXPECT_EQ(r["methods"][0]["mode"], "filtering");
  EXPECT_EQ(r["methods"][1]["mode"], "smoothing");
  const json& cells = r["methods"][0]["cells"];
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_EQ(cells[0]["frontier_type"], "corridor");
  EXPECT_EQ(cells[1]["frontier_type"], "door");
  EXPECT_EQ(cells[1]["angle_deg"], 0.0);
  EXPECT_EQ(cells[2]["angle_deg"], 10.0);
  EXPECT_EQ(cells[3]["frontier_type"], "desk");
  const json& door10 = cells[2];
  EXPECT_EQ(door10["tracks_pos"], 1);
  EXPECT_EQ(door10["tracks_neg"], 2);
  EXPECT_EQ(door10["fp"], 1);
  EXPECT_EQ(door10["fn"], 1);
  EXPECT_DOUBLE_EQ(door10["fp_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(door10["fn_rate"].get<double>(), 1.0);
  EXPECT_NEAR(door10["fp_ci95"][0].get<double>(), WilsonInterval(1, 2).first, 1e-9);
  EXPECT_TRUE(door10["latency_m_median"].is_null());
  EXPECT_DOUBLE_EQ(door10["line_recall"].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(door10["floor_iou"].get<double>(), 0.75);
  const json& totals = r["methods"][0]["totals"];
  EXPECT_EQ(totals["runs"], 4);
  EXPECT_EQ(totals["tracks_pos"], 3);
  EXPECT_EQ(totals["tracks_neg"], 4);
  EXPECT_DOUBLE_EQ(totals["latency_m_median"].get<double>(), 0.25);
  // Runs are listed by name whatever the input order.
  EXPECT_EQ(r["runs"][0]["name"], "s/corridor_a0");
  EXPECT_EQ(r["runs"][0]["dir"], "runs/s/corridor_a0");
}

TEST(AggregateResults, NoRunsGivesEmptyMethods) {
  const json r = AggregateResults({}, ResultsMeta{});
  EXPECT_TRUE(r["runs"].empty());
  EXPECT_TRUE(r["methods"].empty());
  EXPECT_EQ(r["timing"]["frames"], 0);
}

TEST(StripSeries, KeepsTheAggregate) {
  RunRecord run = MakeRun("s/x", "door", 0, {{true, true}, {false, true}});
  const json before = AggregateResults({run}, ResultsMeta{});
  StripSeries(&run);
  EXPECT_TRUE(run.methods[0].tracks[0].p_filtered.empty());
  EXPECT_EQ(AggregateResults({run}, ResultsMeta{}).dump(), before.dump());
}

}  // namespace
}  // namespace monofrontier::scoring

namespace monofrontier::scoring {
namespace {

TEST(CueHistogram, AucOfSeparatedEqualAndReversedCues) {
  CueHistogram h;
  h.name = "z";
  EXPECT_EQ(h.Auc(), 0.5);  // empty
  for (int i = 0; i < 10; ++i) {
    h.Add(0.5 + 0.01 * i, true);
    h.Add(-0.5 - 0.01 * i, false);
  }
  EXPECT_DOUBLE_EQ(h.Auc(), 1.0);
  EXPECT_EQ(h.Steps(), 20);
  CueHistogram reversed = h;
  std::swap(reversed.pos, reversed.neg);
  EXPECT_DOUBLE_EQ(reversed.Auc(), 0.0);
  // The same values for both classes: ties count half.
  CueHistogram same;
  for (double v : {-0.3, 0.1, 0.7}) {
    same.Add(v, true);
    same.Add(v, false);
  }
  EXPECT_DOUBLE_EQ(same.Auc(), 0.5);
  // Out of range values fall in the end bins; NaN is not counted.
  CueHistogram clamp;
  clamp.Add(-50.0, false);
  clamp.Add(50.0, true);
  clamp.Add(std::nan(""), true);
  EXPECT_DOUBLE_EQ(clamp.Auc(), 1.0);
  EXPECT_EQ(clamp.Steps(), 2);
}

// A re-identified track has a gap in its frames: its purity counts the
// frames it has, whether the record still holds its series (`score`) or has
// been stripped to bound memory (the harness), so both give the same figure.
// A door run "r" holding one method without tracks.
RunRecord DoorRunOf(const std::string& method) {
  RunRecord run;
  run.name = "r";
  run.frontier_type = "door";
  MethodRecord m;
  m.name = method;
  run.methods.push_back(m);
  return run;
}

TEST(RunRecordJson, PurityOfATrackWithAGapIsTheSameStripped) {
  RunRecord run = DoorRunOf("crf");
  TrackRecord t;
  t.id = 1;
  t.frames = {0, 1, 2, 6, 7};  // lost after frame 2, re-identified at 6
  t.first_frame = 0;
  t.last_frame = 7;
  t.truth_at = {1, 1, 1, 1, 1};
  t.labels = {1, 1, 1, 1, 1};
  t.p_filtered = t.p_smoothed = {0.5, 0.5, 0.5, 0.5, 0.5};
  t.matched_frames = 4;
  t.truth = true;
  run.methods[0].tracks.push_back(t);
  RunRecord stripped = run;
  StripSeries(&stripped);
  EXPECT_TRUE(stripped.methods[0].tracks[0].frames.empty());
  EXPECT_EQ(stripped.methods[0].tracks[0].frame_count, 5);
  const nlohmann::json whole = AggregateResults({run}, ResultsMeta{});
  const nlohmann::json thin = AggregateResults({stripped}, ResultsMeta{});
  EXPECT_EQ(whole["methods"][0]["totals"]["track_purity"], 0.8);
  EXPECT_EQ(thin["methods"][0]["totals"]["track_purity"], 0.8);
}

TEST(RunRecordJson, CueHistogramsAlternativeLabelsAndPurityRoundTrip) {
  RunRecord run = DoorRunOf("crf_oracle_all");
  MethodRecord& m = run.methods[0];
  CueHistogram c;
  c.name = "floor_spread";
  c.Add(0.25, true);
  c.Add(-0.25, false);
  m.cues.push_back(c);
  TrackRecord t;
  t.id = 3;
  t.first_frame = 0;
  t.last_frame = 3;
  t.truth = true;
  t.truth_alt = false;
  t.matched_frames = 3;
  t.filtering = true;
  m.tracks.push_back(t);
  m.edge_continuity = {0.25, 1.0, 0.5};
  auto back = RunRecordFromJson(RunRecordToJson(run), "run.json");
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->methods[0].cues.size(), 1u);
  EXPECT_EQ(back->methods[0].cues[0].pos, c.pos);
  EXPECT_EQ(back->methods[0].cues[0].neg, c.neg);
  EXPECT_FALSE(back->methods[0].tracks[0].truth_alt);
  EXPECT_EQ(back->methods[0].tracks[0].matched_frames, 3);
  // Pooled into results.json: AUC, purity 3/4, and the other version's
  // labels (the one track is a false positive there).
  const nlohmann::json results = AggregateResults({*back}, ResultsMeta{});
  const nlohmann::json& method = results["methods"][0];
  EXPECT_EQ(method["cue_auc"]["floor_spread"]["auc"], 1.0);
  EXPECT_EQ(method["cue_auc"]["floor_spread"]["steps"], 2);
  EXPECT_EQ(method["totals"]["track_purity"], 0.75);
  EXPECT_EQ(back->methods[0].edge_continuity, (std::vector<double>{0.25, 1.0, 0.5}));
  EXPECT_EQ(method["totals"]["continuity_median"], 0.5);
  EXPECT_EQ(method["totals"]["continuity_edges"], 3);
  EXPECT_EQ(method["totals"]["alt_labels"]["fp"], 1);
  EXPECT_EQ(method["totals"]["alt_labels"]["labels_differ"], 1);
  EXPECT_EQ(results["oracle_labels"]["version"], 2);
  // A histogram of the wrong size is refused with its place.
  nlohmann::json j = RunRecordToJson(run);
  j["methods"][0]["cues"][0]["pos"] = {1, 2};
  auto bad = RunRecordFromJson(j, "run.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "run.json: methods[0].cues[0]: expected 400 counts in pos and neg and hi > lo");
}

}  // namespace
}  // namespace monofrontier::scoring
