// libFuzzer target: tracks.jsonl, the file an external method hands the
// harness (scoring/tracks_file.h). The input is read as the tracks of a
// 24-frame, 640 x 480 dataset (the real-footage dataset's size, which the
// seeds come from) and, when it reads, scored as the harness scores it
// against three oracle edges per frame.

#include <map>
#include <vector>

#include "dataset/dataset.h"
#include "fuzz/fuzz_util.h"
#include "scoring/track_scorer.h"
#include "scoring/tracks_file.h"

namespace {

constexpr int kFrames = 24;

// Three vertical edges per frame, 200 px apart, the middle one a frontier.
std::vector<std::vector<monofrontier::dataset::EdgeRecord>> Edges() {
  std::vector<std::vector<monofrontier::dataset::EdgeRecord>> edges(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    for (int k = 0; k < 3; ++k) {
      monofrontier::dataset::EdgeRecord e;
      e.id = k;
      e.image_bottom = {120.0 + 200.0 * k + f, 400.0};
      e.image_top = {120.0 + 200.0 * k + f, 100.0};
      e.frontier = k == 1;
      e.frontier_alt = k != 0;
      e.distance_m = 2.0 + 0.1 * f;
      edges[f].push_back(e);
    }
  }
  return edges;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = monofrontier::fuzz;
  namespace scoring = monofrontier::scoring;
  static const auto kEdges = Edges();
  static const std::vector<double> kPath = [] {
    std::vector<double> path(kFrames);
    for (int f = 0; f < kFrames; ++f) path[f] = 0.05 * f;
    return path;
  }();
  const std::string path = fz::WriteScratch("tracks.jsonl", fz::Text(data, size));
  const auto tracks = scoring::ReadTracksFile(path, kFrames);
  if (!tracks.ok()) return 0;
  std::map<int, monofrontier::EdgeKind> kinds;
  for (int k = 0; k < 3; ++k) kinds[k] = monofrontier::EdgeKind::kConvexCorner;
  (void)scoring::ScoreTracksFile(*tracks, kEdges, kPath, kinds, scoring::MatchOptionsForWidth(640),
                                 "fuzz");
  return 0;
}
