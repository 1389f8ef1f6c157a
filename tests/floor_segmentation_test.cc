#include "detector/floor_segmentation.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "detector/ground_homography.h"

namespace monofrontier::detector {
namespace {

// A ray-cast synthetic room (OpenCV only, no renderer): a textured floor
// z = 0, a textured left wall y = kLeftWall and a front wall x = kFrontWall,
// seen by the default Kinect camera 0.30 m above the floor.
constexpr double kLeftWall = 0.7;   // metres
constexpr double kFrontWall = 3.0;  // metres

struct Scene {
  cv::Mat floor_texture, wall_texture;  // CV_32FC1 in [0, 1], 1 texel = 1 cm, tiled
  bool textured_floor = true;
  // Plain walls of almost the floor's colour (a grey floor of tiles, a
  // slightly warmer grey paint of the same brightness), as in the corridor
  // world: only the hue and the floor's geometry tell them apart.
  bool similar_walls = false;
  // Walls that look exactly like the floor: the floor's colours and a
  // texture of the same statistics (a floor tile carried up the walls).
  // Neither colour nor texture tells them apart; only where the texture
  // moves does (it moves as the floor plane predicts on the floor alone).
  bool floor_look_walls = false;
  // With similar_walls: walls of exactly the tiles' colour (no hue apart),
  // as occlusion-darkened walls of the realistic renders are.
  bool grey_walls = false;
  // A square pillar standing on the floor (surface 3), 1.2 m tall: an
  // occluding edge that the camera drives past, with floor behind it.
  bool pillar = false;
  double pillar_x = 2.0, pillar_y = 0.35, pillar_half = 0.1, pillar_height = 1.2;

  // The smallest t >= 0 at which the ray c + t d meets the pillar, or +inf.
  double PillarHit(const Eigen::Vector3d& c, const Eigen::Vector3d& d) const {
    constexpr double kMiss = std::numeric_limits<double>::infinity();
    double t0 = 0.0, t1 = kMiss;
    const double lo[3] = {pillar_x - pillar_half, pillar_y - pillar_half, 0.0};
    const double hi[3] = {pillar_x + pillar_half, pillar_y + pillar_half, pillar_height};
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (c[k] < lo[k] || c[k] > hi[k]) return kMiss;
        continue;
      }
      double a = (lo[k] - c[k]) / d[k], b = (hi[k] - c[k]) / d[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    return t0 <= t1 ? t0 : kMiss;
  }

  // Gaussian blur of a tiling texture that stays seamless (OpenCV filters
  // have no BORDER_WRAP).
  static cv::Mat WrapBlur(const cv::Mat& tex, double sigma) {
    cv::Mat tiled, blurred;
    cv::repeat(tex, 3, 3, tiled);
    cv::GaussianBlur(tiled, blurred, cv::Size(0, 0), sigma);
    return blurred(cv::Rect(tex.cols, tex.rows, tex.cols, tex.rows)).clone();
  }

  explicit Scene(uint64_t seed) {
    cv::RNG rng(seed);
    floor_texture.create(512, 512, CV_32FC1);
    rng.fill(floor_texture, cv::RNG::UNIFORM, 0.0, 1.0);
    floor_texture = WrapBlur(floor_texture, 2.0);
    cv::normalize(floor_texture, floor_texture, 0.0, 1.0, cv::NORM_MINMAX);
    wall_texture.create(512, 512, CV_32FC1);
    rng.fill(wall_texture, cv::RNG::UNIFORM, 0.0, 1.0);
    wall_texture = WrapBlur(wall_texture, 3.0);
    cv::normalize(wall_texture, wall_texture, 0.0, 1.0, cv::NORM_MINMAX);
  }

  static float Sample(const cv::Mat& tex, double s, double t) {
    const double x = s * 100.0, y = t * 100.0;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    auto at = [&](int xx, int yy) {
      return tex.at<float>(((yy % tex.rows) + tex.rows) % tex.rows,
                           ((xx % tex.cols) + tex.cols) % tex.cols);
    };
    return static_cast<float>((1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
                              fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1)));
  }

  // The surface of each pixel of the last Render(): 0 floor, 1 left wall,
  // 2 front wall, 3 pillar, 255 none.
  mutable cv::Mat surface;

