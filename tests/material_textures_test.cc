#include "renderer/material_textures.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/test_util.h"

// Suite names start with "MaterialTexture" so that one gtest filter selects
// every test of renderer/material_textures.h.

namespace monofrontier::renderer {
namespace {

using worlds::Material;
using Kind = Material::Kind;

const std::vector<std::pair<Kind, std::string>> kProceduralKinds = {
    {Kind::kPainted, "painted"}, {Kind::kTiles, "tiles"},     {Kind::kWood, "wood"},
    {Kind::kCarpet, "carpet"},   {Kind::kOutdoor, "outdoor"},
};

Material MakeMaterial(Kind kind, const std::string& name) {
  Material m;
  m.name = name;
  m.kind = kind;
  m.color = Eigen::Vector3d(0.7, 0.5, 0.3);
  m.color2 = Eigen::Vector3d(0.2, 0.15, 0.1);
  m.contrast = 0.3;
  return m;
}

cv::Mat MustMake(const Material& m, uint64_t seed, int size) {
  Result<cv::Mat> texture = MakeMaterialTexture(m, seed, size);
  EXPECT_TRUE(texture.ok()) << (texture.ok() ? "" : texture.error().message);
  return texture.ok() ? *texture : cv::Mat();
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

// Mean absolute difference, over channels, between two columns (or rows).
double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const cv::Scalar s = cv::mean(diff);
  return (s[0] + s[1] + s[2]) / 3.0;
}

// Mean over interior neighbours (c, c+1) of MeanAbsDiff of adjacent columns.
double InteriorColumnStep(const cv::Mat& t) {
  double sum = 0.0;
  for (int c = 0; c + 1 < t.cols; ++c) sum += MeanAbsDiff(t.col(c), t.col(c + 1));
  return sum / (t.cols - 1);
}

double InteriorRowStep(const cv::Mat& t) {
  double sum = 0.0;
  for (int r = 0; r + 1 < t.rows; ++r) sum += MeanAbsDiff(t.row(r), t.row(r + 1));
  return sum / (t.rows - 1);
}

// Seam criterion (see the brief): the step across the wrap is comparable to
// an ordinary step between neighbours, < 3 × interior + 1 grey level.
void ExpectTilesSeamlessly(const cv::Mat& t, const std::string& what, bool columns, bool rows) {
  if (columns) {
    const double seam = MeanAbsDiff(t.col(0), t.col(t.cols - 1));
    const double step = InteriorColumnStep(t);
    EXPECT_LT(seam, 3.0 * step + 1.0) << what << ": u seam " << seam << " vs step " << step;
  }
  if (rows) {
    const double seam = MeanAbsDiff(t.row(0), t.row(t.rows - 1));
    const double step = InteriorRowStep(t);
    EXPECT_LT(seam, 3.0 * step + 1.0) << what << ": v seam " << seam << " vs step " << step;
  }
}

TEST(MaterialTexture, EveryProceduralKindIsSizeBySizeRgb8) {
  for (const auto& [kind, name] : kProceduralKinds) {
    for (int size : {64, 100}) {
      const cv::Mat t = MustMake(MakeMaterial(kind, name), 7, size);
      EXPECT_EQ(t.rows, size) << name;
      EXPECT_EQ(t.cols, size) << name;
      EXPECT_EQ(t.type(), CV_8UC3) << name;
      EXPECT_TRUE(t.isContinuous()) << name;
    }
  }
}

TEST(MaterialTexture, OnePixelTexture) {
  for (const auto& [kind, name] : kProceduralKinds) {
    const cv::Mat t = MustMake(MakeMaterial(kind, name), 7, 1);
    EXPECT_EQ(t.size(), cv::Size(1, 1)) << name;
    EXPECT_EQ(t.type(), CV_8UC3) << name;
  }
}

TEST(MaterialTexture, SameMaterialAndSeedGiveSameBytes) {
  for (const auto& [kind, name] : kProceduralKinds) {
    const Material m = MakeMaterial(kind, name);
    EXPECT_TRUE(SameBytes(MustMake(m, 42, 64), MustMake(m, 42, 64))) << name;
  }
}

TEST(MaterialTexture, DifferentSeedGivesDifferentBytes) {
  for (const auto& [kind, name] : kProceduralKinds) {
    const Material m = MakeMaterial(kind, name);
    EXPECT_FALSE(SameBytes(MustMake(m, 42, 64), MustMake(m, 43, 64))) << name;
  }
}

TEST(MaterialTexture, DifferentNameGivesDifferentBytes) {
  for (const auto& [kind, name] : kProceduralKinds) {
    const cv::Mat a = MustMake(MakeMaterial(kind, name), 42, 64);
    const cv::Mat b = MustMake(MakeMaterial(kind, name + "_2"), 42, 64);
    EXPECT_FALSE(SameBytes(a, b)) << name;
  }
}

TEST(MaterialTexture, PaintedTilesSeamlessly) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    ExpectTilesSeamlessly(MustMake(MakeMaterial(Kind::kPainted, "paint"), seed, 128),
                          "painted seed " + std::to_string(seed), true, true);
  }
}

