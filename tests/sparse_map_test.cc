// The sparse-map baseline without OpenGL: the occupancy-grid recipe on
// synthetic map points, the tracker and triangulation on synthetic images
// of a textured plane, error messages word for word, determinism, and the
// baseline metrics on hand-built masks.

#include "baseline/sparse_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "baseline/occupancy_grid.h"
#include "oracle/oracle.h"
#include "scoring/sparse_map_metrics.h"

namespace monofrontier::baseline {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// A 2 m x 2 m grid of 0.05 m cells with its corner at the world origin.
OccupancyGridOptions SmallGrid() {
  OccupancyGridOptions o;
  o.grid.origin = Vector2d(0, 0);
  o.grid.cols = 40;
  o.grid.rows = 40;
  o.grid.cell_m = 0.05;
  return o;
}

// World point at the centre of cell (col, row), at height z.
Vector3d At(int col, int row, double z) {
  return Vector3d(0.05 * col + 0.025, 0.05 * row + 0.025, z);
}

uint8_t Cell(const OccupancyGrid& g, int col, int row) { return g.Grid().at<uint8_t>(row, col); }

OccupancyGrid MakeGrid(const OccupancyGridOptions& o = SmallGrid()) {
  auto g = OccupancyGrid::Create(o);
  EXPECT_TRUE(g.ok()) << g.error().message;
  return std::move(g).value();
}

TEST(OccupancyGrid, RayFreesCellsBeforeAnInBandPointWhichIsOccupied) {
  OccupancyGrid g = MakeGrid();
  g.Integrate(At(0, 20, 0.3), {At(30, 20, 0.2)});
  for (int c = 0; c < 30; ++c) EXPECT_EQ(Cell(g, c, 20), kCellFree) << c;
  EXPECT_EQ(Cell(g, 30, 20), kCellOccupied);
  EXPECT_EQ(Cell(g, 31, 20), kCellUnknown);
  EXPECT_EQ(Cell(g, 10, 19), kCellUnknown);  // nothing else is freed
  EXPECT_EQ(Cell(g, 10, 21), kCellUnknown);
  EXPECT_EQ(g.free_cells(), 30);
  EXPECT_EQ(g.occupied_cells(), 1);
}

TEST(OccupancyGrid, DiagonalRayIsBresenham) {
  OccupancyGrid g = MakeGrid();
  g.Integrate(At(2, 3, 0.3), {At(12, 8, 1.0)});
  // Bresenham from (2, 3) to (12, 8): 10 steps in x, every second one in y.
  EXPECT_EQ(g.free_cells(), 10);
  EXPECT_EQ(Cell(g, 2, 3), kCellFree);
  EXPECT_EQ(Cell(g, 12, 8), kCellUnknown);  // the point's own cell: not freed, not in band
}

TEST(OccupancyGrid, HeightBandDecidesOccupiedButEveryPointFrees) {
  OccupancyGrid g = MakeGrid();
  // One scan per point so that rays never cross other points' cells.
  const double heights[] = {0.0, 0.049, 0.05, 0.3, 0.45, 0.451, 2.4};
  const uint8_t expected[] = {kCellUnknown,  kCellUnknown, kCellOccupied, kCellOccupied,
                              kCellOccupied, kCellUnknown, kCellUnknown};
  for (int i = 0; i < 7; ++i) {
    const int row = 2 + 5 * i;
    g.Integrate(At(0, row, 0.3), {At(20, row, heights[i])});
    EXPECT_EQ(Cell(g, 20, row), expected[i]) << "z = " << heights[i];
    EXPECT_EQ(Cell(g, 19, row), kCellFree) << "z = " << heights[i];
  }
}

TEST(OccupancyGrid, HitWinsOverMissInOneScanAndLogOddsAccumulate) {
  OccupancyGrid g = MakeGrid();
  // The far point's ray crosses the near point's cell in the same scan.
  g.Integrate(At(0, 20, 0.3), {At(20, 20, 0.2), At(30, 20, 0.0)});
  EXPECT_EQ(Cell(g, 20, 20), kCellOccupied);
  EXPECT_FLOAT_EQ(g.LogOdds().at<float>(20, 20), 0.85f);
  EXPECT_EQ(Cell(g, 25, 20), kCellFree);
  // A later scan of the far point alone: one miss, 0.85 - 0.4 = 0.45 < 0.5.
  g.Integrate(At(0, 20, 0.3), {At(30, 20, 0.0)});
  EXPECT_EQ(Cell(g, 20, 20), kCellUnknown);
  // Duplicate points in one scan update a cell once.
  g.Integrate(At(0, 10, 0.3), {At(5, 10, 0.0), At(5, 10, 0.0), At(5, 10, 0.0)});
  EXPECT_FLOAT_EQ(g.LogOdds().at<float>(10, 2), -0.4f);
  // Clamped at log_odds_min.
  for (int i = 0; i < 10; ++i) g.Integrate(At(0, 10, 0.3), {At(5, 10, 0.0)});
  EXPECT_FLOAT_EQ(g.LogOdds().at<float>(10, 2), -2.0f);
}

TEST(OccupancyGrid, IgnoresPointsBeyondRangeAndNonFinitePoints) {
  OccupancyGridOptions o = SmallGrid();
  o.max_range_m = 1.0;
  OccupancyGrid g = MakeGrid(o);
  g.Integrate(At(0, 20, 0.3), {At(21, 20, 0.2), Vector3d(NAN, 1, 0.2)});  // 1.05 m away
  EXPECT_EQ(g.free_cells(), 0);
  EXPECT_EQ(g.occupied_cells(), 0);
  g.Integrate(At(0, 20, 0.3), {At(19, 20, 0.2)});  // 0.95 m: used
  EXPECT_EQ(g.free_cells(), 19);
}

TEST(OccupancyGrid, PointsOutsideTheGridFreeOnlyInsideCells) {
  OccupancyGrid g = MakeGrid();
  g.Integrate(At(30, 20, 0.3), {At(45, 20, 0.2)});
  EXPECT_EQ(g.free_cells(), 10);  // cols 30..39
  EXPECT_EQ(g.occupied_cells(), 0);
}

TEST(OccupancyGrid, FrontierCellsAreFreeCellsNextToUnknown) {
  OccupancyGrid g = MakeGrid();
  // A fan of rays fills a free block; its inner cells have no unknown
  // neighbour, the block's rim does.
  std::vector<Vector3d> points;
  for (int row = 10; row <= 30; ++row) points.push_back(At(30, row, 0.0));
  for (int i = 0; i < 3; ++i) g.Integrate(At(20, 20, 0.3), points);
  const cv::Mat& mask = g.FrontierMask();
  EXPECT_EQ(Cell(g, 25, 20), kCellFree);
  EXPECT_EQ(mask.at<uint8_t>(20, 25), 0);    // interior
  EXPECT_EQ(mask.at<uint8_t>(20, 29), 255);  // next to the unknown point cells
  EXPECT_EQ(mask.at<uint8_t>(20, 20), 255);  // the camera cell: unknown behind it
  for (int r = 0; r < 40; ++r) {
    for (int c = 0; c < 40; ++c) {
      if (mask.at<uint8_t>(r, c) == 0) continue;
      EXPECT_EQ(Cell(g, c, r), kCellFree);
      bool unknown_neighbour = false;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          unknown_neighbour |= Cell(g, c + dc, r + dr) == kCellUnknown;
        }
      }
      EXPECT_TRUE(unknown_neighbour) << c << "," << r;
    }
  }
  ASSERT_EQ(g.Frontiers().size(), 1u);  // one 8-connected rim
  EXPECT_EQ(g.frontier_cells(), static_cast<int>(g.Frontiers()[0].cells.size()));
}