  // Renders BGR and the true floor mask (255 = floor).
  void Render(const CameraIntrinsics& K, const Eigen::Isometry3d& world_from_camera,
              cv::Mat* bgr, cv::Mat* floor_mask) const {
    bgr->create(K.height, K.width, CV_8UC3);
    floor_mask->create(K.height, K.width, CV_8UC1);
    surface.create(K.height, K.width, CV_8UC1);
    const Eigen::Matrix3d R = world_from_camera.linear();
    const Eigen::Vector3d c = world_from_camera.translation();
    for (int v = 0; v < K.height; ++v) {
      cv::Vec3b* row = bgr->ptr<cv::Vec3b>(v);
      uchar* m = floor_mask->ptr<uchar>(v);
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector3d d = R * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        double best = 1e9;
        int what = -1;  // 0 floor, 1 left wall, 2 front wall
        if (d.z() < 0) {
          const double t = -c.z() / d.z();
          if (t < best) best = t, what = 0;
        }
        if (d.y() > 0) {
          const double t = (kLeftWall - c.y()) / d.y();
          if (t < best) best = t, what = 1;
        }
        if (d.x() > 0) {
          const double t = (kFrontWall - c.x()) / d.x();
          if (t < best) best = t, what = 2;
        }
        if (pillar) {
          const double t = PillarHit(c, d);
          if (t < best) best = t, what = 3;
        }
        const Eigen::Vector3d p = c + best * d;
        cv::Vec3f colour(0, 0, 0);
        if (similar_walls) {
          if (what == 0) {
            // 50 cm tiles with 2 cm darker grout lines.
            const double gx = std::fmod(std::abs(p.x()), 0.5), gy = std::fmod(std::abs(p.y()), 0.5);
            const bool grout = gx < 0.02 || gy < 0.02;
            colour = grout ? cv::Vec3f(118, 120, 122) : cv::Vec3f(150, 152, 152);
          } else {
            colour = grey_walls ? cv::Vec3f(150, 152, 152) : cv::Vec3f(140, 152, 160);
          }
        } else if (floor_look_walls) {
          const float n = what == 0   ? Sample(floor_texture, p.x(), p.y())
                          : what == 1 ? Sample(floor_texture, p.x() + 0.37, p.z())
                                      : Sample(floor_texture, p.y() + 0.61, p.z());
          colour = cv::Vec3f(70, 110, 150) * (0.5f + n);
        } else if (what == 0) {
          const float n = textured_floor ? Sample(floor_texture, p.x(), p.y()) : 0.5f;
          colour = cv::Vec3f(70, 110, 150) * (0.5f + n);
        } else if (what == 1) {
          colour = cv::Vec3f(190, 185, 170) * (0.75f + 0.5f * Sample(wall_texture, p.x(), p.z()));
        } else if (what == 2) {
          colour = cv::Vec3f(160, 190, 200) * (0.75f + 0.5f * Sample(wall_texture, p.y(), p.z()));
        } else if (what == 3) {
          colour = cv::Vec3f(60, 120, 200) * (0.75f + 0.5f * Sample(wall_texture, p.x() + p.y(), p.z()));
        }
        row[u] = cv::Vec3b(cv::saturate_cast<uchar>(colour[0]), cv::saturate_cast<uchar>(colour[1]),
                           cv::saturate_cast<uchar>(colour[2]));
        m[u] = what == 0 ? 255 : 0;
        surface.at<uchar>(v, u) = what < 0 ? 255 : static_cast<uchar>(what);
      }
    }
  }
};

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 1.0;
}

struct RunResult {
  double iou = 0.0;
  double wall_mean = 1.0;              // mean P(floor) over all wall pixels
  double wall_below_horizon_mean = 1.0;  // ... over wall pixels below the horizon
  double floor_mean = 0.0;             // mean P(floor) over the floor pixels
  double left_wall_below_horizon_mean = 1.0;  // ... over the left wall's below the horizon
  double ms_per_update = 0.0;
};

RunResult RunForward(Scene& scene, int frames, const FloorSegmentationOptions& options,
                     const CameraMount& mount = CameraMount{}, double yaw_rate = 0.0) {
  const CameraIntrinsics K;
  auto seg = FloorSegmenter::Create(options, K, mount);
  EXPECT_TRUE(seg.ok()) << seg.error().message;
  cv::Mat bgr, mask, gray;
  double total_ms = 0.0;
  double min_seeds = 1e9, min_segmentation = 1e9, min_total = 1e9;
  for (int i = 0; i < frames; ++i) {
    const Eigen::Isometry3d pose = WorldFromCamera(Pose2{0.05 * i, 0.0, yaw_rate * i}, mount);
    scene.Render(K, pose, &bgr, &mask);
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = seg->Update(bgr, gray, pose);
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(s.ok()) << s.error().message;
    if (seg->LastStats().updated) {
      min_seeds = std::min(min_seeds, seg->LastStats().seeds_ms);
      min_segmentation = std::min(min_segmentation, seg->LastStats().segmentation_ms);
      min_total = std::min(min_total, seg->LastStats().total_ms);
    }
  }
  RunResult r;
  r.ms_per_update = total_ms / frames;
  const cv::Mat& prob = seg->FloorProbability();
  EXPECT_EQ(prob.type(), CV_32FC1);
  EXPECT_EQ(prob.size(), cv::Size(K.width, K.height));
  const cv::Mat floor_est = prob > 0.5f;
  r.iou = Iou(floor_est, mask);
  const cv::Mat wall = mask == 0;
  r.wall_mean = cv::mean(prob, wall)[0];
  r.floor_mean = cv::mean(prob, mask)[0];
  // Below the horizon of the last pose.
  cv::Mat below = cv::Mat::zeros(K.height, K.width, CV_8UC1);
  const Eigen::Isometry3d last =
      WorldFromCamera(Pose2{0.05 * (frames - 1), 0.0, yaw_rate * (frames - 1)}, mount);
  const PlaneInCamera plane = FloorPlaneInCamera(last);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u)
      if (plane.normal.dot(Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0)) > 0)
        below.at<uchar>(v, u) = 255;
  r.wall_below_horizon_mean = cv::mean(prob, wall & below)[0];
  r.left_wall_below_horizon_mean = cv::mean(prob, (scene.surface == 1) & below)[0];
  const auto& st = seg->LastStats();
  if (const char* dir = std::getenv("MF_FLOOR_DUMP")) {
    cv::imwrite(std::string(dir) + "/image.png", bgr);
    cv::Mat p8;
    prob.convertTo(p8, CV_8U, 255.0);
    cv::imwrite(std::string(dir) + "/prob.png", p8);
    const cv::Mat& labels = seg->SegmentLabels();
    cv::Mat colours(labels.size(), CV_8UC3);
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x) {
        const int l = labels.at<int>(y, x);
        colours.at<cv::Vec3b>(y, x) = cv::Vec3b((l * 67) % 256, (l * 131) % 256, (l * 199) % 256);
      }
    cv::resize(colours, colours, cv::Size(), 4, 4, cv::INTER_NEAREST);
    cv::imwrite(std::string(dir) + "/segments.png", colours);
  }
  // Timings are printed, never asserted (DESIGN §7); the minimum over the
  // updates is the least disturbed by other load on the machine.
  std::printf("[ floor ] fastest update: seeds %.2f ms, segmentation %.2f ms, total %.2f ms\n",
              min_seeds, min_segmentation, min_total);
  std::printf("[ floor ] IoU %.3f, wall P %.3f (below horizon %.3f), seeds %d floor / %d non-floor "
              "of %d tracked, %d segments, %.2f ms/update (640x480, default working scale)\n",
              r.iou, r.wall_mean, r.wall_below_horizon_mean, st.floor_seeds, st.nonfloor_points,
              st.tracked_points, st.segments, r.ms_per_update);
  return r;
}

