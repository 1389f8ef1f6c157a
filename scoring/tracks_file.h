#pragma once

// tracks.jsonl, the track file a frontier detector hands the harness
// (DESIGN §5.9): `monofrontier detect` writes it, external methods write it,
// `monofrontier score` and the harness read it. One JSON object per line:
//
//   line 1, the header:
//     {"format": "monofrontier-tracks", "version": 1}
//   a frame line, one per live track per frame (any order of frames; within
//   a frame, the order the detector lists its tracks):
//     {"frame": 12, "id": 3, "line": [[x_bottom, y_bottom], [x_top, y_top]],
//      "p": 0.71, "label": "frontier", "detected": true,
//      "timestamp": 0.8, "cues": {"floor_spread": 0.1, ...}, "z1": .., "z2": .., "valid": ..}
//   a track line, one per track the detector reports (when it ends):
//     {"track": 3, "frames": [10, 11, 12], "p_filtered": [...], "p_smoothed": [...]}
//
// Fields (required unless marked optional):
//   frame       integer, 0-based index into the dataset's frames (rgb.txt order)
//   id          integer, the track's id; unique for the whole file
//   line        the track's image line at that frame, pixels, bottom end first
//   p           P(frontier) at that frame, in [0, 1] (null: not known)
//   label       optional, "frontier" or "non_frontier" (informational: the
//               scoring decides p >= 0.5)
//   detected    optional, default true: a line was detected at this frame
//               (false: the tracker coasted); line recall counts detected lines
//   timestamp   optional, seconds (informational)
//   cues        optional, named cue values (detector::ObservationCues()
//               names; null = not measured): their per-step AUC is reported
//   z1, z2, valid  optional, informational (the shipped detector's cues)
//   track       integer, the id of the reported track
//   frames      increasing frame indices of the track's steps
//   p_filtered  P(frontier) per step (online filtering); the last one is the
//               track's decision
//   p_smoothed  optional, P(frontier) per step given the whole track
//               (default: p_filtered)
// Frame lines of a track that has no track line (too short to report) take
// part in matching and line recall but are not scored as tracks.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/edge_kind.h"
#include "core/status.h"
#include "dataset/dataset.h"
#include "detector/detector.h"
#include "detector/observations.h"
#include "scoring/run_score.h"
#include "scoring/track_scorer.h"

namespace monofrontier::scoring {

inline constexpr const char* kTracksFormat = "monofrontier-tracks";
inline constexpr int kTracksVersion = 1;
// P(frontier) at or above which a track label is frontier.
inline constexpr double kTracksFrontierThreshold = 0.5;

// The writer's lines (without the newline).
nlohmann::json TracksHeaderJson();
nlohmann::json FrameTrackJson(int frame, double timestamp, const detector::TrackState& track);
nlohmann::json EndedTrackJson(const detector::TrackHistory& history);

struct TracksFile {
  // Per frame (as many as the dataset has), the live tracks in file order.
  std::vector<std::vector<FrameTrack>> frames;
  // Cue values of (track id, frame), for the frame lines that carry "cues".
  std::map<std::pair<int, int>, detector::CueVector> cues;
  // The track lines, in file order.
  std::vector<detector::TrackHistory> tracks;
};

// Reads `path` for a dataset of `frames` frames. Every error names the file
// and the line: "<path>:<line>: <field>: <what>", e.g.
//   "out/tracks.jsonl:7: frame: 120 is out of range: the dataset has 61 frames (0..60)"
//   "out/tracks.jsonl:1: version: unknown tracks.jsonl version 2 (this monofrontier reads version 1)"
Result<TracksFile> ReadTracksFile(const std::string& path, int frames);

// Scores the tracks of a file like a built-in track method: `edges[f]` and
// `path_m[f]` are frame f's visible oracle edges and metres driven.
MethodRecord ScoreTracksFile(const TracksFile& file,
                             const std::vector<std::vector<dataset::EdgeRecord>>& edges,
                             const std::vector<double>& path_m, std::map<int, EdgeKind> kinds,
                             const MatchOptions& match, const std::string& name);

}  // namespace monofrontier::scoring