TEST(OccupancyGrid, RegionSizeAndCentroid) {
  OccupancyGrid g = MakeGrid();
  g.Integrate(At(0, 20, 0.3), {At(30, 20, 0.0)});
  ASSERT_EQ(g.Frontiers().size(), 1u);
  const FrontierRegion& region = g.Frontiers()[0];
  EXPECT_EQ(region.cells.size(), 30u);
  EXPECT_NEAR(region.size_m, 1.5, 1e-12);
  EXPECT_NEAR(region.centroid.x(), 0.05 * 14.5 + 0.025, 1e-12);
  EXPECT_NEAR(region.centroid.y(), 1.025, 1e-12);
  EXPECT_EQ(region.cells.front(), Eigen::Vector2i(0, 20));
}

TEST(OccupancyGrid, NoFrontierWithinTheInflationRadiusOfAnOccupiedCell) {
  OccupancyGrid g = MakeGrid();
  g.Integrate(At(0, 20, 0.3), {At(30, 20, 0.2)});
  // 0.18 m: cells 27..29 (0.15, 0.10, 0.05 m from the occupied cell) are
  // free but not frontier; cell 26 (0.20 m) is.
  for (int c = 27; c < 30; ++c) {
    EXPECT_EQ(Cell(g, c, 20), kCellFree);
    EXPECT_EQ(g.FrontierMask().at<uint8_t>(20, c), 0) << c;
  }
  EXPECT_EQ(g.FrontierMask().at<uint8_t>(20, 26), 255);
  EXPECT_EQ(g.frontier_cells(), 27);

  OccupancyGridOptions o = SmallGrid();
  o.inflation_radius_m = 0.0;
  OccupancyGrid none = MakeGrid(o);
  none.Integrate(At(0, 20, 0.3), {At(30, 20, 0.2)});
  EXPECT_EQ(none.frontier_cells(), 30);
}