// The colour configuration: the online colour model on, the dense ground
// consistency and the column boundary off (the defaults until the realistic
// worlds, DESIGN §2.3). Where walls and floor differ in colour it segments
// best; the defaults turned it off because in the realistic renders the
// occlusion-darkened lower walls take the floor's colour.
FloorSegmentationOptions ColourModelOptions() {
  FloorSegmentationOptions o;
  o.appearance_log_odds = 2.0;
  o.ground_consistency_log_odds = 0.0;
  o.column_log_odds = 0.0;
  return o;
}

TEST(FloorSegmenter, SegmentsTexturedFloorFromMotion) {
  Scene scene(1);
  const RunResult r = RunForward(scene, 12, ColourModelOptions());
  EXPECT_GT(r.iou, 0.8);
  EXPECT_LT(r.wall_mean, 0.2);
  EXPECT_LT(r.wall_below_horizon_mean, 0.5);
}

// Camera pitched 10° down (the horizon moves up) while turning slowly.
TEST(FloorSegmenter, PitchedTurningCamera) {
  Scene scene(6);
  CameraMount mount;
  mount.pitch = 10.0 * M_PI / 180.0;
  const RunResult r = RunForward(scene, 12, ColourModelOptions(), mount, 0.01);
  EXPECT_GT(r.iou, 0.8);
  EXPECT_LT(r.wall_mean, 0.2);
}

TEST(FloorSegmenter, LowTextureFloorCarriedByPriorAndSegments) {
  Scene scene(2);
  scene.textured_floor = false;
  const RunResult r = RunForward(scene, 12, FloorSegmentationOptions{});
  EXPECT_GT(r.iou, 0.8);
  EXPECT_LT(r.wall_mean, 0.2);
}

// Plain walls of the floor's brightness (they differ only in hue): the walls
// below the horizon are rejected and the floor found.
TEST(FloorSegmenter, WallsOfTheFloorsBrightnessAreRejected) {
  Scene scene(7);
  scene.similar_walls = true;
  const RunResult r = RunForward(scene, 12, ColourModelOptions());
  EXPECT_GT(r.iou, 0.8);
  EXPECT_LT(r.wall_below_horizon_mean, 0.25);  // measured 0.17
}

// The column boundary alone (the floor is one run from the image bottom up,
// off by default): on the same scene, with everything else as defaults, it
// lowers P(floor) on the walls below the horizon.
TEST(FloorSegmenter, ColumnBoundaryLowersWallsBelowTheHorizon) {
  Scene scene(8);
  scene.similar_walls = true;
  const FloorSegmentationOptions on;  // the defaults: column boundary on
  ASSERT_GT(on.column_log_odds, 0.0);
  const RunResult with = RunForward(scene, 12, on);
  FloorSegmentationOptions off;
  off.column_log_odds = 0.0;
  Scene scene_off(8);
  scene_off.similar_walls = true;
  const RunResult without = RunForward(scene_off, 12, off);
  EXPECT_LT(with.wall_below_horizon_mean, without.wall_below_horizon_mean - 0.05);
  EXPECT_GE(with.iou, without.iou - 0.02);
}

