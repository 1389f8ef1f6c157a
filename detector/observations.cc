#include "detector/observations.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "detector/flow.h"
#include "detector/ground_homography.h"

namespace monofrontier::detector {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The parallax sweep's range of α and its most grid values (DESIGN §2.5):
// from a surface twice as near as the edge (−1) to beyond infinity (1.5; an
// occluded background lies within (0, 1)).
constexpr double kSweepAlphaMin = -1.0, kSweepAlphaMax = 1.5;
constexpr int kMaxSweepSteps = 96;

// Bilinear sample of a CV_32FC1 map; the point must be within the map's
// pixel centres (callers clamp).
float Bilinear(const cv::Mat& map, double x, double y) {
  x = std::clamp(x, 0.0, map.cols - 1.0);
  y = std::clamp(y, 0.0, map.rows - 1.0);
  const int x0 = std::min(static_cast<int>(x), map.cols - 2 < 0 ? 0 : map.cols - 2);
  const int y0 = std::min(static_cast<int>(y), map.rows - 2 < 0 ? 0 : map.rows - 2);
  const int x1 = std::min(x0 + 1, map.cols - 1), y1 = std::min(y0 + 1, map.rows - 1);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = map.ptr<float>(y0);
  const float* r1 = map.ptr<float>(y1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

// Component-wise median of flow vectors (modifies the inputs' order).
Eigen::Vector2d Median(std::vector<float>* xs, std::vector<float>* ys) {
  auto median = [](std::vector<float>* v) {
    const size_t mid = v->size() / 2;
    std::nth_element(v->begin(), v->begin() + mid, v->end());
    double m = (*v)[mid];
    if (v->size() % 2 == 0) {
      m = 0.5 * (m + *std::max_element(v->begin(), v->begin() + mid));
    }
    return m;
  };
  return {median(xs), median(ys)};
}

// The column of `line` at row v (its ends' columns beyond them).
double ColumnAt(const LineSegment& line, double v) {
  const double dv = line.bottom.y() - line.top.y();
  if (std::abs(dv) < 1e-9) return 0.5 * (line.top.x() + line.bottom.x());
  const double s = std::clamp((v - line.top.y()) / dv, 0.0, 1.0);
  return line.top.x() + s * (line.bottom.x() - line.top.x());
}

// The outer offset of a window beside `line` on side `sign` (+1 right, -1
// left) over rows [v0, v1], `outer` pixels from the line unclipped, after
// clipping at the nearest neighbour (ObservationOptions::clip_at_neighbours):
// `margin` short of a line other than `self` that spans at least half of the
// rows and lies more than `margin` away at the middle row (nearer, it is the
// same edge seen twice). May return less than the window's inner offset: no
// window is left.
double ClippedOuter(const LineSegment& line, int self, double sign, double v0, double v1,
                    double outer, double margin,
                    const std::vector<std::pair<int, LineSegment>>& neighbours) {
  const double v_mid = 0.5 * (v0 + v1), u_line = ColumnAt(line, v_mid);
  const double rows = std::max(v1 - v0, 1.0);
  for (const auto& [id, other] : neighbours) {
    if (id == self) continue;
    const double top = std::min(other.top.y(), other.bottom.y()),
                 bottom = std::max(other.top.y(), other.bottom.y());
    const double overlap = std::min(bottom, v1) - std::max(top, v0);
    if (overlap < 0.5 * rows) continue;
    const double offset = sign * (ColumnAt(other, v_mid) - u_line);
    if (offset <= margin || offset - margin >= outer) continue;
    outer = offset - margin;
  }
  return outer;
}

// Bilinear sample of a CV_8UC1 image at a point inside its pixel centres.
inline float BilinearU8(const cv::Mat& img, float x, float y) {
  const int x0 = std::min(static_cast<int>(x), img.cols - 2), y0 = std::min(static_cast<int>(y), img.rows - 2);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const uint8_t* r0 = img.ptr<uint8_t>(y0);
  const uint8_t* r1 = img.ptr<uint8_t>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

// One strip pixel of the parallax sweep: its grey value in the baseline
// frame, where a point at the edge's depth lands in the current frame (q_e)
// and the step to where a point at infinity lands (d = q_∞ − q_e).
struct SweepPixel {
  float a, qx, qy, dx, dy;
};

// The parallax fraction α of one strip by a sweep along the epipolar
// direction (DESIGN §2.5): the current image is sampled at q_e + α d for α on
// a grid over [alpha_min, alpha_max] with `n` values, and α is the one whose
// samples correlate best (zero-mean normalised cross-correlation, so gain
// and offset changes of the exposure do not matter) with the strip's
// baseline values, refined by a parabola through the best and its
// neighbours. NaN when the strip has no texture (variance of its values
// below `min_variance`), when no α reaches `min_ncc`, or when fewer than
// `min_pixels` of the pixels stay inside the image over the whole range.
double SweepAlpha(const std::vector<SweepPixel>& pixels, const cv::Mat& cur, double alpha_min,
                  double alpha_max, int n, double min_ncc, double min_variance, int min_pixels,
                  std::vector<SweepPixel>* inside, std::vector<double>* score) {
  inside->clear();
  const float xmax = static_cast<float>(cur.cols - 1), ymax = static_cast<float>(cur.rows - 1);
  const auto in = [&](float x, float y) { return x >= 0 && y >= 0 && x <= xmax && y <= ymax; };
  const float a0 = static_cast<float>(alpha_min), a1 = static_cast<float>(alpha_max);
  double sa = 0.0, saa = 0.0;
  for (const SweepPixel& p : pixels) {
    if (!in(p.qx + a0 * p.dx, p.qy + a0 * p.dy) || !in(p.qx + a1 * p.dx, p.qy + a1 * p.dy)) continue;
    inside->push_back(p);
    sa += p.a;
    saa += static_cast<double>(p.a) * p.a;
  }
  const double m = static_cast<double>(inside->size());
  if (inside->size() < static_cast<size_t>(std::max(min_pixels, 2))) return kNaN;
  const double var_a = saa - sa * sa / m;
  if (!(var_a / m >= min_variance)) return kNaN;
  score->assign(static_cast<size_t>(n), -2.0);
  int best = -1;
  for (int i = 0; i < n; ++i) {
    const float alpha =
        static_cast<float>(n == 1 ? alpha_min : alpha_min + (alpha_max - alpha_min) * i / (n - 1));
    double sb = 0.0, sbb = 0.0, sab = 0.0;
    for (const SweepPixel& p : *inside) {
      const double b = BilinearU8(cur, p.qx + alpha * p.dx, p.qy + alpha * p.dy);
      sb += b;
      sbb += b * b;
      sab += p.a * b;
    }
    const double var_b = sbb - sb * sb / m;
    if (!(var_b > 1e-9)) continue;
    (*score)[static_cast<size_t>(i)] = (sab - sa * sb / m) / std::sqrt(var_a * var_b);
    if (best < 0 || (*score)[static_cast<size_t>(i)] > (*score)[static_cast<size_t>(best)]) best = i;
  }
  if (best < 0 || (*score)[static_cast<size_t>(best)] < min_ncc) return kNaN;
  double offset = 0.0;
  if (best > 0 && best < n - 1) {
    const double l = (*score)[static_cast<size_t>(best - 1)], c = (*score)[static_cast<size_t>(best)],
                 r = (*score)[static_cast<size_t>(best + 1)];
    const double curv = l - 2.0 * c + r;
    if (l > -2.0 && r > -2.0 && curv < 0.0) offset = std::clamp(0.5 * (l - r) / curv, -0.5, 0.5);
  }
  return alpha_min + (alpha_max - alpha_min) * (best + offset) / std::max(n - 1, 1);
}

}  // namespace

const std::vector<CueInfo>& ObservationCues() {
  static const std::vector<CueInfo> kCues = {
      {"floor_spread", -1.0, 1.0},
      {"abs_floor_spread", 0.0, 1.0},
      {"flow_spread", -10.0, 10.0},
      {"abs_flow_spread", 0.0, 10.0},
      {"parallax", -1.0, 2.0},
      {"parallax_contrast", -1.0, 2.0},
      {"floor_beyond", 0.0, 1.0},
      {"floor_side_max", 0.0, 1.0},
      {"top_height", 0.0, 3.0},
  };
  MF_CHECK(kCues.size() == static_cast<size_t>(kCueCount));
  return kCues;
}

CueVector CueValues(const Observation& z) {
  const double z1 = z.valid ? z.floor_spread : kNaN, z2 = z.valid ? z.flow_spread : kNaN;
  return {z1,          std::abs(z1),          z2,
          std::abs(z2), z.parallax,           z.parallax_contrast,
          z.floor_beyond, z.floor_side_max, z.top_height};
}

Status ObservationOptions::Check() const {
  return OptionCheck("observations")
      .InRange("patches_per_side", patches_per_side, 1, 16)
      .InRange("patch_size", patch_size, 4, 256, "pixels")
      .That(patch_gap >= 0.0 && std::isfinite(patch_gap), "patch_gap", ">= 0 pixels", patch_gap)
      .Finite("patch_bottom_offset", patch_bottom_offset)
      .In("min_usable_patch_fraction", min_usable_patch_fraction, 0, 1, OptionCheck::kOpenClosed)
      .That(strip_gap >= 0.0 && std::isfinite(strip_gap), "strip_gap", ">= 0 pixels", strip_gap)
      .That(strip_width >= 1.0 && std::isfinite(strip_width), "strip_width", ">= 1 pixel",
            strip_width)
      .InRange("sample_step", sample_step, 1, 8, "pixels")
      .AtLeast("min_strip_pixels", min_strip_pixels, 1)
      .InRange("floor_window_frames", floor_window_frames, 1, 60, "frames")
      .InRange("flow_window_frames", flow_window_frames, 1, 60, "frames")
      .That(min_ground_flow > 0.0 && std::isfinite(min_ground_flow), "min_ground_flow",
            "> 0 pixels/frame", min_ground_flow)
      .InRange("parallax_window_frames", parallax_window_frames, 1, 60, "frames")
      .InRange("parallax_baseline_frames", parallax_baseline_frames, 1, 30, "frames")
      .InRange("parallax_baseline_stride", parallax_baseline_stride, 1, 30, "frames")
      .That(min_parallax_px2 > 0.0 && std::isfinite(min_parallax_px2), "min_parallax_px2",
            "> 0 pixels^2", min_parallax_px2)
      .That(parallax_strip_gap >= 0.0 && std::isfinite(parallax_strip_gap), "parallax_strip_gap",
            ">= 0 pixels", parallax_strip_gap)
      .That(parallax_strip_width >= 1.0 && std::isfinite(parallax_strip_width),
            "parallax_strip_width", ">= 1 pixel", parallax_strip_width)
      .AtLeast("floor_beyond_width", floor_beyond_width, 1, "pixel")
      .AtLeast("floor_beyond_height", floor_beyond_height, 1, "pixel")
      .AtLeast("floor_beyond_lift", floor_beyond_lift, 0, "pixels")
      .That(neighbour_margin_px >= 0.0 && std::isfinite(neighbour_margin_px),
            "neighbour_margin_px", ">= 0 pixels", neighbour_margin_px)
      .That(parallax_sweep_step_px > 0.0 && std::isfinite(parallax_sweep_step_px),
            "parallax_sweep_step_px", "> 0 pixels", parallax_sweep_step_px)
      .InRange("parallax_sweep_strips", parallax_sweep_strips, 1, 8)
      .In("parallax_sweep_min_ncc", parallax_sweep_min_ncc, -1, 1, OptionCheck::kClosed)
      .That(parallax_sweep_min_variance >= 0.0 && std::isfinite(parallax_sweep_min_variance),
            "parallax_sweep_min_variance", ">= 0 grey levels^2", parallax_sweep_min_variance)
      .That(parallax_sweep_blur_sigma >= 0.0 && std::isfinite(parallax_sweep_blur_sigma),
            "parallax_sweep_blur_sigma", ">= 0 pixels", parallax_sweep_blur_sigma)
      .That(top_height_max > 0.0 && std::isfinite(top_height_max), "top_height_max", "> 0 metres",
            top_height_max);
}

Result<ObservationExtractor> ObservationExtractor::Create(const ObservationOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  return ObservationExtractor(options);
}

ObservationExtractor::ObservationExtractor(const ObservationOptions& options) : options_(options) {
  MF_CHECK(options.Check().ok());
}

std::vector<cv::Rect> ObservationExtractor::Patches(const LineSegment& line, bool left) const {
  std::vector<cv::Rect> rects;
  const double length = line.Length();
  const Eigen::Vector2d along =
      length > 1e-9 ? Eigen::Vector2d((line.top - line.bottom) / length) : Eigen::Vector2d(0, -1);
  const Eigen::Vector2d right(-along.y(), along.x());  // (1, 0) for an upright line
  const double s = options_.patch_size;
  const double side = left ? -1.0 : 1.0;
  for (int k = 0; k < options_.patches_per_side; ++k) {
    const Eigen::Vector2d centre = line.bottom +
                                   along * (options_.patch_bottom_offset + s * (k + 0.5)) +
                                   side * right * (options_.patch_gap + 0.5 * s);
    rects.emplace_back(static_cast<int>(std::lround(centre.x() - 0.5 * s)),
                       static_cast<int>(std::lround(centre.y() - 0.5 * s)),
                       options_.patch_size, options_.patch_size);
  }
  return rects;
}

ObservationExtractor::SideStats ObservationExtractor::FloorSides(
    const LineSegment& previous_line, const cv::Mat& floor_prev, const cv::Mat& floor_cur,
    const Eigen::Matrix3d& H) const {
  MF_CHECK(floor_prev.type() == CV_32FC1 && floor_cur.type() == CV_32FC1);
  MF_CHECK(floor_prev.size() == floor_cur.size());
  SideStats stats;
  const cv::Rect prev_image(0, 0, floor_prev.cols, floor_prev.rows);
  const Eigen::Matrix3d H_inv = H.inverse();
  for (int left = 0; left < 2; ++left) {
    for (const cv::Rect& r : Patches(previous_line, left == 1)) {
      if ((r & prev_image) != r) continue;
      // Quadrilateral of the patch's pixel area in the current image.
      const Eigen::Vector2d corners[4] = {{r.x - 0.5, r.y - 0.5},
                                          {r.x + r.width - 0.5, r.y - 0.5},
                                          {r.x + r.width - 0.5, r.y + r.height - 0.5},
                                          {r.x - 0.5, r.y + r.height - 0.5}};
      Eigen::Vector2d q[4];
      bool ok = true;
      for (int i = 0; i < 4 && ok; ++i) {
        ok = ApplyHomography(H, corners[i], &q[i]) && q[i].x() >= -0.5 && q[i].y() >= -0.5 &&
             q[i].x() <= floor_cur.cols - 0.5 && q[i].y() <= floor_cur.rows - 0.5;
      }
      if (!ok) continue;
      // Scan the convex quad row by row: the span of each sampled row, then
      // H⁻¹ evaluated incrementally along it.
      double min_y = q[0].y(), max_y = q[0].y();
      for (const auto& c : q) {
        min_y = std::min(min_y, c.y());
        max_y = std::max(max_y, c.y());
      }
      const int step = options_.sample_step;
      const int y0 = std::max(0, static_cast<int>(std::ceil(min_y)));
      const int y1 = std::min(floor_cur.rows - 1, static_cast<int>(std::floor(max_y)));
      double observed = 0.0, predicted = 0.0;
      int count = 0;
      for (int y = y0; y <= y1; y += step) {
        double lo = 1e30, hi = -1e30;
        for (int i = 0; i < 4; ++i) {
          const Eigen::Vector2d& a = q[i];
          const Eigen::Vector2d& b = q[(i + 1) % 4];
          if ((a.y() - y) * (b.y() - y) > 0.0) continue;  // edge does not cross row y
          double x;
          if (std::abs(b.y() - a.y()) < 1e-12) {
            lo = std::min(lo, std::min(a.x(), b.x()));
            hi = std::max(hi, std::max(a.x(), b.x()));
            continue;
          }
          x = a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        const int x0 = std::max(0, static_cast<int>(std::ceil(lo)));
        const int x1 = std::min(floor_cur.cols - 1, static_cast<int>(std::floor(hi)));
        if (x1 < x0) continue;
        const float* cur = floor_cur.ptr<float>(y);
        // back = H⁻¹ (x, y, 1): each coordinate affine in x.
        const Eigen::Vector3d start = H_inv * Eigen::Vector3d(x0, y, 1.0);
        const Eigen::Vector3d delta = H_inv.col(0) * step;
        Eigen::Vector3d back = start;
        for (int x = x0; x <= x1; x += step, back += delta) {
          if (!(back.z() > 1e-12)) continue;
          observed += cur[x];
          predicted += Bilinear(floor_prev, back.x() / back.z(), back.y() / back.z());
          ++count;
        }
      }
      // A patch shrunk to a few pixels (far away) says nothing.
      if (count < std::max(4, r.area() / (16 * step * step))) continue;
      stats.spread[left] += (observed - predicted) / count;
      stats.floor[left] += 0.5 * (observed + predicted) / count;
      ++stats.usable[left];
    }
    if (stats.usable[left] > 0) {
      stats.spread[left] /= stats.usable[left];
      stats.floor[left] /= stats.usable[left];
    }
  }
  return stats;
}

double ObservationExtractor::FloorSpread(const LineSegment& previous_line,
                                         const cv::Mat& floor_prev, const cv::Mat& floor_cur,
                                         const Eigen::Matrix3d& H) const {
  const SideStats st = FloorSides(previous_line, floor_prev, floor_cur, H);
  const int n = options_.patches_per_side;
  const double min_usable = options_.min_usable_patch_fraction;
  // index 0 = right, 1 = left (FloorSides order).
  switch (options_.sides) {
    case PatchSides::kLeft:
      return st.usable[1] > 0 && st.usable[1] >= min_usable * n ? st.spread[1] : kNaN;
    case PatchSides::kRight:
      return st.usable[0] > 0 && st.usable[0] >= min_usable * n ? st.spread[0] : kNaN;
    case PatchSides::kBoth: {
      const int total = st.usable[0] + st.usable[1];
      if (total == 0 || total < min_usable * 2 * n) return kNaN;
      return (st.spread[0] * st.usable[0] + st.spread[1] * st.usable[1]) / total;
    }
    case PatchSides::kLarger: {
      const int total = st.usable[0] + st.usable[1];
      if (total == 0 || total < min_usable * 2 * n) return kNaN;
      return std::abs(st.spread[1]) >= std::abs(st.spread[0]) ? st.spread[1] : st.spread[0];
    }
    case PatchSides::kMoreFloor: {
      // The side with more floor (observed and predicted), alone: the open
      // side of an occluding edge, the wall face's floor strip otherwise.
      const bool both = st.usable[0] >= min_usable * n && st.usable[1] >= min_usable * n &&
                        st.usable[0] > 0 && st.usable[1] > 0;
      if (both) return st.floor[1] >= st.floor[0] ? st.spread[1] : st.spread[0];
      for (int side = 0; side < 2; ++side) {
        if (st.usable[side] > 0 && st.usable[side] >= min_usable * n) return st.spread[side];
      }
      return kNaN;
    }
  }
  return kNaN;
}

double ObservationExtractor::FlowDiscontinuity(const Track& track, const LineSegment& previous_line,
                                               const Eigen::Matrix3d& H) const {
  const cv::Mat& flow = track.patch_flow;
  if (flow.empty() || flow.type() != CV_32FC2 || flow.cols != track.patch.width ||
      flow.rows != track.patch.height) {
    return kNaN;
  }
  const LineSegment& line = track.line;
  const double dv = line.bottom.y() - line.top.y();
  if (!(dv >= 1.0)) return kNaN;
  const int v0 = std::max(track.patch.y, static_cast<int>(std::ceil(line.top.y())));
  const int v1 = std::min(track.patch.y + track.patch.height - 1,
                          static_cast<int>(std::floor(line.bottom.y())));
  thread_local std::vector<float> lx, ly, rx, ry;
  lx.clear();
  ly.clear();
  rx.clear();
  ry.clear();
  const double gap = options_.strip_gap, width = options_.strip_width;
  for (int v = v0; v <= v1; ++v) {
    const double t = (line.bottom.y() - v) / dv;
    const double u_line = line.bottom.x() + t * (line.top.x() - line.bottom.x());
    if ((v - v0) % options_.sample_step != 0) continue;
    const float* row = flow.ptr<float>(v - track.patch.y);
    auto collect = [&](double from, double to, std::vector<float>* xs, std::vector<float>* ys) {
      const int c0 = std::max(track.patch.x, static_cast<int>(std::ceil(from)));
      const int c1 = std::min(track.patch.x + track.patch.width - 1, static_cast<int>(std::floor(to)));
      for (int c = c0; c <= c1; ++c) {
        const float fx = row[2 * (c - track.patch.x)], fy = row[2 * (c - track.patch.x) + 1];
        if (!std::isfinite(fx) || !std::isfinite(fy) || std::abs(fx) > 1e4f ||
            std::abs(fy) > 1e4f)
          continue;
        xs->push_back(fx);
        ys->push_back(fy);
      }
    };
    collect(u_line - gap - width, u_line - gap, &lx, &ly);
    collect(u_line + gap, u_line + gap + width, &rx, &ry);
  }
  const size_t min_pixels = static_cast<size_t>(options_.min_strip_pixels);
  if (lx.size() < min_pixels || rx.size() < min_pixels) return kNaN;
  double d = (Median(&lx, &ly) - Median(&rx, &ry)).norm();
  if (options_.normalise_by_ground_flow) {
    Eigen::Vector2d moved;
    double ground = options_.min_ground_flow;
    if (ApplyHomography(H, previous_line.bottom, &moved)) {
      ground = std::max(ground, (moved - previous_line.bottom).norm());
    }
    d /= ground;
  }
  return d;
}

Observation ObservationExtractor::Compute(const Track& track, const LineSegment& previous_line,
                                          const cv::Mat& floor_prob_prev,
                                          const cv::Mat& floor_prob_cur,
                                          const Eigen::Matrix3d& H,
                                          double previous_flow_discontinuity,
                                          double* flow_discontinuity_out) const {
  Observation obs;
  const double z1 = FloorSpread(previous_line, floor_prob_prev, floor_prob_cur, H);
  const double d = FlowDiscontinuity(track, previous_line, H);
  if (flow_discontinuity_out) *flow_discontinuity_out = d;
  obs.floor_spread = std::isfinite(z1) ? z1 : 0.0;
  const bool z2_ok = std::isfinite(d) && std::isfinite(previous_flow_discontinuity);
  obs.flow_spread = z2_ok ? d - previous_flow_discontinuity : 0.0;
  obs.valid = std::isfinite(z1) && z2_ok;
  return obs;
}

std::vector<Observation> ObservationSequence::Update(const std::vector<Track>& tracks,
                                                     const cv::Mat& floor_prob_prev,
                                                     const cv::Mat& floor_prob_cur,
                                                     const Eigen::Matrix3d& H) {
  return UpdateImpl(tracks, floor_prob_prev, floor_prob_cur, H, nullptr);
}

std::vector<Observation> ObservationSequence::Update(const std::vector<Track>& tracks,
                                                     const cv::Mat& floor_prob_prev,
                                                     const cv::Mat& floor_prob_cur,
                                                     const Eigen::Matrix3d& H,
                                                     const CameraMotion& motion) {
  return UpdateImpl(tracks, floor_prob_prev, floor_prob_cur, H, &motion);
}

void ObservationSequence::GeometricCues(const Track& track, const LineSegment& previous_line,
                                        const cv::Mat& floor_cur, const CameraMotion& m,
                                        const IdLines& neighbours_now,
                                        const IdLines& neighbours_then, State* st,
                                        Observation* obs) const {
  const ObservationOptions& o = extractor_.options();
  // Parallax of each side against the edge's depth, from the previous frame
  // (the tracker's patch flow) or from the frame k back (a flow of its own).
  std::array<double, 4> sums = {kNaN, kNaN, kNaN, kNaN};
  const int k = o.parallax_baseline_frames;
  LineSegment prev_line = previous_line;
  Eigen::Isometry3d world_from_prev = m.world_from_prev;
  cv::Rect patch = track.patch;
  const cv::Mat* flow_ptr = &track.patch_flow;
  thread_local cv::Mat baseline_flow;
  // With parallax_sweep the strips are matched between the two grey images
  // directly (SweepAlpha), no flow.
  bool sweep = false;
  if (k > 1) {
    flow_ptr = nullptr;
    // st->lines: oldest first, the newest is the previous frame's.
    if (m.baseline_gray != nullptr && m.current_gray != nullptr &&
        (m.baseline_flow != nullptr || o.parallax_sweep) &&
        st->lines.size() >= static_cast<size_t>(k) && st->frames >= k &&
        (st->frames - k) % o.parallax_baseline_stride == 0 && !m.baseline_gray->empty() &&
        m.baseline_gray->size() == m.current_gray->size()) {
      prev_line = st->lines[st->lines.size() - static_cast<size_t>(k)];
      world_from_prev = m.world_from_baseline;
      const double reach =
          o.parallax_strip_gap +
          (o.parallax_sweep ? o.parallax_sweep_strips : 1) * o.parallax_strip_width + 2.0;
      const double x0 = std::min(prev_line.top.x(), prev_line.bottom.x()) - reach,
                   x1 = std::max(prev_line.top.x(), prev_line.bottom.x()) + reach;
      const double y0 = std::min(prev_line.top.y(), prev_line.bottom.y()),
                   y1 = std::max(prev_line.top.y(), prev_line.bottom.y());
      const cv::Rect image(0, 0, m.baseline_gray->cols, m.baseline_gray->rows);
      patch = cv::Rect(cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
                       cv::Point(static_cast<int>(std::ceil(x1)) + 1, static_cast<int>(std::ceil(y1)) + 1)) &
              image;
      if (patch.width >= 2 && patch.height >= 2) {
        if (o.parallax_sweep) {
          sweep = m.baseline_gray->type() == CV_8UC1 && m.current_gray->type() == CV_8UC1 &&
                  m.current_gray->cols >= 2 && m.current_gray->rows >= 2;
        } else if (m.baseline_flow->Compute(*m.baseline_gray, *m.current_gray, patch, &baseline_flow)
                       .ok()) {
          flow_ptr = &baseline_flow;
        }
      }
    }
  }
  const Eigen::Matrix3d R_wp = world_from_prev.linear();
  const Eigen::Vector3d centre = world_from_prev.translation();
  const auto ray_of = [&m](const Eigen::Vector2d& p) {
    return Eigen::Vector3d((p.x() - m.cx) / m.fx, (p.y() - m.cy) / m.fy, 1.0);
  };
  // The floor point under the current line's lower end (world z = 0 on its
  // ray from the current camera); false when the ray does not go down.
  const auto floor_under_current = [&](Eigen::Vector3d* base) {
    const Eigen::Vector3d c_cur = m.world_from_cur.translation();
    const Eigen::Vector3d ray_cur = m.world_from_cur.linear() * ray_of(track.line.bottom);
    if (!(ray_cur.z() < -1e-9 && c_cur.z() > 0)) return false;
    *base = c_cur + (c_cur.z() / -ray_cur.z()) * ray_cur;
    return true;
  };
  const double down = (R_wp * ray_of(prev_line.bottom)).z();
  const double dv = prev_line.bottom.y() - prev_line.top.y();
  // The edge's depth in the frame the flow starts from: from that frame's
  // lower end, or (parallax_depth_from_current) from the current one's,
  // the floor point under it carried into that frame.
  double z_e = down < -1e-9 && centre.z() > 0 ? centre.z() / -down : kNaN;
  if (o.parallax_depth_from_current) {
    z_e = kNaN;
    Eigen::Vector3d base;
    if (floor_under_current(&base)) z_e = (world_from_prev.inverse() * base).z();
  }
  const bool have_flow = flow_ptr != nullptr && !flow_ptr->empty() &&
                         flow_ptr->type() == CV_32FC2 && flow_ptr->size() == patch.size();
  if ((have_flow || sweep) && z_e > 0 && dv >= 1.0) {
    const Eigen::Isometry3d cur_from_prev = m.world_from_cur.inverse() * world_from_prev;
    const auto project = [&m](const Eigen::Vector3d& x, Eigen::Vector2d* q) {
      if (!(x.z() > 1e-9)) return false;
      *q = Eigen::Vector2d(m.fx * x.x() / x.z() + m.cx, m.fy * x.y() / x.z() + m.cy);
      return true;
    };
    const int v0 = std::max(patch.y, static_cast<int>(std::ceil(prev_line.top.y())));
    const int v1 = std::min(patch.y + patch.height - 1,
                            static_cast<int>(std::floor(prev_line.bottom.y())));
    // The column of the line then at row v (extrapolated past its ends).
    const auto u_at = [&](double v) {
      return prev_line.bottom.x() + (prev_line.bottom.y() - v) / dv * (prev_line.top.x() - prev_line.bottom.x());
    };
    thread_local std::vector<float> fx, fy;
    thread_local std::vector<SweepPixel> sweep_pixels, sweep_inside;
    thread_local std::vector<double> sweep_score;
    const Eigen::Matrix3d R_cp = cur_from_prev.linear();
    const Eigen::Vector3d t_cp = cur_from_prev.translation();
    for (int side = 0; side < 2 && v1 >= v0; ++side) {
      const double sign = side == 0 ? 1.0 : -1.0;
      double outer =
          o.parallax_strip_gap + (sweep ? o.parallax_sweep_strips : 1) * o.parallax_strip_width;
      if (o.clip_at_neighbours) {
        outer = ClippedOuter(prev_line, track.id, sign, v0, v1, outer, o.neighbour_margin_px,
                             neighbours_then);
        if (!(outer > o.parallax_strip_gap)) continue;
      }
      if (sweep) {
        // parallax_sweep_strips strips side by side from the gap (clipped
        // at `outer` with clip_at_neighbours); the side's α is the largest
        // of theirs, weighed by its strip's |f_∞ − f_e|².
        const double limit = o.clip_at_neighbours
                                 ? outer
                                 : o.parallax_strip_gap + o.parallax_sweep_strips * o.parallax_strip_width;
        double best = kNaN, best_weight = kNaN;
        for (int j = 0; j < o.parallax_sweep_strips; ++j) {
          const double inner = o.parallax_strip_gap + j * o.parallax_strip_width;
          const double out = std::min(inner + o.parallax_strip_width, limit);
          if (!(out > inner)) break;
          sweep_pixels.clear();
          for (int v = v0; v <= v1; v += o.sample_step) {
            const double u_line = u_at(v);
            const double a = u_line + sign * inner, b = u_line + sign * out;
            const int c0 = std::max(patch.x, static_cast<int>(std::ceil(std::min(a, b))));
            const int c1 = std::min(patch.x + patch.width - 1, static_cast<int>(std::floor(std::max(a, b))));
            // Each pixel's own q_e and d (they vary across the strip).
            const uint8_t* row = m.baseline_gray->ptr<uint8_t>(v);
            for (int c = c0; c <= c1; c += o.sample_step) {
              const Eigen::Vector3d ray = ray_of(Eigen::Vector2d(c, v));
              const Eigen::Vector3d xe = R_cp * (ray * z_e) + t_cp, xi = R_cp * ray;
              if (!(xe.z() > 1e-9) || !(xi.z() > 1e-9)) continue;
              const double qx = m.fx * xe.x() / xe.z() + m.cx, qy = m.fy * xe.y() / xe.z() + m.cy;
              const double ix = m.fx * xi.x() / xi.z() + m.cx, iy = m.fy * xi.y() / xi.z() + m.cy;
              sweep_pixels.push_back({static_cast<float>(row[c]), static_cast<float>(qx),
                                      static_cast<float>(qy), static_cast<float>(ix - qx),
                                      static_cast<float>(iy - qy)});
            }
          }
          const double v_mid = 0.5 * (v0 + v1);
          const Eigen::Vector2d p(u_at(v_mid) + sign * 0.5 * (inner + out), v_mid);
          Eigen::Vector2d q_e, q_inf;
          if (!project(cur_from_prev * (ray_of(p) * z_e), &q_e) ||
              !project(cur_from_prev.linear() * ray_of(p), &q_inf)) {
            continue;
          }
          const Eigen::Vector2d d = q_inf - q_e;
          // The grid's step is parallax_sweep_step_px along d at the strip's
          // middle, at most kMaxSweepSteps values.
          const double span = kSweepAlphaMax - kSweepAlphaMin;
          const int n = std::clamp(static_cast<int>(std::ceil(span * d.norm() / o.parallax_sweep_step_px)) + 1,
                                   3, kMaxSweepSteps);
          const double alpha = SweepAlpha(sweep_pixels, *m.current_gray, kSweepAlphaMin, kSweepAlphaMax, n,
                                          o.parallax_sweep_min_ncc, o.parallax_sweep_min_variance,
                                          o.min_strip_pixels / (o.sample_step * o.sample_step) + 1,
                                          &sweep_inside, &sweep_score);
          if (std::isfinite(alpha) && !(alpha <= best)) {
            best = alpha;
            best_weight = d.squaredNorm();
          }
        }
        if (std::isfinite(best)) {
          sums[2 * side] = best * best_weight;
          sums[2 * side + 1] = best_weight;
        }
        continue;
      }
      const cv::Mat& flow = *flow_ptr;  // have_flow: no sweep
      fx.clear();
      fy.clear();
      for (int v = v0; v <= v1; v += o.sample_step) {
        const double u_line = u_at(v);
        const double a = u_line + sign * o.parallax_strip_gap, b = u_line + sign * outer;
        const int c0 = std::max(patch.x, static_cast<int>(std::ceil(std::min(a, b))));
        const int c1 = std::min(patch.x + patch.width - 1,
                                static_cast<int>(std::floor(std::max(a, b))));
        const float* row = flow.ptr<float>(v - patch.y);
        for (int c = c0; c <= c1; ++c) {
          const float x = row[2 * (c - patch.x)], y = row[2 * (c - patch.x) + 1];
          if (!std::isfinite(x) || !std::isfinite(y)) continue;
          fx.push_back(x);
          fy.push_back(y);
        }
      }
      if (fx.size() < static_cast<size_t>(o.min_strip_pixels)) continue;
      const Eigen::Vector2d f_obs = Median(&fx, &fy);
      const double v_mid = 0.5 * (v0 + v1);
      const double u_mid = u_at(v_mid) +
                           sign * (outer < o.parallax_strip_gap + o.parallax_strip_width
                                       ? 0.5 * (o.parallax_strip_gap + outer)
                                       : o.parallax_strip_gap + 0.5 * o.parallax_strip_width);
      const Eigen::Vector2d p(u_mid, v_mid);
      const Eigen::Vector3d ray = ray_of(p);
      Eigen::Vector2d q_e, q_inf;
      if (!project(cur_from_prev * (ray * z_e), &q_e) ||
          !project(cur_from_prev.linear() * ray, &q_inf)) {
        continue;
      }
      const Eigen::Vector2d f_e = q_e - p, d = q_inf - q_e;
      sums[2 * side] = (f_obs - f_e).dot(d);
      sums[2 * side + 1] = d.squaredNorm();
    }
  }
  ++st->frames;
  st->parallax.push_back(sums);
  while (st->parallax.size() > static_cast<size_t>(o.parallax_window_frames)) st->parallax.pop_front();
  double alpha[2] = {kNaN, kNaN};
  for (int side = 0; side < 2; ++side) {
    double num = 0.0, den = 0.0;
    for (const auto& f : st->parallax) {
      if (std::isfinite(f[2 * side]) && std::isfinite(f[2 * side + 1])) {
        num += f[2 * side];
        den += f[2 * side + 1];
      }
    }
    if (den >= o.min_parallax_px2) alpha[side] = num / den;
  }
  // Floor above the base row on each side (current frame).
  double floor[2] = {kNaN, kNaN};
  if (!floor_cur.empty() && floor_cur.type() == CV_32FC1) {
    const Eigen::Vector2d b = track.line.bottom;
    const cv::Rect image(0, 0, floor_cur.cols, floor_cur.rows);
    for (int side = 0; side < 2; ++side) {
      const double sign = side == 0 ? 1.0 : -1.0;
      const int y1 = static_cast<int>(std::lround(b.y())) - o.floor_beyond_lift;
      int width = o.floor_beyond_width;
      if (o.clip_at_neighbours) {
        const double outer =
            ClippedOuter(track.line, track.id, sign, y1 - o.floor_beyond_height, y1,
                         o.patch_gap + o.floor_beyond_width, o.neighbour_margin_px, neighbours_now);
        width = std::min(width, static_cast<int>(std::floor(outer - o.patch_gap)));
        if (width < 2) continue;
      }
      const int x0 = static_cast<int>(
          std::lround(side == 0 ? b.x() + o.patch_gap : b.x() - o.patch_gap - width));
      const cv::Rect box = cv::Rect(x0, y1 - o.floor_beyond_height, width, o.floor_beyond_height) & image;
      if (box.area() < width * o.floor_beyond_height / 2) continue;
      floor[side] = cv::mean(floor_cur(box))[0];
    }
  }
  const bool both_alpha = std::isfinite(alpha[0]) && std::isfinite(alpha[1]);
  int far = -1;
  if (both_alpha) {
    far = alpha[0] >= alpha[1] ? 0 : 1;
  } else if (std::isfinite(alpha[0]) || std::isfinite(alpha[1])) {
    far = std::isfinite(alpha[0]) ? 0 : 1;
  }
  if (far >= 0) {
    obs->parallax = alpha[far];
    if (both_alpha) obs->parallax_contrast = alpha[far] - alpha[1 - far];
  }
  if (far < 0 && std::isfinite(floor[0]) && std::isfinite(floor[1])) far = floor[0] >= floor[1] ? 0 : 1;
  if (far >= 0 && std::isfinite(floor[far])) obs->floor_beyond = floor[far];
  if (std::isfinite(floor[0]) || std::isfinite(floor[1])) {
    obs->floor_side_max = std::max(std::isfinite(floor[0]) ? floor[0] : 0.0,
                                   std::isfinite(floor[1]) ? floor[1] : 0.0);
  }
  // The upper end's height: the floor point B under the current lower end,
  // the vertical through it, and the point of the upper end's ray c + s·r
  // whose horizontal distance from c is B's along the ray's direction.
  {
    const Eigen::Vector3d c = m.world_from_cur.translation();
    const Eigen::Vector3d rt = m.world_from_cur.linear() * ray_of(track.line.top);
    const Eigen::Vector2d across(rt.x(), rt.y());
    Eigen::Vector3d base;
    if (across.squaredNorm() > 1e-12 && floor_under_current(&base)) {
      const double s = across.dot((base - c).head<2>()) / across.squaredNorm();
      if (s > 0) {
        const double height = c.z() + s * rt.z();
        if (std::isfinite(height) && !(height <= st->top_height)) st->top_height = height;
      }
    }
  }
  obs->top_height = std::min(st->top_height, o.top_height_max);
}

std::vector<Observation> ObservationSequence::UpdateImpl(const std::vector<Track>& tracks,
                                                         const cv::Mat& floor_prob_prev,
                                                         const cv::Mat& floor_prob_cur,
                                                         const Eigen::Matrix3d& H,
                                                         const CameraMotion* motion) {
  const ObservationOptions& o = extractor_.options();
  const size_t floor_window = static_cast<size_t>(o.floor_window_frames);
  const size_t flow_window = static_cast<size_t>(o.flow_window_frames);
  const size_t keep = std::max(floor_window, flow_window);
  // Lines are kept for the longest look back (the parallax baseline too).
  const size_t keep_lines = std::max(keep, static_cast<size_t>(o.parallax_baseline_frames));
  // The floor maps are only kept for a window longer than one frame.
  const bool buffer = floor_window > 1;
  if (buffer) {
    if (floors_.empty()) {
      floors_.push_back(floor_prob_prev.clone());
      to_current_.push_back(Eigen::Matrix3d::Identity());
    }
    // The oldest map leaves now: its buffer takes the new one (a 640×480
    // map is 1.2 MB, fresh pages each frame otherwise).
    cv::Mat slot;
    if (floors_.size() > keep) {
      slot = std::move(floors_.front());
      floors_.pop_front();
      to_current_.pop_front();
    }
    for (Eigen::Matrix3d& m : to_current_) m = H * m;
    floor_prob_cur.copyTo(slot);
    floors_.push_back(std::move(slot));
    to_current_.push_back(Eigen::Matrix3d::Identity());
    while (floors_.size() > keep + 1) {
      floors_.pop_front();
      to_current_.pop_front();
    }
  }
  // Every track's line now and at the frame the parallax flow starts from
  // (parallax_baseline_frames back), for the windows' clipping (read before
  // the states move to `next`).
  IdLines neighbours_now, neighbours_then;
  if (o.clip_at_neighbours && motion != nullptr) {
    const size_t kb = static_cast<size_t>(o.parallax_baseline_frames);
    for (const Track& track : tracks) {
      neighbours_now.emplace_back(track.id, track.line);
      auto it = state_.find(track.id);
      if (it != state_.end() && it->second.lines.size() >= kb) {
        neighbours_then.emplace_back(track.id, it->second.lines[it->second.lines.size() - kb]);
      }
    }
  }
  std::unordered_map<int, State> next;
  next.reserve(tracks.size());
  std::vector<Observation> out;
  out.reserve(tracks.size());
  for (const Track& track : tracks) {
    auto it = state_.find(track.id);
    if (it == state_.end()) {
      // No previous line: z1 needs one; the discontinuity can already be taken.
      State st;
      st.lines.push_back(track.line);
      st.discontinuities.push_back(extractor_.FlowDiscontinuity(track, track.line, H));
      Observation first;
      if (motion) {
        GeometricCues(track, track.line, floor_prob_cur, *motion, neighbours_now, neighbours_then,
                      &st, &first);
      }
      next[track.id] = std::move(st);
      out.push_back(first);
      continue;
    }
    State& st = it->second;
    const LineSegment& previous_line = st.lines.back();
    // z1 over k = min(window, frames of track history) frames: the track's
    // line and the floor map k frames ago, the ground homography chained
    // since (a plane's homographies compose exactly).
    double z1;
    if (buffer) {
      const size_t k = std::min({floor_window, st.lines.size(), floors_.size() - 1});
      z1 = extractor_.FloorSpread(st.lines[st.lines.size() - k], floors_[floors_.size() - 1 - k],
                                  floor_prob_cur, to_current_[to_current_.size() - 1 - k]);
    } else {
      z1 = extractor_.FloorSpread(previous_line, floor_prob_prev, floor_prob_cur, H);
    }
    const double d = extractor_.FlowDiscontinuity(track, previous_line, H);
    const size_t kf = std::min(flow_window, st.discontinuities.size());
    const double d_ref = st.discontinuities[st.discontinuities.size() - kf];
    Observation obs;
    obs.floor_spread = std::isfinite(z1) ? z1 : 0.0;
    const bool z2_ok = std::isfinite(d) && (!o.flow_change || std::isfinite(d_ref));
    obs.flow_spread = z2_ok ? (o.flow_change ? d - d_ref : d) : 0.0;
    obs.valid = std::isfinite(z1) && z2_ok;
    if (motion) {
      GeometricCues(track, previous_line, floor_prob_cur, *motion, neighbours_now, neighbours_then,
                    &st, &obs);
    }
    out.push_back(obs);
    st.lines.push_back(track.line);
    st.discontinuities.push_back(d);
    while (st.lines.size() > keep_lines) st.lines.pop_front();
    while (st.discontinuities.size() > keep) st.discontinuities.pop_front();
    next[track.id] = std::move(st);
  }
  state_.swap(next);
  return out;
}

}  // namespace monofrontier::detector