TEST(OccupancyGrid, MinFrontierSizeKeepsTenCellsAndDropsNine) {
  // 0.5 m at 0.05 m: a region of 10 cells is kept, one of 9 is not.
  OccupancyGrid g = MakeGrid();
  g.Integrate(At(0, 5, 0.3), {At(10, 5, 0.0)});   // frees cols 0..9: 10 cells
  g.Integrate(At(0, 30, 0.3), {At(9, 30, 0.0)});  // 9 cells
  ASSERT_EQ(g.Frontiers().size(), 1u);
  EXPECT_EQ(g.Frontiers()[0].cells.front().y(), 5);
  EXPECT_EQ(g.FrontierMask().at<uint8_t>(30, 3), 0);
  EXPECT_EQ(g.frontier_cells(), 10);

  OccupancyGridOptions o = SmallGrid();
  o.min_frontier_size_m = 0.0;
  OccupancyGrid all = MakeGrid(o);
  all.Integrate(At(0, 30, 0.3), {At(1, 30, 0.0)});
  EXPECT_EQ(all.Frontiers().size(), 1u);  // a single cell is a region
}

TEST(OccupancyGrid, HasFrontierNearIsExactAndInclusive) {
  OccupancyGrid g = MakeGrid();
  g.Integrate(At(0, 20, 0.3), {At(30, 20, 0.0)});
  // Frontier cell centres lie on y = 1.025, x = 0.025 .. 1.475.
  EXPECT_TRUE(g.HasFrontierNear(Vector2d(0.275, 1.525), 0.5));
  EXPECT_FALSE(g.HasFrontierNear(Vector2d(0.275, 1.525), 0.4999));
  EXPECT_TRUE(g.HasFrontierNear(Vector2d(1.475 + 0.3, 1.025 + 0.4), 0.5));  // 3-4-5
  EXPECT_FALSE(g.HasFrontierNear(Vector2d(1.475 + 0.3, 1.025 + 0.4), 0.499));
  EXPECT_TRUE(g.HasFrontierNear(Vector2d(0.025, 1.025), 0.0));  // a centre itself
  EXPECT_FALSE(g.HasFrontierNear(Vector2d(0.03, 1.025), 0.0));
  EXPECT_FALSE(g.HasFrontierNear(Vector2d(-5, -5), 0.5));  // outside the grid
  EXPECT_FALSE(g.HasFrontierNear(Vector2d(NAN, 0), 0.5));
}

