#include "renderer/material_textures.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/files.h"

namespace monofrontier::renderer {
namespace {

using worlds::Material;

constexpr int kTilesPerTexture = 4;

// Periodic value noise: a lattice of `period`×`period` random values,
// smoothstep-interpolated, wrapping at the texture border.
class PeriodicNoise {
 public:
  PeriodicNoise(int period, std::mt19937_64* rng) : period_(period), values_(period * period) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (double& v : values_) v = u(*rng);
  }
  // x, y in [0, 1): one texture period.
  double At(double x, double y) const {
    const double fx = x * period_, fy = y * period_;
    const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
    const double tx = Smooth(fx - x0), ty = Smooth(fy - y0);
    const double a = Value(x0, y0), b = Value(x0 + 1, y0);
    const double c = Value(x0, y0 + 1), d = Value(x0 + 1, y0 + 1);
    return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
  }

 private:
  static double Smooth(double t) { return t * t * (3.0 - 2.0 * t); }
  double Value(int x, int y) const {
    x = ((x % period_) + period_) % period_;
    y = ((y % period_) + period_) % period_;
    return values_[y * period_ + x];
  }
  int period_;
  std::vector<double> values_;
};

// Fractal sum of periodic noises, in [0, 1].
class Fbm {
 public:
  Fbm(int base_period, int octaves, std::mt19937_64* rng) {
    for (int i = 0; i < octaves; ++i) layers_.emplace_back(base_period << i, rng);
  }
  double At(double x, double y) const {
    double sum = 0.0, norm = 0.0, amp = 1.0;
    for (const auto& layer : layers_) {
      sum += amp * layer.At(x, y);
      norm += amp;
      amp *= 0.5;
    }
    return sum / norm;
  }

