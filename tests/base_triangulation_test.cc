// The base of a tracked vertical edge from its own motion
// (detector/base_triangulation.h): two views of the edge's line with the
// odometry poses give the edge's floor point, and a lower end cut short
// moves down to that point's row.

#include "detector/base_triangulation.h"

#include <cmath>

#include <gtest/gtest.h>

namespace monofrontier::detector {
namespace {

const CameraIntrinsics kK;

// The image of the vertical world segment at floor point `base` from height
// z0 to z1, seen from `world_from_camera` (bottom = the z0 end).
LineSegment Image(const Eigen::Vector2d& base, double z0, double z1,
                  const Eigen::Isometry3d& world_from_camera) {
  const Eigen::Isometry3d cam = world_from_camera.inverse();
  auto project = [&](double z) {
    const Eigen::Vector3d c = cam * Eigen::Vector3d(base.x(), base.y(), z);
    return Eigen::Vector2d(kK.fx * c.x() / c.z() + kK.cx, kK.fy * c.y() / c.z() + kK.cy);
  };
  LineSegment s;
  s.bottom = project(z0);
  s.top = project(z1);
  return s;
}

Eigen::Isometry3d PoseAt(double x, double y, double yaw, double pitch = 0.0) {
  CameraMount mount;
  mount.pitch = pitch;
  return WorldFromCamera(Pose2{x, y, yaw}, mount);
}

// The triangulation is off by default (see the header): these tests turn it on.
BaseTriangulationOptions On() {
  BaseTriangulationOptions o;
  o.enabled = true;
  return o;
}

Track TrackOf(int id, const LineSegment& line) {
  Track t;
  t.id = id;
  t.line = line;
  return t;
}

TEST(BaseTriangulation, TwoViewsGiveTheEdgesFloorPoint) {
  BaseTriangulator tri(On(), kK);
  const Eigen::Vector2d edge(3.0, 0.8);
  for (double pitch : {0.0, 0.15}) {
    const Eigen::Isometry3d a = PoseAt(0.0, 0.0, 0.05, pitch), b = PoseAt(0.3, -0.02, 0.02, pitch);
    // Any two points of the line will do: the lower one well above the floor.
    Eigen::Vector2d base;
    ASSERT_TRUE(tri.Triangulate(Image(edge, 0.4, 1.2, a), a, Image(edge, 0.5, 0.9, b), b, &base))
        << pitch;
    EXPECT_NEAR(base.x(), edge.x(), 1e-9) << pitch;
    EXPECT_NEAR(base.y(), edge.y(), 1e-9) << pitch;
  }
}

TEST(BaseTriangulation, RefusesViewsWithoutBearingChange) {
  BaseTriangulator tri(On(), kK);
  const Eigen::Vector2d edge(3.0, 0.0);
  // Straight towards the edge: both planes are the same one.
  const Eigen::Isometry3d a = PoseAt(0.0, 0.0, 0.0), b = PoseAt(0.5, 0.0, 0.0);
  Eigen::Vector2d base(7, 7);
  EXPECT_FALSE(tri.Triangulate(Image(edge, 0.4, 1.2, a), a, Image(edge, 0.4, 1.2, b), b, &base));
  EXPECT_EQ(base, Eigen::Vector2d(7, 7));
  // No motion at all.
  EXPECT_FALSE(tri.Triangulate(Image(edge, 0.4, 1.2, a), a, Image(edge, 0.4, 1.2, a), a, &base));
}

// A robot driving past an edge on its left; the detected line stops at
// z = 0.35 (the far floor behind an occluding corner), the base is at z = 0.
TEST(BaseTriangulation, CutShortLowerEndsMoveDownToTheBase) {
  BaseTriangulationOptions options = On();
  BaseTriangulator tri(options, kK);
  const Eigen::Vector2d edge(3.0, 0.7);
  for (int f = 0; f < 20; ++f) {
    const Eigen::Isometry3d pose = PoseAt(0.02 * f, 0.0, 0.0);
    const LineSegment cut = Image(edge, 0.35, 1.5, pose), truth = Image(edge, 0.0, 1.5, pose);
    const std::vector<Track> out = tri.Update({TrackOf(4, cut)}, pose);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].id, 4);
    EXPECT_EQ(out[0].line.top, cut.top) << f;
    if (f < options.baseline_frames) {
      // No view k frames back yet: as detected.
      EXPECT_EQ(out[0].line.bottom, cut.bottom) << f;
    } else {
      EXPECT_NEAR(out[0].line.bottom.y(), truth.bottom.y(), 1e-6) << f;
      EXPECT_NEAR(out[0].line.bottom.x(), truth.bottom.x(), 1e-6) << f;
    }
  }
}