TEST(MaterialTexture, CarpetTilesSeamlessly) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    ExpectTilesSeamlessly(MustMake(MakeMaterial(Kind::kCarpet, "carpet"), seed, 128),
                          "carpet seed " + std::to_string(seed), true, true);
  }
}

TEST(MaterialTexture, WoodTilesSeamlesslyAlongV) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    ExpectTilesSeamlessly(MustMake(MakeMaterial(Kind::kWood, "wood"), seed, 128),
                          "wood seed " + std::to_string(seed), false, true);
  }
}

// BUG (renderer/material_textures.cc, Wood(), line 126): the fibre noise is
// sampled at fibre.At(x * 0.25, y). Its lattice has period 16 (and 32) over
// x in [0, 1), so x * 0.25 only covers a quarter of the period: at u = 0
// the lattice column is 0, at u = 1 it is 4 (8 for the second octave) —
// different random values, so the texture does not wrap in u and a visible
// seam appears every scale_m metres along the grain, contradicting the
// header ("Every procedural texture tiles seamlessly"). Expected: seam step
// < 3 × interior step + 1; actual: several times larger (printed below).
TEST(MaterialTexture, WoodTilesSeamlesslyAlongU) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    ExpectTilesSeamlessly(MustMake(MakeMaterial(Kind::kWood, "wood"), seed, 128),
                          "wood seed " + std::to_string(seed), true, false);
  }
}

TEST(MaterialTexture, SeamCriterionDetectsARealSeam) {
  // The criterion is not vacuous: a horizontal ramp has a 255-level seam.
  cv::Mat ramp(16, 128, CV_8UC3);
  for (int c = 0; c < ramp.cols; ++c) ramp.col(c).setTo(cv::Scalar::all(2 * c));
  const double seam = MeanAbsDiff(ramp.col(0), ramp.col(ramp.cols - 1));
  EXPECT_GE(seam, 3.0 * InteriorColumnStep(ramp) + 1.0);
}

TEST(MaterialTexture, PaintedWithZeroContrastIsUniformMaterialColour) {
  Material m = MakeMaterial(Kind::kPainted, "flat");
  m.contrast = 0.0;
  m.color = Eigen::Vector3d(0.8, 0.5, 0.2);  // 204, 127.5 -> 128, 51
  const cv::Mat t = MustMake(m, 9, 32);
  const cv::Vec3b expected(static_cast<uchar>(std::lround(255 * 0.8)),
                           static_cast<uchar>(std::lround(255 * 0.5)),
                           static_cast<uchar>(std::lround(255 * 0.2)));
  EXPECT_EQ(expected, cv::Vec3b(204, 128, 51));
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      ASSERT_EQ(t.at<cv::Vec3b>(r, c), expected) << "pixel " << r << "," << c;  // exact
    }
  }
}

TEST(MaterialTexture, PaintedOutOfRangeColourClamps) {
  Material m = MakeMaterial(Kind::kPainted, "clamped");
  m.contrast = 0.0;
  m.color = Eigen::Vector3d(1.5, -0.2, 1.0);
  const cv::Mat t = MustMake(m, 9, 8);
  EXPECT_EQ(t.at<cv::Vec3b>(3, 5), cv::Vec3b(255, 0, 255));  // RGB order, clamped
}