 private:
  std::vector<PeriodicNoise> layers_;
};

uint64_t MixSeed(uint64_t seed, const std::string& name) {
  // FNV-1a over the material name, mixed with the render seed.
  uint64_t h = 1469598103934665603ull ^ (seed * 0x9E3779B97F4A7C15ull);
  for (unsigned char c : name) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

cv::Vec3b ToPixel(const Eigen::Vector3d& rgb) {
  auto q = [](double v) {
    return static_cast<uchar>(std::clamp(std::lround(v * 255.0), 0L, 255L));
  };
  return {q(rgb.x()), q(rgb.y()), q(rgb.z())};
}

template <typename F>
cv::Mat Fill(int size, F&& shade) {
  cv::Mat image(size, size, CV_8UC3);
  for (int r = 0; r < size; ++r) {
    auto* row = image.ptr<cv::Vec3b>(r);
    for (int c = 0; c < size; ++c) {
      row[c] = ToPixel(shade((c + 0.5) / size, (r + 0.5) / size));
    }
  }
  return image;
}

cv::Mat Painted(const Material& m, std::mt19937_64* rng, int size) {
  const Fbm mottling(4, 4, rng);
  return Fill(size, [&](double x, double y) {
    return Eigen::Vector3d(m.color * (1.0 + m.contrast * 2.0 * (mottling.At(x, y) - 0.5)));
  });
}

cv::Mat Tiles(const Material& m, std::mt19937_64* rng, int size) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> tile_shade(kTilesPerTexture * kTilesPerTexture);
  for (double& s : tile_shade) s = u(*rng);
  const Fbm grain(8, 3, rng);
  const double grout = 0.04;  // fraction of a tile
  return Fill(size, [&](double x, double y) {
    const double tx = x * kTilesPerTexture, ty = y * kTilesPerTexture;
    const int ix = static_cast<int>(tx), iy = static_cast<int>(ty);
    const double fx = tx - ix, fy = ty - iy;
    if (fx < grout || fy < grout) return Eigen::Vector3d(m.color2);
    const double s = tile_shade[iy * kTilesPerTexture + ix];
    return Eigen::Vector3d(
        m.color * (1.0 + m.contrast * (s + 0.6 * (grain.At(x, y) - 0.5))));
  });
}

cv::Mat Wood(const Material& m, std::mt19937_64* rng, int size) {
  const Fbm warp(2, 3, rng);
  const Fbm fibre(16, 2, rng);
  return Fill(size, [&](double x, double y) {
    // Grain runs along u; rings are bands in v perturbed by low noise.
    const double rings = 0.5 + 0.5 * std::sin(2.0 * M_PI * (12.0 * y + 3.0 * warp.At(x, y)));
    const double t = std::clamp(0.5 * rings + 0.5 * fibre.At(x, y), 0.0, 1.0);
    const Eigen::Vector3d c = m.color + (m.color2 - m.color) * (t * m.contrast * 4.0);
    return Eigen::Vector3d(c);
  });
}

cv::Mat Carpet(const Material& m, std::mt19937_64* rng, int size) {
  const Fbm fibres(64, 2, rng);
  const Fbm patches(4, 2, rng);
  return Fill(size, [&](double x, double y) {
    const double n = 0.7 * (fibres.At(x, y) - 0.5) + 0.3 * (patches.At(x, y) - 0.5);
    return Eigen::Vector3d(m.color * (1.0 + 2.0 * m.contrast * n));
  });
}

cv::Mat Outdoor(const Material& m, std::mt19937_64* rng, int size) {
  // v = 0 is the bottom of the backdrop: ground, then a tree line, then sky.
  const Fbm trees(8, 4, rng);
  const Fbm clouds(4, 4, rng);
  const Eigen::Vector3d ground(0.35, 0.42, 0.25), foliage(0.18, 0.32, 0.15);
  return Fill(size, [&](double x, double y) {
    const double horizon = 0.25;
    const double tree_top = horizon + 0.08 + 0.12 * trees.At(x, 0.3);
    if (y < horizon) return Eigen::Vector3d(ground * (0.9 + 0.2 * trees.At(x, y)));
    if (y < tree_top) return Eigen::Vector3d(foliage * (0.7 + 0.6 * trees.At(x * 2, y)));
    const double sky_t = (y - horizon) / (1.0 - horizon);
    const Eigen::Vector3d sky = m.color * (0.85 + 0.15 * sky_t);
    const double cloud = std::clamp((clouds.At(x, y) - 0.55) * 3.0, 0.0, 1.0);
    return Eigen::Vector3d(sky + (Eigen::Vector3d::Ones() - sky) * cloud * 0.8);
  });
}

}  // namespace

double TextureRepeatMetres(const Material& material) {
  return material.kind == Material::Kind::kTiles ? material.scale_m * kTilesPerTexture
                                                 : material.scale_m;
}

Result<cv::Mat> MakeMaterialTexture(const Material& material, uint64_t seed, int size) {
  std::mt19937_64 rng(MixSeed(seed, material.name));
  switch (material.kind) {
    case Material::Kind::kPainted: return Painted(material, &rng, size);
    case Material::Kind::kTiles: return Tiles(material, &rng, size);
    case Material::Kind::kWood: return Wood(material, &rng, size);
    case Material::Kind::kCarpet: return Carpet(material, &rng, size);
    case Material::Kind::kOutdoor: return Outdoor(material, &rng, size);
    case Material::Kind::kImage: {
      const std::string where = material.image_where.empty() ? "" : material.image_where + ": ";
      Result<cv::Mat> read = ReadImageFile(material.image_path, cv::IMREAD_COLOR);
      if (!read.ok()) {
        return Error{where + "materials." + material.name + ".image: " + read.error().message};
      }
      const cv::Mat bgr = std::move(read).value();
      cv::Mat resized, rgb;
      cv::resize(bgr, resized, cv::Size(size, size), 0, 0, cv::INTER_AREA);
      // Image row 0 is the top of the picture; texture v = 0 is the bottom.
      cv::flip(resized, resized, 0);
      cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
      return rgb;
    }
  }
  return Error{"unknown material kind"};
}

}  // namespace monofrontier::renderer