// The tracker moves from one edge to a neighbour 8 cm further left (a jump
// of ~14 px): the two ends of a window across the jump see different edges,
// and the views in between do not fit the point they give.
TEST(BaseTriangulation, AWindowAcrossALineSwitchGivesNoEstimate) {
  BaseTriangulationOptions options = On();
  BaseTriangulator tri(options, kK);
  const Eigen::Vector2d a(3.0, 0.7), b(3.0, 0.78);
  for (int f = 0; f < 20; ++f) {
    const Eigen::Isometry3d pose = PoseAt(0.02 * f, 0.0, 0.0);
    const Eigen::Vector2d& edge = f < 4 ? a : b;
    const LineSegment cut = Image(edge, 0.35, 1.5, pose), truth = Image(edge, 0.0, 1.5, pose);
    const std::vector<Track> out = tri.Update({TrackOf(2, cut)}, pose);
    if (f < 4 + options.baseline_frames) {
      EXPECT_EQ(out[0].line.bottom, cut.bottom) << f;
    } else {
      EXPECT_NEAR(out[0].line.bottom.y(), truth.bottom.y(), 1e-6) << f;
    }
  }
}

// Straight ahead of an edge 0.5 m to the side at 3 m, 16 cm of travel turn
// its bearing by about 0.52°: the base is known to ~15 % of its depth, its
// row (~55 px below the centre) to ~8 px, and an extension of ~11 px is
// within two of those.
TEST(BaseTriangulation, SmallExtensionsMustClearTheRowsUncertainty) {
  const Eigen::Vector2d edge(3.0, 0.5);
  for (double significance : {2.0, 0.0}) {
    BaseTriangulationOptions options = On();
    options.min_significance = significance;
    BaseTriangulator tri(options, kK);
    int moved = 0;
    for (int f = 0; f < 12; ++f) {
      const Eigen::Isometry3d pose = PoseAt(0.02 * f, 0.0, 0.0);
      const LineSegment cut = Image(edge, 0.06, 1.5, pose), truth = Image(edge, 0.0, 1.5, pose);
      ASSERT_GT(truth.bottom.y() - cut.bottom.y(), options.min_extension_px);
      const std::vector<Track> out = tri.Update({TrackOf(1, cut)}, pose);
      if (out[0].line.bottom != cut.bottom) {
        ++moved;
        EXPECT_NEAR(out[0].line.bottom.y(), truth.bottom.y(), 1e-6) << f;
      }
    }
    EXPECT_EQ(moved, significance > 0 ? 0 : 12 - options.baseline_frames) << significance;
  }
}

TEST(BaseTriangulation, LeavesLinesAloneWhenTheBaseIsAboveOrTooFarBelow) {
  const Eigen::Vector2d edge(2.0, 0.6);
  for (double z0 : {0.0, -0.05, 0.6}) {
    // z0 = 0: the end is at the base (within min_extension_px); below the
    // floor (a reflection in a glossy floor): the base is above the end;
    // 0.6 m up at 2 m: the base is more than max_extension_px = 120 below.
    BaseTriangulationOptions options = On();
    options.max_extension_px = 120;
    BaseTriangulator tri(options, kK);
    for (int f = 0; f < 12; ++f) {
      const Eigen::Isometry3d pose = PoseAt(0.02 * f, 0.0, 0.0);
      const LineSegment line = Image(edge, z0, 1.5, pose);
      const std::vector<Track> out = tri.Update({TrackOf(1, line)}, pose);
      EXPECT_EQ(out[0].line.bottom, line.bottom) << z0 << " " << f;
    }
  }
}