// Walls that look like the floor (same colours, same texture statistics):
// the dense ground consistency alone (colour, column boundary off) rejects
// the side wall below the horizon, where the seeds and segments alone
// cannot. (The wall straight ahead lies near the focus of expansion, where
// it and the floor behind it move alike: no motion cue can tell them.)
TEST(FloorSegmenter, GroundConsistencyRejectsWallsThatLookLikeTheFloor) {
  FloorSegmentationOptions on;
  on.appearance_log_odds = 0.0;
  on.column_log_odds = 0.0;
  on.segment_support_log_odds = 0.0;
  on.seed_hit_log_odds = 0.0;
  on.seed_miss_log_odds = 0.0;
  on.ground_consistency_log_odds = 1.0;
  on.ground_consistency_baseline = 0.15;  // three frames of this scene's 5 cm steps
  on.ground_consistency_min_gradient = 2.0;
  // The dense cue's evidence summed over the frames: kept, as the floor
  // evidence is. With the default nonfloor_retention 0 a single frame's
  // evidence leaves this wall at P 0.579: on walls this like the floor
  // only the sum rejects them (DESIGN §2.3).
  on.nonfloor_retention = on.retention;
  FloorSegmentationOptions off = on;
  off.ground_consistency_log_odds = 0.0;
  Scene scene_on(9), scene_off(9);
  scene_on.floor_look_walls = scene_off.floor_look_walls = true;
  const RunResult with = RunForward(scene_on, 12, on);
  const RunResult without = RunForward(scene_off, 12, off);
  std::printf("[ floor ] left wall below the horizon: P %.3f with, %.3f without\n",
              with.left_wall_below_horizon_mean, without.left_wall_below_horizon_mean);
  // Measured: left wall 0.335 with, 0.599 (the prior) without; IoU 0.766, 0.696.
  EXPECT_LT(with.left_wall_below_horizon_mean, 0.45);
  EXPECT_LT(with.left_wall_below_horizon_mean, without.left_wall_below_horizon_mean - 0.15);
  EXPECT_GT(with.iou, without.iou + 0.03);
}

// appearance_floor_cap 0: colour may only reject. Walls of the floor's
// brightness and a slightly different hue then keep (not gain) their
// prior, while the cap of 1 lets the floor's colour raise the floor itself.
TEST(FloorSegmenter, AppearanceFloorCapLimitsTheColoursFloorEvidence) {
  FloorSegmentationOptions capped = ColourModelOptions();
  capped.appearance_floor_cap = 0.0;
  capped.column_log_odds = 0.0;
  capped.ground_consistency_log_odds = 0.0;
  FloorSegmentationOptions full = capped;
  full.appearance_floor_cap = 1.0;
  Scene a(10), b(10);
  a.similar_walls = b.similar_walls = true;
  const RunResult with_cap = RunForward(a, 12, capped);
  const RunResult without_cap = RunForward(b, 12, full);
  // The cap removes only floor evidence: P(floor) anywhere is no higher.
  EXPECT_LE(with_cap.wall_below_horizon_mean, without_cap.wall_below_horizon_mean + 1e-6);
  EXPECT_LT(with_cap.floor_mean, without_cap.floor_mean - 0.02);
}

// Plain walls of exactly the floor tiles' colour: the colour model has
// nothing to go on and learns the walls as floor; the defaults (dense ground
// consistency on the grout lines, column boundary at the walls' foot) keep
// the walls below the horizon lower and find the floor better.
TEST(FloorSegmenter, DefaultsRejectWallsOfTheFloorsColourBetterThanTheColourModel) {
  Scene a(11), b(11);
  a.similar_walls = b.similar_walls = true;
  a.grey_walls = b.grey_walls = true;
  const RunResult defaults = RunForward(a, 12, FloorSegmentationOptions{});
  const RunResult colour = RunForward(b, 12, ColourModelOptions());
  std::printf("[ floor ] grey walls below the horizon: P %.3f defaults, %.3f colour model; IoU "
              "%.3f, %.3f\n", defaults.wall_below_horizon_mean, colour.wall_below_horizon_mean,
              defaults.iou, colour.iou);
  // Measured: walls 0.406 against 0.492; IoU 0.896 against 0.329.
  EXPECT_LT(defaults.wall_below_horizon_mean, colour.wall_below_horizon_mean - 0.05);
  EXPECT_GT(defaults.iou, colour.iou + 0.3);
}

