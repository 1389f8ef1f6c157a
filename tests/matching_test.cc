#include "scoring/matching.h"

#include <gtest/gtest.h>

namespace monofrontier::scoring {
namespace {

detector::LineSegment Line(double u_bottom, double v_bottom, double u_top, double v_top) {
  detector::LineSegment l;
  l.bottom = {u_bottom, v_bottom};
  l.top = {u_top, v_top};
  return l;
}

dataset::EdgeRecord Edge(int id, double u, double v_bottom, double v_top, bool frontier) {
  dataset::EdgeRecord e;
  e.id = id;
  e.image_bottom = {u, v_bottom};
  e.image_top = {u, v_top};
  e.frontier = frontier;
  return e;
}

TEST(CompareLines, ParallelOffsetAndOverlap) {
  const LineDistance d = CompareLines(Line(105, 400, 105, 200), {100, 300}, {100, 0});
  EXPECT_DOUBLE_EQ(d.horizontal_px, 5.0);
  EXPECT_DOUBLE_EQ(d.overlap, 0.5);  // rows 200..300 of the 200-row detector line
  // Crossing lines: mean |du| over the overlap, exact for a sign change.
  const LineDistance x = CompareLines(Line(110, 400, 90, 200), {100, 400}, {100, 200});
  EXPECT_DOUBLE_EQ(x.horizontal_px, 5.0);
  // Degenerate: no vertical overlap.
  EXPECT_TRUE(std::isinf(CompareLines(Line(100, 100, 100, 50), {100, 400}, {100, 200}).horizontal_px));
}

TEST(MatchLines, OneToOneWithinThresholds) {
  const std::vector<detector::LineSegment> lines = {Line(100, 400, 100, 200), Line(103, 400, 103, 200),
                                                    Line(300, 400, 300, 390)};
  const std::vector<dataset::EdgeRecord> edges = {Edge(7, 101, 420, 150, true),
                                                  Edge(9, 300, 420, 150, false)};
  const std::vector<int> m = MatchLines(lines, edges, MatchOptions{});
  EXPECT_EQ(m[0], 0);   // nearest wins edge 7
  EXPECT_EQ(m[1], -1);  // edge 7 taken: one-to-one
  EXPECT_EQ(m[2], 1);   // short line inside the edge: overlap 100 % of the shorter
  MatchOptions tight;
  tight.max_horizontal_px = 0.5;
  EXPECT_EQ(MatchLines(lines, edges, tight)[0], -1);
}

TEST(TrackTruth, MostOftenMatchedEdgeAndLastLabel) {
  TrackTruth truth(MatchOptions{});
  const std::vector<int> ids = {1};
  for (int f = 0; f < 5; ++f) {
    // Frames 0-3 the track sits on edge 7 (non-frontier until frame 2, then
    // frontier); frame 4 on edge 9.
    const bool on7 = f < 4;
    truth.AddFrame(f, ids, {Line(on7 ? 100 : 300, 400, on7 ? 100 : 300, 200)},
                   {Edge(7, 100, 400, 200, f >= 2), Edge(9, 300, 400, 200, false)});
  }
  const TrackTruth::Truth t = truth.Get(1, 4);
  EXPECT_EQ(t.edge_id, 7);
  EXPECT_EQ(t.matched_frames, 4);
  EXPECT_TRUE(t.frontier);
  EXPECT_EQ(truth.Labels(1, {0, 1, 2, 3, 4}), (std::vector<int>{0, 0, 1, 1, 1}));
  // A track that never matched is a negative.
  EXPECT_EQ(truth.Get(42, 4).edge_id, -1);
  EXPECT_FALSE(truth.Get(42, 4).frontier);
  EXPECT_EQ(truth.Labels(42, {0, 1}), (std::vector<int>{0, 0}));
}

TEST(MatchOptions, CheckMessages) {
  MatchOptions o;
  o.max_horizontal_px = 0;
  EXPECT_EQ(o.Check().error().message, "match.max_horizontal_px: must be > 0 pixels, got 0");
  o = MatchOptions{};
  o.min_overlap = 1.5;
  EXPECT_EQ(o.Check().error().message, "match.min_overlap: must be in (0, 1], got 1.5");
}

}  // namespace
}  // namespace monofrontier::scoring