TEST(OccupancyGrid, AutomaticGridIsCentredOnTheFirstCamera) {
  OccupancyGridOptions o;
  OccupancyGrid g = MakeGrid(o);
  EXPECT_FALSE(g.allocated());
  EXPECT_TRUE(g.Grid().empty());
  EXPECT_FALSE(g.HasFrontierNear(Vector2d(0, 0), 1.0));
  g.Integrate(Vector3d(3.0, -2.0, 0.3), {Vector3d(4.0, -2.0, 0.2)});
  EXPECT_EQ(g.spec().cols, 400);
  EXPECT_EQ(g.spec().rows, 400);
  EXPECT_NEAR(g.spec().origin.x(), -7.0, 1e-12);
  EXPECT_NEAR(g.spec().origin.y(), -12.0, 1e-12);
  EXPECT_EQ(g.CellOf(Vector2d(3.01, -1.99)), Eigen::Vector2i(200, 200));
  EXPECT_EQ(g.occupied_cells(), 1);
}

TEST(OccupancyGrid, ImageIsTopDownWithWorldYUp) {
  OccupancyGrid g = MakeGrid();
  g.Integrate(At(0, 0, 0.3), {At(20, 0, 0.2)});  // row 0 = smallest y
  const cv::Mat image = g.Image(2);
  ASSERT_EQ(image.type(), CV_8UC3);
  ASSERT_EQ(image.size(), cv::Size(80, 80));
  EXPECT_EQ(image.at<cv::Vec3b>(79, 40 + 1), cv::Vec3b(0, 0, 0));   // occupied, bottom row
  EXPECT_EQ(image.at<cv::Vec3b>(79, 10), cv::Vec3b(255, 0, 255));   // frontier: magenta
  EXPECT_EQ(image.at<cv::Vec3b>(0, 10), cv::Vec3b(128, 128, 128));  // unknown: grey
}

TEST(OccupancyGrid, OptionErrorsWordForWord) {
  OccupancyGridOptions o;
  o.grid.cell_m = 0;
  EXPECT_EQ(o.Check().error().message, "grid.cell_m: must be > 0 metres, got 0");
  o = OccupancyGridOptions();
  o.grid.cols = 10;
  EXPECT_EQ(o.Check().error().message,
            "grid.cols, grid.rows: must both be > 0, or both 0 (automatic), got 10 x 0");
  o = OccupancyGridOptions();
  o.grid.cell_m = 0.001;
  EXPECT_EQ(o.Check().error().message,
            "grid: 4e+08 cells is too many (at most 16000000): raise cell_m");
  o = OccupancyGridOptions();
  o.band_max_m = 0.01;
  EXPECT_EQ(o.Check().error().message, "band_max_m: must be > band_min_m (0.05), got 0.01");
  o = OccupancyGridOptions();
  o.free_threshold = 0.1;
  EXPECT_EQ(o.Check().error().message,
            "free_threshold: must be in [log_odds_min = -2, 0), got 0.1");
  o = OccupancyGridOptions();
  o.min_frontier_size_m = NAN;
  EXPECT_EQ(o.Check().error().message, "min_frontier_size_m: must be finite, got nan");
  EXPECT_TRUE(OccupancyGridOptions().Check().ok());
}

// ---- SparseMap on synthetic images -----------------------------------------

// A textured vertical wall on the plane x = kWallX (world), y in
// [-5, 5] m, z in [0, 2.5] m, seen by the default camera; everything else
// a uniform grey. Same seed, same images.
constexpr double kWallX = 3.0;
constexpr double kTexturePerM = 200.0;  // texture pixels per metre

cv::Mat WallTexture() {
  cv::Mat noise(static_cast<int>(2.5 * kTexturePerM), static_cast<int>(10 * kTexturePerM), CV_8UC1);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3.0);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  return noise;
}

cv::Mat RenderWall(const cv::Mat& texture, const Eigen::Isometry3d& world_from_camera,
                   const CameraIntrinsics& k) {
  // Texture pixel (u, v, 1) -> world (kWallX, -5 + u / s, 2.5 - v / s, 1).
  Eigen::Matrix<double, 4, 3> m;
  m << 0, 0, kWallX, 1 / kTexturePerM, 0, -5, 0, -1 / kTexturePerM, 2.5, 0, 0, 1;
  const Eigen::Matrix<double, 3, 4> cam = world_from_camera.inverse().matrix().topRows<3>();
  const Eigen::Matrix3d h = k.K() * cam * m;
  cv::Mat hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) hcv.at<double>(r, c) = h(r, c);
  }
  cv::Mat image;
  cv::warpPerspective(texture, image, hcv, cv::Size(k.width, k.height), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(120));
  return image;
}