// Driving past a pillar, the floor behind its inner edge comes into view.
// The prediction warps the belief by the ground homography, which carries
// the pillar's non-floor pixels onto exactly that floor. Kept at the floor
// evidence's retention, that belief stays there; not kept (the default),
// the uncovered floor is floor.
TEST(FloorSegmenter, NonFloorBeliefIsNotCarriedOntoTheFloorAnOccluderUncovers) {
  const CameraIntrinsics K;
  const CameraMount mount;
  constexpr int kFrames = 24, kBack = 8;
  auto run = [&](double nonfloor_retention, double* uncovered, double* pillar_p, double* iou) {
    Scene scene(11);
    scene.pillar = true;
    FloorSegmentationOptions o;
    o.nonfloor_retention = nonfloor_retention;
    auto seg = FloorSegmenter::Create(o, K, mount);
    ASSERT_TRUE(seg.ok()) << seg.error().message;
    cv::Mat bgr, mask, gray;
    auto pose_at = [&](int i) { return WorldFromCamera(Pose2{0.04 * i, -0.015 * i, 0.0}, mount); };
    for (int i = 0; i < kFrames; ++i) {
      scene.Render(K, pose_at(i), &bgr, &mask);
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      ASSERT_TRUE(seg->Update(bgr, gray, pose_at(i)).ok());
    }
    const cv::Mat& prob = seg->FloorProbability();
    // Floor pixels of the last frame whose floor point the pillar hid from
    // the camera kBack frames back.
    const Eigen::Isometry3d now = pose_at(kFrames - 1), back = pose_at(kFrames - 1 - kBack);
    double sum = 0.0;
    int n = 0;
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        if (scene.surface.at<uchar>(v, u) != 0) continue;
        const Eigen::Vector3d d =
            now.linear() * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        const Eigen::Vector3d X = now.translation() + (-now.translation().z() / d.z()) * d;
        const Eigen::Vector3d from = back.translation(), to = X - back.translation();
        if (scene.PillarHit(from, to) < 1.0) sum += prob.at<float>(v, u), ++n;
      }
    }
    ASSERT_GT(n, 500) << "the pillar uncovers floor";
    *uncovered = sum / n;
    *pillar_p = cv::mean(prob, scene.surface == 3)[0];
    *iou = Iou(prob > 0.5f, mask);
  };
  double uncovered_kept = 0, pillar_kept = 0, iou_kept = 0;
  double uncovered = 0, pillar_p = 0, iou = 0;
  run(FloorSegmentationOptions{}.retention, &uncovered_kept, &pillar_kept, &iou_kept);
  run(FloorSegmentationOptions{}.nonfloor_retention, &uncovered, &pillar_p, &iou);
  std::printf("[ floor ] uncovered floor P %.3f (non-floor kept: %.3f), pillar P %.3f (%.3f), "
              "IoU %.3f (%.3f)\n",
              uncovered, uncovered_kept, pillar_p, pillar_kept, iou, iou_kept);
  EXPECT_EQ(FloorSegmentationOptions{}.nonfloor_retention, 0.0);
  EXPECT_LT(uncovered_kept, 0.5) << "kept, the pillar's belief covers the floor it uncovers";
  EXPECT_GT(uncovered, 0.6);
  EXPECT_GT(uncovered, uncovered_kept + 0.15);
  EXPECT_LT(pillar_p, 0.4) << "the pillar itself stays non-floor";
  // Measured: uncovered floor 0.720 (0.416 kept), pillar 0.280 (0.186),
  // IoU 0.794 (0.841). The price of not summing non-floor evidence over
  // frames is on this scene's textured walls, whose evidence per frame is
  // weak; on the rendered worlds the non-floor pixels barely moved
  // (DESIGN §2.3).
  EXPECT_GT(iou, 0.75);
}

