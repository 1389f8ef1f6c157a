// Re-identification of lost tracks in the detector facade
// (DetectorOptions::revive_frames, DESIGN §2.2), on synthetic frames: a
// stationary camera sees one dark vertical bar standing on the floor; the
// bar vanishes for 10 frames (longer than the tracker's coasting limit) and
// comes back at the same place.

#include <algorithm>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "detector/crf_model.h"
#include "detector/detector.h"

namespace monofrontier::detector {
namespace {

// A light grey frame with darker floor below the horizon (row 239.5) and,
// when `bar`, a dark vertical bar at columns 300-339 from row 60 to row 330
// (its lower end below the horizon: on the floor 1.75 m ahead).
cv::Mat Frame(bool bar) {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(200, 200, 200));
  image.rowRange(240, 480).setTo(cv::Scalar(120, 130, 140));
  if (bar) image(cv::Rect(300, 60, 40, 271)).setTo(cv::Scalar(40, 40, 40));
  return image;
}

struct Played {
  std::set<int> ids_before, ids_after;  // reported ids with the bar, before / after the gap
  std::vector<TrackHistory> ended;
};

Played Play(int revive_frames) {
  DetectorOptions options;
  options.revive_frames = revive_frames;
  const CameraMount mount;
  auto detector = Detector::Create(options, DefaultUntrainedModel(), CameraIntrinsics{}, mount);
  EXPECT_TRUE(detector.ok()) << detector.error().message;
  Played run;
  const Eigen::Isometry3d pose = WorldFromCamera(Pose2{}, mount);
  for (int k = 0; k < 40; ++k) {
    const bool bar = k < 10 || k >= 20;
    auto result = (*detector)->Process(Frame(bar), pose, k / 15.0);
    EXPECT_TRUE(result.ok()) << result.error().message;
    if (!result.ok()) break;
    for (const TrackState& t : result->tracks) {
      if (!t.detected) continue;
      (k < 10 ? run.ids_before : run.ids_after).insert(t.id);
    }
    for (TrackHistory& h : result->ended) run.ended.push_back(std::move(h));
  }
  for (TrackHistory& h : (*detector)->Finish()) run.ended.push_back(std::move(h));
  return run;
}

TEST(DetectorReidentification, ALostTrackContinuesUnderItsId) {
  const Played run = Play(30);
  ASSERT_FALSE(run.ids_before.empty());
  ASSERT_FALSE(run.ids_after.empty());
  // Every edge seen after the gap continues a track seen before it.
  for (int id : run.ids_after) EXPECT_EQ(run.ids_before.count(id), 1u) << "new id " << id;
  // Its one history spans both sides of the gap, without the gap's frames.
  const int id = *run.ids_after.begin();
  int histories = 0;
  for (const TrackHistory& h : run.ended) {
    if (h.id != id) continue;
    ++histories;
    ASSERT_FALSE(h.frames.empty());
    EXPECT_EQ(h.frames.front(), 0);
    EXPECT_EQ(h.frames.back(), 39);
    EXPECT_EQ(h.frames.size(), h.p_filtered.size());
    EXPECT_EQ(h.frames.size(), h.p_smoothed.size());
    EXPECT_EQ(h.frames.size(), h.observations.size());
    // The tracker coasts 5 frames into the gap; frames 16-19 have no line.
    for (int f = 16; f < 20; ++f) {
      EXPECT_EQ(std::count(h.frames.begin(), h.frames.end(), f), 0) << "frame " << f;
    }
  }
  EXPECT_EQ(histories, 1);
}

TEST(DetectorReidentification, OffByDefaultANewTrackIsBorn) {
  const Played run = Play(0);
  ASSERT_FALSE(run.ids_before.empty());
  ASSERT_FALSE(run.ids_after.empty());
  for (int id : run.ids_after) EXPECT_EQ(run.ids_before.count(id), 0u) << "reused id " << id;
}

// A lost track not re-identified within revive_frames ends then, and a line
// seen later is a new track.
TEST(DetectorReidentification, ExpiresAfterReviveFrames) {
  const Played run = Play(2);
  for (int id : run.ids_after) EXPECT_EQ(run.ids_before.count(id), 0u) << "reused id " << id;
  for (const TrackHistory& h : run.ended) {
    if (run.ids_before.count(h.id)) {
      EXPECT_LT(h.frames.back(), 20);
    }
  }
}

TEST(DetectorOptions, ReviveOptionsAreChecked) {
  DetectorOptions o;
  o.revive_frames = -1;
  EXPECT_EQ(o.Check().error().message, "detector.revive_frames: must be >= 0, got -1");
  o = DetectorOptions{};
  o.revive_distance_m = 0.0;
  EXPECT_EQ(o.Check().error().message, "detector.revive_distance_m: must be > 0 metres, got 0");
}

}  // namespace
}  // namespace monofrontier::detector
