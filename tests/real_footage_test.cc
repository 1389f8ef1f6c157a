// The detector on real footage from a fresh clone: 24 frames of TUM RGB-D
// fr1/xyz (CC BY 4.0, tests/data/real/tum_fr1_xyz_24/SOURCE.txt), through
// the same `detect` command a user runs.

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"
#include "tools/detect_command.h"

namespace monofrontier::tools {
namespace {

TEST(RealFootage, DetectRunsOnTumFr1XyzAndWritesEveryCue) {
  testing::TempDir dir;
  DetectCommandOptions options;
  options.dataset = testing::SourcePath("tests/data/real/tum_fr1_xyz_24");
  options.out = dir.path();
  options.overlays = false;
  std::ostringstream log;
  auto summary = RunDetect(options, log);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->frames, 24);
  EXPECT_GT(summary->tracks, 0);  // an office desk scene: vertical edges exist
  std::ifstream in(dir.File("tracks.jsonl"));
  ASSERT_TRUE(in.good());
  std::string line;
  int rows = 0, ended = 0, with_parallax = 0, headers = 0;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("format")) {  // the header line, first
      EXPECT_EQ(rows + ended, 0);
      EXPECT_EQ(j, nlohmann::json({{"format", "monofrontier-tracks"}, {"version", 1}}));
      ++headers;
      continue;
    }
    if (j.contains("track")) {  // a track's whole history, when it ends
      ++ended;
      EXPECT_EQ(j["p_filtered"].size(), j["frames"].size());
      continue;
    }
    ++rows;
    ASSERT_TRUE(j.contains("cues"));
    for (const char* cue : {"floor_spread", "flow_spread", "parallax", "floor_beyond"}) {
      EXPECT_TRUE(j["cues"].contains(cue)) << cue;
    }
    const double p = j.at("p").get<double>();
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
    with_parallax += j["cues"]["parallax"].is_number() ? 1 : 0;
  }
  EXPECT_EQ(headers, 1);
  EXPECT_GT(rows, 0);
  EXPECT_EQ(ended, summary->tracks);
  EXPECT_GT(with_parallax, 0);  // the camera moves: parallax is measured
}

}  // namespace
}  // namespace monofrontier::tools