TEST(FloorSegmenter, StationaryCameraKeepsThePrior) {
  const CameraIntrinsics K;
  const CameraMount mount;
  FloorSegmentationOptions options;
  auto seg = FloorSegmenter::Create(options, K, mount);
  ASSERT_TRUE(seg.ok());
  Scene scene(3);
  cv::Mat bgr, mask;
  const Eigen::Isometry3d pose = WorldFromCamera(Pose2{0.2, 0.0, 0.0}, mount);
  scene.Render(K, pose, &bgr, &mask);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(seg->Update(bgr, cv::Mat(), pose).ok());
  EXPECT_TRUE(seg->LastHomography().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_EQ(seg->LastStats().floor_seeds, 0);
  const cv::Mat& prob = seg->FloorProbability();
  // Rows well below / above the horizon (v = 239.5) hold the priors exactly.
  EXPECT_NEAR(prob.at<float>(400, 320), options.prior_below_horizon, 1e-5);
  EXPECT_NEAR(prob.at<float>(100, 320), options.prior_above_horizon, 1e-5);
  double min_v, max_v;
  cv::minMaxLoc(prob.rowRange(250, 480), &min_v, &max_v);
  EXPECT_NEAR(min_v, options.prior_below_horizon, 1e-5);
  EXPECT_NEAR(max_v, options.prior_below_horizon, 1e-5);
}

TEST(FloorSegmenter, LastHomographyIsTheOdometryGroundHomography) {
  const CameraIntrinsics K;
  const CameraMount mount;
  auto seg = FloorSegmenter::Create(FloorSegmentationOptions{}, K, mount);
  ASSERT_TRUE(seg.ok());
  Scene scene(4);
  cv::Mat bgr, mask;
  const Eigen::Isometry3d a = WorldFromCamera(Pose2{0.0, 0.0, 0.0}, mount);
  const Eigen::Isometry3d b = WorldFromCamera(Pose2{0.05, 0.01, 0.02}, mount);
  scene.Render(K, a, &bgr, &mask);
  ASSERT_TRUE(seg->Update(bgr, cv::Mat(), a).ok());
  EXPECT_TRUE(seg->LastHomography().isApprox(Eigen::Matrix3d::Identity()));
  const cv::Mat first = seg->FloorProbability().clone();
  scene.Render(K, b, &bgr, &mask);
  ASSERT_TRUE(seg->Update(bgr, cv::Mat(), b).ok());
  EXPECT_TRUE(seg->LastHomography().isApprox(GroundHomographyFromPoses(K, a, b), 1e-12));
  EXPECT_EQ(cv::norm(seg->PreviousFloorProbability(), first, cv::NORM_INF), 0.0);
}

// Felzenszwalb & Huttenlocher as FloorSegmenter::Segment documents it, in
// plain per-edge loops (the implementation before the faster one): the
// 4-connected edges in raster order (right, then down), weights quantised
// to half grey levels, a stable sort by weight, the adaptive-threshold
// merge, the min-size pass, labels numbered in raster order of first
// appearance.
cv::Mat PlainFelzenszwalbLabels(const cv::Mat& image, double sigma, float k, int min_size) {
  cv::Mat img = image;
  if (sigma > 0.0) cv::GaussianBlur(image, img, cv::Size(0, 0), sigma);
  const int w = img.cols, h = img.rows, n = w * h, ch = img.channels();
  struct Edge {
    int a, b, bucket;
  };
  std::vector<Edge> edges;
  auto bucket = [&](const uchar* p, const uchar* q) {
    int s = 0;
    for (int c = 0; c < ch; ++c) s += (p[c] - q[c]) * (p[c] - q[c]);
    return static_cast<int>(std::sqrt(static_cast<float>(s)) * 2.0f);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const uchar* p = img.ptr<uchar>(y) + x * ch;
      if (x + 1 < w) edges.push_back({y * w + x, y * w + x + 1, bucket(p, p + ch)});
      if (y + 1 < h) edges.push_back({y * w + x, (y + 1) * w + x, bucket(p, img.ptr<uchar>(y + 1) + x * ch)});
    }
  }
  std::stable_sort(edges.begin(), edges.end(),
                   [](const Edge& a, const Edge& b) { return a.bucket < b.bucket; });
  std::vector<int> parent(n), size(n, 1);
  std::vector<float> threshold(n, k);
  for (int i = 0; i < n; ++i) parent[i] = i;
  std::function<int(int)> find = [&](int i) { return parent[i] == i ? i : parent[i] = find(parent[i]); };
  auto join = [&](int a, int b) {
    if (size[a] < size[b]) std::swap(a, b);
    parent[b] = a;
    size[a] += size[b];
    return a;
  };
  for (const Edge& e : edges) {
    const float wgt = static_cast<float>(e.bucket) / 2.0f;
    const int a = find(e.a), b = find(e.b);
    if (a != b && wgt <= threshold[a] && wgt <= threshold[b]) {
      const int root = join(a, b);
      threshold[root] = wgt + k / static_cast<float>(size[root]);
    }
  }
  for (const Edge& e : edges) {
    const int a = find(e.a), b = find(e.b);
    if (a != b && (size[a] < min_size || size[b] < min_size)) join(a, b);
  }
  cv::Mat labels(h, w, CV_32SC1);
  std::vector<int> compact(n, -1);
  int next = 0;
  for (int i = 0; i < n; ++i) {
    const int root = find(i);
    if (compact[root] < 0) compact[root] = next++;
    labels.at<int>(i / w, i % w) = compact[root];
  }
  return labels;
}

// The segmenter's labels (at working scale 1, so that its input is the
// frame itself) are exactly those of the plain loops, on colour and grey
// frames, with segments below the minimum size left after the merge (the
// min-size pass does work) and without smoothing.
// With the segment support and the colour model off (the defaults) nothing
// reads the segments, so none are computed; either one turns them on.
TEST(FloorSegmenter, SegmentsOnlyWhenSomethingReadsThem) {
  const CameraIntrinsics K;
  const CameraMount mount;
  Scene scene(7);
  cv::Mat bgr, mask, gray;
  for (const double support : {0.0, 1.0}) {
    FloorSegmentationOptions options;
    ASSERT_EQ(options.segment_support_log_odds, 0.0);
    ASSERT_EQ(options.appearance_log_odds, 0.0);
    options.segment_support_log_odds = support;
    auto seg = FloorSegmenter::Create(options, K, mount);
    ASSERT_TRUE(seg.ok());
    for (int i = 0; i < 3; ++i) {
      const Eigen::Isometry3d pose = WorldFromCamera(Pose2{0.05 * i, 0.0, 0.0}, mount);
      scene.Render(K, pose, &bgr, &mask);
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      ASSERT_TRUE(seg->Update(bgr, gray, pose).ok());
    }
    ASSERT_TRUE(seg->LastStats().updated);
    EXPECT_EQ(seg->SegmentLabels().empty(), support == 0.0) << support;
    EXPECT_EQ(seg->LastStats().segments == 0, support == 0.0) << support;
  }
}