TEST(MaterialTextureRepeatMetres, TilesCoverFourTiles) {
  Material m;
  m.scale_m = 0.3;
  m.kind = Kind::kTiles;
  EXPECT_DOUBLE_EQ(TextureRepeatMetres(m), 1.2);
  for (Kind kind : {Kind::kPainted, Kind::kWood, Kind::kCarpet, Kind::kOutdoor, Kind::kImage}) {
    m.kind = kind;
    EXPECT_EQ(TextureRepeatMetres(m), 0.3);
  }
}

TEST(MaterialTextureImage, MissingFileMessage) {
  testing::TempDir dir;
  Material m;
  m.name = "poster";
  m.kind = Kind::kImage;
  m.image_path = dir.File("missing.png");
  const Result<cv::Mat> t = MakeMaterialTexture(m, 1, 16);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().message, "materials.poster.image: cannot read image " + m.image_path +
                                   " (missing or not an image)");
}

TEST(MaterialTextureImage, NotAnImageMessage) {
  testing::TempDir dir;
  Material m;
  m.name = "poster";
  m.kind = Kind::kImage;
  m.image_path = dir.File("not_an_image.png");
  {
    FILE* f = std::fopen(m.image_path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("this is text", f);
    std::fclose(f);
  }
  const Result<cv::Mat> t = MakeMaterialTexture(m, 1, 16);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().message, "materials.poster.image: cannot read image " + m.image_path +
                                   " (missing or not an image)");
}

TEST(MaterialTextureImage, ResizedFlippedAndRgb) {
  testing::TempDir dir;
  // 8×8 BGR picture in four quadrants: top-left red, top-right green,
  // bottom-left blue, bottom-right white.
  cv::Mat picture(8, 8, CV_8UC3);
  picture(cv::Rect(0, 0, 4, 4)).setTo(cv::Scalar(0, 0, 255));
  picture(cv::Rect(4, 0, 4, 4)).setTo(cv::Scalar(0, 255, 0));
  picture(cv::Rect(0, 4, 4, 4)).setTo(cv::Scalar(255, 0, 0));
  picture(cv::Rect(4, 4, 4, 4)).setTo(cv::Scalar(255, 255, 255));
  Material m;
  m.name = "poster";
  m.kind = Kind::kImage;
  m.image_path = dir.File("poster.png");
  ASSERT_TRUE(cv::imwrite(m.image_path, picture));

  const cv::Mat t = MustMake(m, 1, 4);
  ASSERT_EQ(t.size(), cv::Size(4, 4));
  ASSERT_EQ(t.type(), CV_8UC3);
  // INTER_AREA halves each uniform quadrant exactly (lossless PNG), so the
  // pixels are exact. Row 0 = bottom of the picture; channels in RGB.
  EXPECT_EQ(t.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));      // bottom-left blue
  EXPECT_EQ(t.at<cv::Vec3b>(0, 3), cv::Vec3b(255, 255, 255));  // bottom-right white
  EXPECT_EQ(t.at<cv::Vec3b>(3, 0), cv::Vec3b(255, 0, 0));      // top-left red
  EXPECT_EQ(t.at<cv::Vec3b>(3, 3), cv::Vec3b(0, 255, 0));      // top-right green
  // The seed does not matter for image materials.
  EXPECT_TRUE(SameBytes(t, MustMake(m, 999, 4)));
}

TEST(MaterialTextureImage, GreyscaleImageBecomesThreeChannels) {
  testing::TempDir dir;
  Material m;
  m.name = "grey";
  m.kind = Kind::kImage;
  m.image_path = dir.File("grey.png");
  ASSERT_TRUE(cv::imwrite(m.image_path, cv::Mat(5, 7, CV_8UC1, cv::Scalar(77))));
  const cv::Mat t = MustMake(m, 1, 3);
  ASSERT_EQ(t.type(), CV_8UC3);
  ASSERT_EQ(t.size(), cv::Size(3, 3));
  EXPECT_EQ(t.at<cv::Vec3b>(1, 1), cv::Vec3b(77, 77, 77));  // uniform: exact
}

}  // namespace
}  // namespace monofrontier::renderer