// The camera drives 1 cm per frame along world y, looking along +x at the wall.
Eigen::Isometry3d PoseAt(int frame) {
  return WorldFromCamera(Pose2{0.0, -0.4 + 0.01 * frame, 0.0}, CameraMount{});
}

std::unique_ptr<SparseMap> RunWall(int frames, const SparseMapOptions& options = {}) {
  auto map = SparseMap::Create(options, CameraIntrinsics{}, CameraMount{});
  EXPECT_TRUE(map.ok()) << map.error().message;
  const cv::Mat texture = WallTexture();
  for (int i = 0; i < frames; ++i) {
    const Status s =
        (*map)->Process(RenderWall(texture, PoseAt(i), CameraIntrinsics{}), PoseAt(i), i / 30.0);
    EXPECT_TRUE(s.ok()) << s.error().message;
  }
  return std::move(map).value();
}

TEST(SparseMap, TriangulatesATexturedWallWhereItIs) {
  const auto map = RunWall(60);
  const MapStats stats = map->stats();
  EXPECT_EQ(stats.frames, 60);
  EXPECT_GE(stats.keyframes, 5);  // frames 0, 10, ..., 50: every 0.1 m (to rounding)
  EXPECT_LE(stats.keyframes, 6);
  EXPECT_GT(stats.tracked_features, 200);
  ASSERT_GT(stats.map_points, 200);
  int on_wall = 0;
  for (const Vector3d& p : map->MapPoints()) on_wall += std::abs(p.x() - kWallX) < 0.05;
  // Perfect odometry and images: at least 95 % within 5 cm of the plane.
  EXPECT_GE(on_wall, 0.95 * stats.map_points) << on_wall << " of " << stats.map_points;
  EXPECT_GT(stats.points_in_band, 20);
  // Occupied cells lie on the wall, the floor before it is free.
  const OccupancyGrid& grid = map->occupancy_grid();
  const Eigen::Vector2i front = grid.CellOf(Vector2d(1.5, 0.0));
  EXPECT_EQ(map->Grid().at<uint8_t>(front.y(), front.x()), kCellFree);
  EXPECT_GT(stats.occupied_cells, 10);
  int occupied_off_wall = 0;
  for (int r = 0; r < map->Grid().rows; ++r) {
    for (int c = 0; c < map->Grid().cols; ++c) {
      if (map->Grid().at<uint8_t>(r, c) != kCellOccupied) continue;
      occupied_off_wall += std::abs(grid.CellCenter(c, r).x() - kWallX) > 0.1;
    }
  }
  EXPECT_LE(occupied_off_wall, stats.occupied_cells / 20);
  EXPECT_EQ(map->GridImage(1).size(), cv::Size(400, 400));
}

TEST(SparseMap, PlainImagesGiveNoFeaturesAndNoMap) {
  auto map = SparseMap::Create(SparseMapOptions{}, CameraIntrinsics{}, CameraMount{});
  ASSERT_TRUE(map.ok());
  const cv::Mat plain(480, 640, CV_8UC3, cv::Scalar(90, 100, 110));
  for (int i = 0; i < 20; ++i) ASSERT_TRUE((*map)->Process(plain, PoseAt(i), i / 30.0).ok());
  const MapStats stats = (*map)->stats();
  EXPECT_EQ(stats.tracked_features, 0);
  EXPECT_EQ(stats.map_points, 0);
  EXPECT_EQ(stats.free_cells, 0);  // nothing but rays marks free space
  EXPECT_EQ(stats.frontier_cells, 0);
}

TEST(SparseMap, SameInputSameBytes) {
  const auto a = RunWall(30);
  const auto b = RunWall(30);
  const auto pa = a->MapPoints(), pb = b->MapPoints();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(pa[i], pb[i]) << i;  // bitwise
  EXPECT_EQ(cv::norm(a->Grid(), b->Grid(), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a->occupancy_grid().LogOdds(), b->occupancy_grid().LogOdds(), cv::NORM_INF),
            0.0);
  EXPECT_EQ(cv::norm(a->FrontierMask(), b->FrontierMask(), cv::NORM_INF), 0.0);
}