TEST(FloorSegmenter, SegmentLabelsAreThoseOfThePlainFelzenszwalbLoops) {
  const CameraIntrinsics K;
  const CameraMount mount;
  Scene scene(7);
  cv::Mat bgr, mask;
  const Eigen::Isometry3d a = WorldFromCamera(Pose2{0.0, 0.0, 0.0}, mount);
  const Eigen::Isometry3d b = WorldFromCamera(Pose2{0.05, 0.0, 0.01}, mount);
  struct Case {
    bool grey;
    double sigma, k;
    int min_size;
  };
  for (const Case& c : {Case{false, 0.5, 200.0, 20}, Case{true, 0.5, 200.0, 20},
                        Case{false, 0.0, 60.0, 50}, Case{true, 1.0, 500.0, 5}}) {
    SCOPED_TRACE(std::string(c.grey ? "grey" : "colour") + ", sigma " + std::to_string(c.sigma) +
                 ", k " + std::to_string(c.k) + ", min size " + std::to_string(c.min_size));
    FloorSegmentationOptions options;
    options.segment_support_log_odds = 1.0;  // off by default: nothing would segment
    options.working_scale = 1.0;
    options.felzenszwalb_sigma = c.sigma;
    options.felzenszwalb_k = c.k;
    options.felzenszwalb_min_size = c.min_size;
    auto seg = FloorSegmenter::Create(options, K, mount);
    ASSERT_TRUE(seg.ok());
    cv::Mat frame;
    for (const Eigen::Isometry3d& pose : {a, b}) {
      scene.Render(K, pose, &bgr, &mask);
      // Sensor-like noise, so that the edge weights spread over many buckets.
      cv::Mat noise(bgr.size(), bgr.type());
      cv::RNG rng(11);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, 6.0);
      cv::add(bgr, noise, bgr);
      frame = bgr;
      if (c.grey) cv::cvtColor(bgr, frame, cv::COLOR_BGR2GRAY);
      ASSERT_TRUE(seg->Update(frame, cv::Mat(), pose).ok());
    }
    ASSERT_TRUE(seg->LastStats().updated);
    const cv::Mat expected =
        PlainFelzenszwalbLabels(frame, c.sigma, static_cast<float>(c.k), c.min_size);
    const cv::Mat& labels = seg->SegmentLabels();
    ASSERT_EQ(labels.size(), expected.size());
    EXPECT_EQ(cv::countNonZero(labels != expected), 0);
    double max_label = 0.0;
    cv::minMaxLoc(expected, nullptr, &max_label);
    EXPECT_EQ(seg->LastStats().segments, static_cast<int>(max_label) + 1);
    EXPECT_GT(max_label, 10.0);  // a non-trivial segmentation
  }
}

TEST(FloorSegmenter, OracleModeReportsTheMask) {
  const CameraIntrinsics K;
  FloorSegmentationOptions options;
  options.oracle_mode = true;
  auto seg = FloorSegmenter::Create(options, K, CameraMount{});
  ASSERT_TRUE(seg.ok());
  cv::Mat bgr(K.height, K.width, CV_8UC3, cv::Scalar(50, 60, 70));
  const Eigen::Isometry3d pose = WorldFromCamera(Pose2{}, CameraMount{});
  const Status no_mask = seg->Update(bgr, cv::Mat(), pose);
  ASSERT_FALSE(no_mask.ok());
  EXPECT_EQ(no_mask.error().message,
            "FloorSegmenter::Update: oracle mode needs a mask: call SetOracleMask() first");
  cv::Mat mask = cv::Mat::zeros(K.height, K.width, CV_8UC1);
  mask.rowRange(300, 480).setTo(255);
  ASSERT_TRUE(seg->SetOracleMask(mask).ok());
  ASSERT_TRUE(seg->Update(bgr, cv::Mat(), pose).ok());
  const cv::Mat& prob = seg->FloorProbability();
  EXPECT_EQ(cv::countNonZero(prob == 0.98f), 180 * K.width);
  EXPECT_EQ(cv::countNonZero(prob == 0.02f), 300 * K.width);
  EXPECT_EQ(cv::countNonZero((prob > 0.5f) != mask), 0);
}

TEST(FloorSegmenter, OracleMaskOutsideOracleModeIsAnError) {
  const CameraIntrinsics K;
  auto seg = FloorSegmenter::Create(FloorSegmentationOptions{}, K, CameraMount{});
  ASSERT_TRUE(seg.ok());
  const Status s = seg->SetOracleMask(cv::Mat::zeros(K.height, K.width, CV_8UC1));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            "FloorSegmenter::SetOracleMask: only allowed with "
            "FloorSegmentationOptions::oracle_mode = true (an ablation mode); the detector must "
            "segment the floor from images and odometry");
}

TEST(FloorSegmenter, RejectsBadInput) {
  const CameraIntrinsics K;
  auto seg = FloorSegmenter::Create(FloorSegmentationOptions{}, K, CameraMount{});
  ASSERT_TRUE(seg.ok());
  const Eigen::Isometry3d pose = WorldFromCamera(Pose2{}, CameraMount{});
  const Status size = seg->Update(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0)), cv::Mat(), pose);
  ASSERT_FALSE(size.ok());
  EXPECT_EQ(size.error().message,
            "FloorSegmenter::Update: the image must be CV_8UC3 or CV_8UC1 of 640x480 pixels (the "
            "calibration's size), got type 16 of 320x240");
  Eigen::Isometry3d under = pose;
  under.translation().z() = -0.1;
  const Status below =
      seg->Update(cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(0)), cv::Mat(), under);
  ASSERT_FALSE(below.ok());
  EXPECT_EQ(below.error().message,
            "FloorSegmenter::Update: the odometry puts the camera at z = -0.1 m, on or below the "
            "floor; world_from_camera must have world z up and the floor at z = 0");
}

