// tracks.jsonl (scoring/tracks_file.h, DESIGN §5.9): the reader's located
// errors, scoring a file like a built-in method, and `monofrontier score`.
#include "scoring/tracks_file.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "core/files.h"
#include "dataset/dataset.h"
#include "tests/test_util.h"
#include "tools/score_command.h"

namespace monofrontier::scoring {
namespace {

const char* kHeader = "{\"format\": \"monofrontier-tracks\", \"version\": 1}\n";

std::string Write(const testing::TempDir& dir, const std::string& text) {
  const std::string path = dir.File("tracks.jsonl");
  EXPECT_TRUE(WriteFileAtomic(path, text).ok());
  return path;
}

// Frame lines of track 1 at frames 0..2 on a vertical line x = 100, then its track line.
std::string OneTrack(double p) {
  std::string text = kHeader;
  for (int f = 0; f < 3; ++f) {
    text += "{\"frame\": " + std::to_string(f) +
            ", \"id\": 1, \"line\": [[100, 400], [100, 200]], \"p\": " + std::to_string(p) + "}\n";
  }
  text += "{\"track\": 1, \"frames\": [0, 1, 2], \"p_filtered\": [" + std::to_string(p) + ", " +
          std::to_string(p) + ", " + std::to_string(p) + "]}\n";
  return text;
}

TEST(TracksFile, ReadsFrameAndTrackLines) {
  testing::TempDir dir;
  auto file = ReadTracksFile(Write(dir, OneTrack(0.75)), 3);
  ASSERT_TRUE(file.ok()) << file.error().message;
  ASSERT_EQ(file->frames.size(), 3u);
  ASSERT_EQ(file->frames[2].size(), 1u);
  EXPECT_EQ(file->frames[2][0].id, 1);
  EXPECT_TRUE(file->frames[2][0].detected);  // the default
  EXPECT_EQ(file->frames[2][0].line.bottom, Eigen::Vector2d(100, 400));
  ASSERT_EQ(file->tracks.size(), 1u);
  EXPECT_EQ(file->tracks[0].p_smoothed, file->tracks[0].p_filtered);  // the default
  EXPECT_TRUE(file->cues.empty());
}

TEST(TracksFile, WriterLinesReadBack) {
  testing::TempDir dir;
  detector::TrackState t;
  t.id = 7;
  t.line.bottom = {10.5, 300};
  t.line.top = {11, 100.25};
  t.p_frontier = 0.25;
  t.detected = false;
  t.observation.floor_spread = 0.125;
  t.observation.valid = true;
  detector::TrackHistory h;
  h.id = 7;
  h.frames = {1};
  h.p_filtered = {0.25};
  h.p_smoothed = {0.5};
  const std::string text = TracksHeaderJson().dump() + "\n" + FrameTrackJson(1, 0.066667, t).dump() +
                           "\n" + EndedTrackJson(h).dump() + "\n";
  auto file = ReadTracksFile(Write(dir, text), 2);
  ASSERT_TRUE(file.ok()) << file.error().message;
  ASSERT_EQ(file->frames[1].size(), 1u);
  EXPECT_FALSE(file->frames[1][0].detected);
  EXPECT_EQ(file->frames[1][0].line.top, Eigen::Vector2d(11, 100.25));
  ASSERT_EQ(file->cues.count({7, 1}), 1u);
  EXPECT_EQ(file->cues.at({7, 1})[0], 0.125);  // floor_spread, the first cue
  EXPECT_EQ(file->tracks[0].p_smoothed, std::vector<double>{0.5});
}

TEST(TracksFile, EveryErrorNamesTheFileAndLine) {
  testing::TempDir dir;
  const std::string path = dir.File("tracks.jsonl");
  auto error = [&](const std::string& text, int frames = 3) {
    Write(dir, text);
    auto r = ReadTracksFile(path, frames);
    return r.ok() ? std::string("no error") : r.error().message;
  };
  EXPECT_EQ(error(""), path + ": empty; expected the header line {\"format\": "
                              "\"monofrontier-tracks\", \"version\": 1} first");
  EXPECT_EQ(error("{\"frame\": 0}\n"),
            path + ":1: expected the header line {\"format\": \"monofrontier-tracks\", "
                   "\"version\": 1} first");
  EXPECT_EQ(error("{\"format\": \"monofrontier-tracks\", \"version\": 2}\n"),
            path + ":1: version: unknown tracks.jsonl version 2 (this monofrontier reads "
                   "version 1)");
  EXPECT_EQ(error(std::string(kHeader) + "\n{\"frame\": 0, \"id\": 1,\n"),
            path + ":3: not valid JSON");
  EXPECT_EQ(error(std::string(kHeader) +
                  "{\"frame\": 3, \"id\": 1, \"line\": [[1, 2], [1, 1]], \"p\": 0.5}\n"),
            path + ":2: frame: 3 is out of range: the dataset has 3 frames (0..2)");
  EXPECT_EQ(error(std::string(kHeader) + "{\"frame\": 0, \"id\": 1, \"line\": [[1, 2], [1, 1]]}\n"),
            path + ":2: p: missing (required)");
  EXPECT_EQ(error(std::string(kHeader) +
                  "{\"frame\": 0, \"id\": 1, \"line\": [[1, 2]], \"p\": 0.5}\n"),
            path + ":2: line: expected [[x_bottom, y_bottom], [x_top, y_top]]");
  EXPECT_EQ(error(std::string(kHeader) +
                  "{\"frame\": 0, \"id\": 1, \"line\": [[1, 2], [1, 1]], \"p\": 1.5}\n"),
            path + ":2: p: must be within [0, 1] or null, got 1.5");
  EXPECT_EQ(error(std::string(kHeader) +
                  "{\"frame\": 0, \"id\": \"a\", \"line\": [[1, 2], [1, 1]], \"p\": 1}\n"),
            path + ":2: id: expected an integer, got \"a\"");
  EXPECT_EQ(error(std::string(kHeader) + "{\"track\": 1, \"frames\": [0, 5], \"p_filtered\": [1, 1]}\n"),
            path + ":2: frames[1]: 5 is out of range: the dataset has 3 frames (0..2)");
  EXPECT_EQ(error(std::string(kHeader) + "{\"track\": 1, \"frames\": [1, 1], \"p_filtered\": [1, 1]}\n"),
            path + ":2: frames[1]: must be greater than the previous frame (1), got 1");
  EXPECT_EQ(error(std::string(kHeader) + "{\"track\": 1, \"frames\": [0, 1], \"p_filtered\": [1]}\n"),
            path + ":2: p_filtered: has 1 values for 2 frames");
  EXPECT_EQ(error(std::string(kHeader) + "{\"track\": 1, \"frames\": [0], \"p_filtered\": [1]}\n" +
                  "{\"track\": 1, \"frames\": [1], \"p_filtered\": [1]}\n"),
            path + ":3: track: 1 is listed twice (first on line 2)");
  EXPECT_EQ(error(std::string(kHeader) + "{\"id\": 1}\n"),
            path + ":2: expected a frame line (with \"frame\") or a track line (with \"track\")");
  EXPECT_EQ(ReadTracksFile(dir.File("none.jsonl"), 3).error().message,
            "cannot read " + dir.File("none.jsonl") + ": No such file or directory");
}

dataset::EdgeRecord Edge(int id, bool frontier) {
  dataset::EdgeRecord e;
  e.id = id;
  e.kind = EdgeKind::kConvexCorner;
  e.image_bottom = {102, 420};
  e.image_top = {102, 180};
  e.frontier = frontier;
  e.frontier_alt = frontier;
  return e;
}

TEST(ScoreTracksFile, ScoresLikeABuiltInTrackMethod) {
  testing::TempDir dir;
  const std::vector<std::vector<dataset::EdgeRecord>> edges(3, {Edge(5, true)});
  for (const double p : {0.75, 0.25}) {
    auto file = ReadTracksFile(Write(dir, OneTrack(p)), 3);
    ASSERT_TRUE(file.ok()) << file.error().message;
    const MethodRecord m = ScoreTracksFile(*file, edges, {0.0, 0.1, 0.2},
                                           {{5, EdgeKind::kConvexCorner}}, MatchOptionsForWidth(640),
                                           "mine");
    EXPECT_EQ(m.name, "mine");
    ASSERT_EQ(m.tracks.size(), 1u);
    const TrackRecord& t = m.tracks[0];
    EXPECT_EQ(t.edge_id, 5);
    EXPECT_TRUE(t.truth);
    EXPECT_EQ(t.filtering, p >= 0.5);
    EXPECT_EQ(t.matched_frames, 3);
    EXPECT_EQ(m.lines_visible, 3);  // 240 px tall, in every frame
    EXPECT_EQ(m.lines_matched, 3);
    if (p >= 0.5) {
      EXPECT_EQ(t.latency_frames, 0);
    }
  }
}

// A hand-made exported run: calibration, frames, odometry, ground truth, edges.
std::string MakeDataset(const testing::TempDir& dir) {
  const std::string root = dir.File("runs/mine");
  std::filesystem::create_directories(root);
  dataset::Calibration c;
  EXPECT_TRUE(WriteFileAtomic(root + "/calibration.yaml", dataset::CalibrationYaml(c)).ok());
  std::string rgb = "# timestamp filename\n", edges;
  std::vector<dataset::StampedPose> poses;
  for (int f = 0; f < 3; ++f) {
    const double t = 0.1 * (f + 1);
    rgb += dataset::TimestampName(t) + " rgb/" + dataset::TimestampName(t) + ".png\n";
    edges += "{\"frame\": " + std::to_string(f) +
             ", \"edges\": [{\"id\": 5, \"kind\": \"convex_corner\", \"owner\": \"walls[0]\", "
             "\"image\": [[102, 420], [102, 180]], \"label\": \"frontier\", \"distance_m\": 2}]}\n";
    dataset::StampedPose p;
    p.t = t;
    p.pose.translation() = Eigen::Vector3d(0.5 * f, 0, 0.3);
    poses.push_back(p);
  }
  EXPECT_TRUE(WriteFileAtomic(root + "/rgb.txt", rgb).ok());
  EXPECT_TRUE(WriteFileAtomic(root + "/odometry.txt", dataset::TumTrajectoryText(poses)).ok());
  EXPECT_TRUE(WriteFileAtomic(root + "/groundtruth.txt", dataset::TumTrajectoryText(poses)).ok());
  EXPECT_TRUE(WriteFileAtomic(root + "/edges.jsonl", edges).ok());
  return root;
}

TEST(ScoreCommand, WritesResultsJsonForATracksFile) {
  testing::TempDir dir;
  tools::ScoreCommandOptions o;
  o.dataset = MakeDataset(dir);
  o.tracks = Write(dir, OneTrack(0.75));
  o.out = dir.File("scored");
  o.name = "mine";
  std::ostringstream log;
  auto r = tools::RunScore(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  auto written = ReadFile(dir.File("scored/results.json"));
  ASSERT_TRUE(written.ok());
  EXPECT_EQ(nlohmann::json::parse(*written), *r);
  EXPECT_TRUE(std::filesystem::exists(dir.File("scored/runs/mine/run.json")));
  const nlohmann::json& cell = (*r)["methods"][0]["cells"][0];
  EXPECT_EQ((*r)["methods"][0]["name"], "mine");
  EXPECT_EQ(cell["tracks_pos"], 1);
  EXPECT_EQ(cell["fn"], 0);
  EXPECT_EQ(cell["line_recall"], 1.0);
  EXPECT_EQ(cell["latency_m_median"], 0.0);
}

TEST(ScoreCommand, Errors) {
  testing::TempDir dir;
  tools::ScoreCommandOptions o;
  o.dataset = MakeDataset(dir);
  o.tracks = Write(dir, std::string(kHeader) + "{\"track\": 1, \"frames\": [3], \"p_filtered\": [1]}\n");
  std::ostringstream log;
  EXPECT_EQ(tools::RunScore(o, log).error().message,
            o.tracks + ":2: frames[0]: 3 is out of range: the dataset has 3 frames (0..2)");
  std::filesystem::remove(o.dataset + "/edges.jsonl");
  EXPECT_EQ(tools::RunScore(o, log).error().message,
            "score: " + o.dataset +
                " has no edges.jsonl (ground truth); export it with `monofrontier dataset`");
  o.tracks.clear();
  EXPECT_EQ(tools::RunScore(o, log).error().message, "score: --tracks FILE is required");
}

}  // namespace
}  // namespace monofrontier::scoring