TEST(SparseMap, ExplicitGridSpecIsUsedAsGiven) {
  SparseMapOptions o;
  o.grid.grid.origin = Vector2d(-1.0, -2.0);
  o.grid.grid.cols = 100;
  o.grid.grid.rows = 80;
  auto map = SparseMap::Create(o, CameraIntrinsics{}, CameraMount{});
  ASSERT_TRUE(map.ok());
  EXPECT_EQ((*map)->Grid().size(), cv::Size(100, 80));
  (*map)->IntegratePoints(Vector3d(0.0, 0.0, 0.3), {Vector3d(1.0, 0.0, 0.2)});
  EXPECT_EQ((*map)->stats().occupied_cells, 1);
  EXPECT_EQ((*map)->stats().free_cells, 20);
  EXPECT_TRUE((*map)->MapPoints().empty());  // integrated, not added to the map
  EXPECT_EQ((*map)->Frontiers().size(), 1u);
  EXPECT_TRUE((*map)->HasFrontierNear(Vector2d(0.5, 0.3), 0.3));
}

TEST(SparseMap, ProcessErrorsWordForWord) {
  auto created = SparseMap::Create(SparseMapOptions{}, CameraIntrinsics{}, CameraMount{});
  ASSERT_TRUE(created.ok());
  SparseMap& map = **created;
  const Eigen::Isometry3d pose = PoseAt(0);
  EXPECT_EQ(map.Process(cv::Mat(240, 320, CV_8UC3), pose, 0.0).error().message,
            "sparse_map: image is 320x240 but the camera is 640x480");
  EXPECT_EQ(map.Process(cv::Mat(480, 640, CV_16UC1), pose, 0.0).error().message,
            "sparse_map: images must be 8-bit BGR or grey");
  Eigen::Isometry3d bad = pose;
  bad.translation().x() = NAN;
  EXPECT_EQ(map.Process(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), bad, 0.0).error().message,
            "sparse_map: odometry pose is not finite");
  EXPECT_EQ(map.stats().frames, 0);  // errors leave the map unchanged
  ASSERT_TRUE(map.Process(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), pose, 0.5).ok());
  EXPECT_EQ(map.Process(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), pose, 0.5).error().message,
            "sparse_map: timestamp 0.5 is not after the previous frame's 0.5");
  EXPECT_EQ(map.Process(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), pose, 0.25).error().message,
            "sparse_map: timestamp 0.25 is not after the previous frame's 0.5");
  EXPECT_EQ(map.stats().frames, 1);
}

TEST(SparseMap, OptionErrorsWordForWord) {
  SparseMapOptions o;
  o.max_features = 0;
  EXPECT_EQ(o.Check().error().message, "sparse_map.max_features: must be >= 1, got 0");
  o = SparseMapOptions();
  o.klt_window_px = 20;
  EXPECT_EQ(o.Check().error().message, "sparse_map.klt_window_px: must be odd and >= 5, got 20");
  o = SparseMapOptions();
  o.max_depth_m = 0.1;
  EXPECT_EQ(o.Check().error().message,
            "sparse_map.max_depth_m: must be > min_depth_m (0.2), got 0.1");
  o = SparseMapOptions();
  o.min_parallax_deg = 0;
  EXPECT_EQ(o.Check().error().message, "sparse_map.min_parallax_deg: must be > 0, got 0");
  o = SparseMapOptions();
  o.grid.grid.cell_m = -1;
  EXPECT_EQ(o.Check().error().message, "sparse_map.grid.cell_m: must be > 0 metres, got -1");
  EXPECT_EQ(SparseMap::Create(o, CameraIntrinsics{}, CameraMount{}).error().message,
            "sparse_map.grid.cell_m: must be > 0 metres, got -1");
  CameraIntrinsics k;
  k.width = 0;
  EXPECT_EQ(SparseMap::Create(SparseMapOptions{}, k, CameraMount{}).error().message,
            "camera size: must be within 1..8192 pixels, got 0x480");
}

// ---- Metrics on hand-built masks --------------------------------------------