TEST(FloorSegmentationOptions, CheckMessagesNameTheField) {
  EXPECT_TRUE(FloorSegmentationOptions{}.Check().ok());
  auto message = [](auto mutate) {
    FloorSegmentationOptions o;
    mutate(o);
    const Status s = o.Check();
    return s.ok() ? std::string("ok") : s.error().message;
  };
  EXPECT_EQ(message([](auto& o) { o.working_scale = 0.0; }),
            "floor_segmentation.working_scale: must be in (0, 1], got 0");
  EXPECT_EQ(message([](auto& o) { o.lk_window = 8; }),
            "floor_segmentation.lk_window: must be an odd number >= 3, got 8");
  EXPECT_EQ(message([](auto& o) { o.nonfloor_residual_px = 1.0; }),
            "floor_segmentation.nonfloor_residual_px: must be >= seed_residual_px, got 1");
  EXPECT_EQ(message([](auto& o) { o.felzenszwalb_k = -5; }),
            "floor_segmentation.felzenszwalb_k: must be > 0, got -5");
  EXPECT_EQ(message([](auto& o) { o.retention = 1.5; }),
            "floor_segmentation.retention: must be in (0, 1], got 1.5");
  EXPECT_EQ(message([](auto& o) { o.nonfloor_retention = -0.1; }),
            "floor_segmentation.nonfloor_retention: must be in [0, 1], got -0.1");
  EXPECT_EQ(message([](auto& o) { o.prior_below_horizon = 1.0; }),
            "floor_segmentation.prior_below_horizon: must be in (0, 1), got 1");
  EXPECT_EQ(message([](auto& o) { o.footprint_rows = 0.4; }),
            "floor_segmentation.footprint_rows: must be in (0.5, 1), got 0.4");
  EXPECT_EQ(message([](auto& o) { o.footprint_cols = 0.0; }),
            "floor_segmentation.footprint_cols: must be in (0, 1], got 0");
  EXPECT_EQ(message([](auto& o) { o.column_log_odds = -1.0; }),
            "floor_segmentation.column_log_odds: must be >= 0, got -1");
  EXPECT_EQ(message([](auto& o) { o.appearance_floor_cap = 1.5; }),
            "floor_segmentation.appearance_floor_cap: must be in [0, 1], got 1.5");
  EXPECT_EQ(message([](auto& o) { o.shading_normalisation_sigma = -1.0; }),
            "floor_segmentation.shading_normalisation_sigma: must be in [0, 50] pixels, got -1");
  EXPECT_EQ(message([](auto& o) { o.ground_consistency_log_odds = -0.5; }),
            "floor_segmentation.ground_consistency_log_odds: must be >= 0, got -0.5");
  EXPECT_EQ(message([](auto& o) { o.ground_consistency_min_gradient = 0.0; }),
            "floor_segmentation.ground_consistency_min_gradient: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.ground_consistency_agree = 0.0; }),
            "floor_segmentation.ground_consistency_agree: must be > 0, got 0");
  EXPECT_EQ(message([](auto& o) { o.ground_consistency_disagree = 0.25; }),
            "floor_segmentation.ground_consistency_disagree: must be >= ground_consistency_agree "
            "and finite, got 0.25");
  EXPECT_EQ(message([](auto& o) { o.column_jump_px = 0; }),
            "floor_segmentation.column_jump_px: must be >= 1 pixel, got 0");
  FloorSegmentationOptions bad;
  bad.max_log_odds = 0.0;
  auto seg = FloorSegmenter::Create(bad, CameraIntrinsics{}, CameraMount{});
  ASSERT_FALSE(seg.ok());
  EXPECT_EQ(seg.error().message, "floor_segmentation.max_log_odds: must be > 0 and finite, got 0");
}

}  // namespace
}  // namespace monofrontier::detector

namespace monofrontier::detector {
namespace {

// Prints per-stage timings (median over 5 passes of a 12-frame forward
// sequence, frames rendered beforehand); asserts nothing about time.
TEST(FloorSegmenter, PrintsTimings) {
  const CameraIntrinsics K;
  const CameraMount mount;
  Scene scene(5);
  std::vector<cv::Mat> images, grays;
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 12; ++i) {
    cv::Mat bgr, mask, gray;
    poses.push_back(WorldFromCamera(Pose2{0.05 * i, 0.0, 0.0}, mount));
    scene.Render(K, poses.back(), &bgr, &mask);
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    images.push_back(bgr);
    grays.push_back(gray);
  }
  std::vector<double> seeds, segmentation, total;
  for (int pass = 0; pass < 5; ++pass) {
    auto seg = FloorSegmenter::Create(FloorSegmentationOptions{}, K, mount);
    ASSERT_TRUE(seg.ok());
    for (size_t i = 0; i < images.size(); ++i) {
      ASSERT_TRUE(seg->Update(images[i], grays[i], poses[i]).ok());
      if (!seg->LastStats().updated) continue;
      seeds.push_back(seg->LastStats().seeds_ms);
      segmentation.push_back(seg->LastStats().segmentation_ms);
      total.push_back(seg->LastStats().total_ms);
    }
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf("[ floor ] median ms per update at 640x480 (default working scale): seeds %.2f, "
              "segmentation %.2f, total %.2f\n",
              median(seeds), median(segmentation), median(total));
}

}  // namespace
}  // namespace monofrontier::detector