TEST(BaseTriangulation, ABaseBelowTheImageEndsTheLineOnItsLastRow) {
  BaseTriangulator tri(On(), kK);
  // 1 m ahead, 0.15 m to the left: the base row (239.5 + 525·0.3/d at a
  // distance d) passes row 479 at d = 0.655 m as the robot closes in to
  // 0.4 m; the line is cut 0.15 m above the floor.
  const Eigen::Vector2d edge(1.0, 0.15);
  int clamped = 0;
  for (int f = 0; f < 21; ++f) {
    const Eigen::Isometry3d pose = PoseAt(0.03 * f, 0.0, 0.0);
    const LineSegment cut = Image(edge, 0.15, 1.0, pose), truth = Image(edge, 0.0, 1.0, pose);
    const std::vector<Track> out = tri.Update({TrackOf(1, cut)}, pose);
    if (f < 8) continue;
    ASSERT_LE(truth.bottom.y() - cut.bottom.y(), 200) << f;  // within max_extension_px
    EXPECT_NEAR(out[0].line.bottom.y(), std::min(truth.bottom.y(), kK.height - 0.5), 1e-6) << f;
    if (truth.bottom.y() > kK.height) ++clamped;
  }
  EXPECT_GE(clamped, 3) << "the test must reach bases below the image";
}

TEST(BaseTriangulation, ATrackThatLeavesIsForgotten) {
  BaseTriangulationOptions options = On();
  options.baseline_frames = 2;
  BaseTriangulator tri(options, kK);
  const Eigen::Vector2d edge(3.0, 0.7);
  auto play = [&](int f, bool present) {
    const Eigen::Isometry3d pose = PoseAt(0.2 * f, 0.0, 0.0);
    const LineSegment cut = Image(edge, 0.35, 1.5, pose);
    std::vector<Track> in;
    if (present) in.push_back(TrackOf(9, cut));
    const std::vector<Track> out = tri.Update(in, pose);
    return out.empty() ? false : out[0].line.bottom != cut.bottom;
  };
  EXPECT_FALSE(play(0, true));
  EXPECT_FALSE(play(1, true));
  EXPECT_TRUE(play(2, true));
  play(3, false);
  // Back with the same id: its history starts again.
  EXPECT_FALSE(play(4, true));
  EXPECT_FALSE(play(5, true));
  EXPECT_TRUE(play(6, true));
}

TEST(BaseTriangulation, OffByDefaultReturnsTheLinesAsDetected) {
  BaseTriangulationOptions options;
  EXPECT_FALSE(options.enabled);
  BaseTriangulator tri(options, kK);
  const Eigen::Vector2d edge(3.0, 0.7);
  for (int f = 0; f < 12; ++f) {
    const Eigen::Isometry3d pose = PoseAt(0.02 * f, 0.0, 0.0);
    const LineSegment cut = Image(edge, 0.35, 1.5, pose);
    EXPECT_EQ(tri.Update({TrackOf(1, cut)}, pose)[0].line.bottom, cut.bottom);
  }
}

TEST(BaseTriangulation, OptionErrorsNameTheField) {
  auto message = [](auto edit) {
    BaseTriangulationOptions o;
    edit(o);
    const Status s = o.Check();
    return s.ok() ? std::string("ok") : s.error().message;
  };
  EXPECT_EQ(message([](auto&) {}), "ok");
  EXPECT_EQ(message([](auto& o) { o.baseline_frames = 0; }),
            "base_triangulation.baseline_frames: must be in 1..60, got 0");
  EXPECT_EQ(message([](auto& o) { o.min_bearing_change_deg = 0; }),
            "base_triangulation.min_bearing_change_deg: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.median_frames = 61; }),
            "base_triangulation.median_frames: must be in 1..60, got 61");
  EXPECT_EQ(message([](auto& o) { o.min_extension_px = -1; }),
            "base_triangulation.min_extension_px: must be >= 0, got -1");
  EXPECT_EQ(message([](auto& o) { o.line_sigma_px = 0; }),
            "base_triangulation.line_sigma_px: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.min_significance = -0.5; }),
            "base_triangulation.min_significance: must be >= 0, got -0.5");
  EXPECT_EQ(message([](auto& o) { o.max_residual_px = 0; }),
            "base_triangulation.max_residual_px: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.max_extension_px = 3; }),
            "base_triangulation.max_extension_px: must be greater than min_extension_px (4), got 3");
}

}  // namespace
}  // namespace monofrontier::detector