// Room [0, 4] x [0, 2] with a closed 0.1 m outline wall, split by a wall at
// x = 2 into two traversable components; the robot is in the left one.
worlds::World TwoRooms() {
  worlds::World world;
  world.name = "two_rooms";
  const std::vector<Vector2d> outline = {{0, 0}, {4, 0}, {4, 2}, {0, 2}};
  worlds::Wall wall;
  wall.points = outline;
  wall.closed = true;
  wall.thickness = 0.1;
  wall.height = 2.5;
  world.walls.push_back(wall);
  wall.points = {{2, 0}, {2, 2}};
  wall.closed = false;
  world.walls.push_back(wall);
  world.floor.polygon = outline;
  return world;
}

class SparseMapMetricsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto o = oracle::Oracle::Create(TwoRooms(), CameraIntrinsics{}, CameraMount{});
    ASSERT_TRUE(o.ok()) << o.error().message;
    oracle_ = std::make_unique<oracle::Oracle>(std::move(o).value());
    grids_.grid = cv::Mat(oracle_->rows(), oracle_->cols(), CV_8UC1, cv::Scalar(0));
    grids_.frontier_mask = cv::Mat(oracle_->rows(), oracle_->cols(), CV_8UC1, cv::Scalar(0));
    grids_.origin = oracle_->grid_origin();
    grids_.cell_m = oracle_->cell_m();
  }
  void Set(cv::Mat* mask, const Vector2d& xy, uint8_t value) {
    const Eigen::Vector2i c = oracle_->CellOf(xy);
    ASSERT_TRUE(oracle_->InGrid(c.x(), c.y()));
    mask->at<uint8_t>(c.y(), c.x()) = value;
  }
  oracle::EdgeTruth Edge(const Vector2d& base, bool frontier) {
    oracle::EdgeTruth e;
    e.base = base;
    e.frontier = frontier;
    return e;
  }
  std::unique_ptr<oracle::Oracle> oracle_;
  scoring::SparseMapGrids grids_;
  const Vector2d robot_{0.6, 1.0};
};

TEST_F(SparseMapMetricsTest, ClassifiesFrontierCellsIntoWalls) {
  Set(&grids_.frontier_mask, {1.0, 1.0}, 255);    // reachable free floor
  Set(&grids_.frontier_mask, {1.2, 1.0}, 255);    // reachable free floor
  Set(&grids_.frontier_mask, {2.0, 1.0}, 255);    // in the dividing wall
  Set(&grids_.frontier_mask, {-0.12, 1.0}, 255);  // outside the building
  Set(&grids_.frontier_mask, {0.13, 1.0}, 255);   // free, 0.08 m from the wall face
  Set(&grids_.frontier_mask, {3.0, 1.0}, 255);    // the other room
  auto m = scoring::ComputeSparseMapMetrics(grids_, *oracle_, robot_, {});
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->frontier_cells, 6);
  EXPECT_EQ(m->in_occupied, 1);
  EXPECT_EQ(m->outside_building, 1);
  EXPECT_EQ(m->near_obstacle, 1);
  EXPECT_EQ(m->beyond_wall, 1);
  EXPECT_EQ(m->into_walls, 4);
  EXPECT_DOUBLE_EQ(m->into_walls_share, 4.0 / 6.0);
  EXPECT_EQ(m->near_true_frontier, 0);  // the oracle has observed nothing yet
}

TEST_F(SparseMapMetricsTest, NoFrontierCellsShareIsZero) {
  auto m = scoring::ComputeSparseMapMetrics(grids_, *oracle_, robot_, {});
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->frontier_cells, 0);
  EXPECT_EQ(m->into_walls_share, 0.0);
  EXPECT_EQ(m->occupied_near_obstacle_share, 0.0);
}

TEST_F(SparseMapMetricsTest, NearTrueFrontierUsesTheOracleFrontier) {
  oracle_->Observe(Pose2{0.6, 1.0, 0.0});  // looking east: unknown behind the robot
  const cv::Mat truth = oracle_->FrontierMask();
  ASSERT_GT(cv::countNonZero(truth), 0);
  cv::Point p;
  cv::minMaxLoc(truth, nullptr, nullptr, nullptr, &p);
  grids_.frontier_mask.at<uint8_t>(p.y, p.x) = 255;
  auto m = scoring::ComputeSparseMapMetrics(grids_, *oracle_, robot_, {});
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->near_true_frontier, 1);
  EXPECT_EQ(m->into_walls, 0);
}

