#include "worlds/plan_image.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace monofrontier::worlds {
namespace {

using Eigen::Vector2d;

// A 4 x 3 m floor with one wall across it at y = 1.5 and a start pose.
World PlanWorld() {
  World world;
  world.name = "plan_test";
  world.floor.polygon = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};
  Wall wall;
  wall.points = {{0.5, 1.5}, {3.5, 1.5}};
  wall.thickness = 0.2;
  world.walls.push_back(wall);
  world.start = {1.0, 0.7, 0.0};
  world.poses["goal"] = {3.0, 2.5, M_PI / 2};
  Light light;
  light.position = {2, 2.5, 2.4};
  world.lighting.lights.push_back(light);
  return world;
}

cv::Vec3b PixelAt(const cv::Mat& image, const PlanTransform& t, const Vector2d& world) {
  const Vector2d p = t.PixelFromWorld(world);
  return image.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())),
                             static_cast<int>(std::lround(p.x())));
}

TEST(PlanImage, SizeFollowsBoundingBoxAndScale) {
  PlanImageOptions options;
  options.pixels_per_metre = 50;
  options.margin_px = 40;
  options.draw_legend = false;
  const auto image = RenderPlanImage(PlanWorld(), options);
  ASSERT_TRUE(image.ok()) << image.error().message;
  EXPECT_EQ(image->type(), CV_8UC3);
  EXPECT_EQ(image->cols, 4 * 50 + 2 * 40);
  EXPECT_EQ(image->rows, 3 * 50 + 2 * 40);

  options.draw_legend = true;
  options.pixels_per_metre = 20;
  const auto with_legend = RenderPlanImage(PlanWorld(), options);
  ASSERT_TRUE(with_legend.ok());
  EXPECT_EQ(with_legend->cols, 4 * 20 + 2 * 40 + kPlanLegendWidthPx);
  EXPECT_EQ(with_legend->rows, kPlanLegendMinRows);  // 3 * 20 + 80 is smaller
}

TEST(PlanImage, WallIsDarkFloorIsLightStartIsRed) {
  PlanImageOptions options;
  const World world = PlanWorld();
  const auto image = RenderPlanImage(world, options);
  ASSERT_TRUE(image.ok()) << image.error().message;
  const auto layout = ComputePlanLayout(world, options);
  ASSERT_TRUE(layout.ok());
  const PlanTransform& t = layout->transform;
  // Row 0 is the largest y.
  EXPECT_NEAR(t.PixelFromWorld({0, 3}).y(), options.margin_px, 1e-9);
  EXPECT_NEAR(t.PixelFromWorld({0, 0}).y(), options.margin_px + 150, 1e-9);
  const Vector2d round_trip = t.WorldFromPixel(t.PixelFromWorld({1.234, 2.5}));
  EXPECT_NEAR((round_trip - Vector2d(1.234, 2.5)).norm(), 0.0, 1e-12);

  const cv::Vec3b wall = PixelAt(*image, t, {2.0, 1.5});
  for (int c = 0; c < 3; ++c) EXPECT_LT(wall[c], 80) << c;
  const cv::Vec3b floor = PixelAt(*image, t, {3.5, 0.5});
  for (int c = 0; c < 3; ++c) EXPECT_GT(floor[c], 200) << c;
  // The start arrow points along +x from (1, 0.7).
  const cv::Vec3b start = PixelAt(*image, t, {1.3, 0.7});
  EXPECT_GT(start[2], 150);
  EXPECT_LT(start[1], 110);
  EXPECT_LT(start[0], 110);
  // Outside the floor polygon, in the margin: white.
  const cv::Vec3b margin = image->at<cv::Vec3b>(image->rows - 2, 2);
  EXPECT_EQ(margin, cv::Vec3b(255, 255, 255));
}

TEST(PlanImage, DoorOpeningIsAGapInTheWall) {
  World world = PlanWorld();
  Door door;
  door.at = {0, 0, 1.5, 0.9};
  door.open = M_PI / 2;
  door.frame_width = 0.05;
  world.doors.push_back(door);
  const auto image = RenderPlanImage(world, {});
  ASSERT_TRUE(image.ok()) << image.error().message;
  const auto layout = ComputePlanLayout(world, {});
  ASSERT_TRUE(layout.ok());
  // Middle of the opening (x = 2.0, wall line), away from the leaf at x ~ 1.55.
  const cv::Vec3b gap = PixelAt(*image, layout->transform, {2.2, 1.5});
  for (int c = 0; c < 3; ++c) EXPECT_GT(gap[c], 150) << c;
}

TEST(PlanImage, IsDeterministic) {
  const auto a = RenderPlanImage(PlanWorld(), {});
  const auto b = RenderPlanImage(PlanWorld(), {});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(cv::norm(*a, *b, cv::NORM_INF), 0.0);
}

TEST(PlanImage, CheckRejectsNonPositiveScale) {
  PlanImageOptions options;
  options.pixels_per_metre = 0;
  ASSERT_FALSE(options.Check().ok());
  EXPECT_EQ(options.Check().error().message, "pixels_per_metre: must be > 0, got 0");
  options.pixels_per_metre = -2.5;
  EXPECT_EQ(options.Check().error().message, "pixels_per_metre: must be > 0, got -2.5");
  const auto image = RenderPlanImage(PlanWorld(), options);
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.error().message, "pixels_per_metre: must be > 0, got -2.5");

  PlanImageOptions margin;
  margin.margin_px = -1;
  EXPECT_EQ(margin.Check().error().message, "margin_px: must be >= 0, got -1");
  EXPECT_TRUE(PlanImageOptions{}.Check().ok());
}

TEST(PlanImage, EmptyWorldAndHugeImageAreErrors) {
  const auto empty = RenderPlanImage(World{}, {});
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message, "plan image: the world has no floor polygon and no walls");
  PlanImageOptions options;
  options.pixels_per_metre = 10000;
  const auto huge = RenderPlanImage(PlanWorld(), options);
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.error().message,
            "plan image: 40280 x 30080 pixels is too large (at most 16384 per side): lower "
            "pixels_per_metre");
}

// A caller that took the scale from its user by another name (a command's
// flag) has the errors say that name.
TEST(PlanImage, ErrorsNameTheScaleAsTheCallerGaveIt) {
  PlanImageOptions options;
  options.pixels_per_metre_name = "--pixels-per-metre";
  options.pixels_per_metre = 0;
  EXPECT_EQ(options.Check().error().message, "--pixels-per-metre: must be > 0, got 0");
  options.pixels_per_metre = 10000;
  const auto huge = RenderPlanImage(PlanWorld(), options);
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.error().message,
            "plan image: 40280 x 30080 pixels is too large (at most 16384 per side): lower "
            "--pixels-per-metre");
}

}  // namespace
}  // namespace monofrontier::worlds