TEST_F(SparseMapMetricsTest, OccupiedCellsNearObstacles) {
  Set(&grids_.grid, {2.0, 0.5}, 255);   // on the dividing wall
  Set(&grids_.grid, {2.12, 0.5}, 255);  // 0.1 m from the nearest wall cell centre
  Set(&grids_.grid, {1.0, 1.0}, 255);   // in the open
  auto m = scoring::ComputeSparseMapMetrics(grids_, *oracle_, robot_, {});
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->occupied_cells, 3);
  EXPECT_EQ(m->occupied_near_obstacle, 2);
  EXPECT_DOUBLE_EQ(m->occupied_near_obstacle_share, 2.0 / 3.0);
}

TEST_F(SparseMapMetricsTest, EdgeLabelsAndMissesForUnseenFloor) {
  Set(&grids_.frontier_mask, {1.0, 1.0}, 255);
  const Vector2d f =
      oracle_->CellCenter(oracle_->CellOf({1.0, 1.0}).x(), oracle_->CellOf({1.0, 1.0}).y());
  Set(&grids_.grid, {1.5, 0.3}, 128);  // free floor near edge 2
  const std::vector<oracle::EdgeTruth> edges = {
      Edge(f + Vector2d(0.3, 0.4), true),    // 0.5 m: labelled frontier, agrees
      Edge(f + Vector2d(0.3, 0.41), false),  // just beyond: non-frontier, agrees
      Edge({1.5, 0.3}, true),                // missed; free floor nearby
      Edge({3.5, 1.8}, true),                // missed; never saw the floor
      Edge(f + Vector2d(-0.2, 0.0), false),  // false frontier
  };
  auto m = scoring::ComputeSparseMapMetrics(grids_, *oracle_, robot_, edges);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->edges, 5);
  EXPECT_EQ(m->true_frontier_edges, 3);
  EXPECT_EQ(m->baseline_frontier_edges, 2);
  EXPECT_EQ(m->edges_agree, 2);
  EXPECT_EQ(m->false_frontier_edges, 1);
  EXPECT_EQ(m->missed_frontier_edges, 2);
  EXPECT_EQ(m->missed_unseen_floor, 1);
  EXPECT_EQ(m->baseline_labels, (std::vector<bool>{true, false, false, false, true}));
}

TEST_F(SparseMapMetricsTest, LayoutMismatchAndRobotOffTheFloorAreErrors) {
  scoring::SparseMapGrids shifted = grids_;
  shifted.origin.x() += 0.05;
  EXPECT_EQ(scoring::ComputeSparseMapMetrics(shifted, *oracle_, robot_, {}).error().message,
            "sparse_map_metrics: the baseline grid (" + std::to_string(oracle_->cols()) + " x " +
                std::to_string(oracle_->rows()) +
                " cells, origin (-0.1, -0.15), cell 0.05 m) differs from the oracle's (" +
                std::to_string(oracle_->cols()) + " x " + std::to_string(oracle_->rows()) +
                " cells, origin (-0.15, -0.15), cell 0.05 m); create the baseline with the "
                "oracle's grid spec");
  scoring::SparseMapGrids small = grids_;
  small.grid = cv::Mat(10, 10, CV_8UC1, cv::Scalar(0));
  EXPECT_FALSE(scoring::ComputeSparseMapMetrics(small, *oracle_, robot_, {}).ok());
  EXPECT_EQ(scoring::ComputeSparseMapMetrics(grids_, *oracle_, {2.0, 1.0}, {}).error().message,
            "sparse_map_metrics: the robot at (2, 1) is not on the oracle's traversable floor");
  scoring::SparseMapMetricsOptions bad;
  bad.occupied_tolerance_m = -1;
  EXPECT_EQ(scoring::ComputeSparseMapMetrics(grids_, *oracle_, robot_, {}, bad).error().message,
            "sparse_map_metrics.occupied_tolerance_m: must be >= 0 metres, got -1");
}

}  // namespace
}  // namespace monofrontier::baseline
