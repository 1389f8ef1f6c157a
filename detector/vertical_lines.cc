#include "detector/vertical_lines.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <utility>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edge_drawing.hpp>
#include <opencv2/ximgproc/fast_line_detector.hpp>

namespace monofrontier::detector {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Union-find over segment indices.
int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

Status VerticalLineOptions::Check() const {
  if (method != Method::kLsd && method != Method::kFld && method != Method::kEdLines &&
      method != Method::kVedge) {
    return Error{"vertical_lines.method: unknown value " + std::to_string(static_cast<int>(method))};
  }
  return OptionCheck("vertical_lines")
      .In("max_angle_deg", max_angle_deg, 0, 45, OptionCheck::kOpenClosed)
      .Gt("min_length_px", min_length_px, 0)
      .Gt("min_fragment_px", min_fragment_px, 0)
      .Ge("merge_gap_px", merge_gap_px, 0)
      .Ge("merge_offset_px", merge_offset_px, 0)
      .Gt("floor_touch_px", floor_touch_px, 0)
      .Ge("floor_window_half_width_px", floor_window_half_width_px, 0)
      .In("floor_min_prob", floor_min_prob, 0, 1, OptionCheck::kClosed)
      .In("scale", scale, 0, 1, OptionCheck::kOpenClosed)
      .In("vertical_scale", vertical_scale, 0, 1, OptionCheck::kOpenClosed)
      .Gt("vedge_min_gradient", vedge_min_gradient, 0)
      .Gt("vedge_link_px", vedge_link_px, 0)
      .Ge("vedge_faint_rows", vedge_faint_rows, 0)
      .Ge("vedge_faint_half_width", vedge_faint_half_width, 1)
      .Gt("vedge_faint_link_px", vedge_faint_link_px, 0)
      .Gt("vedge_faint_min_gradient", vedge_faint_min_gradient, 0);
}

Result<VerticalLineOptions::Method> ParseVerticalLineMethod(const std::string& name) {
  if (name == "lsd") return VerticalLineOptions::Method::kLsd;
  if (name == "fld") return VerticalLineOptions::Method::kFld;
  if (name == "edlines") return VerticalLineOptions::Method::kEdLines;
  if (name == "vedge") return VerticalLineOptions::Method::kVedge;
  return Error{"unknown line detector '" + name + "'; expected one of: lsd, fld, edlines, vedge"};
}

const char* VerticalLineMethodName(VerticalLineOptions::Method method) {
  switch (method) {
    case VerticalLineOptions::Method::kLsd:
      return "lsd";
    case VerticalLineOptions::Method::kFld:
      return "fld";
    case VerticalLineOptions::Method::kEdLines:
      return "edlines";
    case VerticalLineOptions::Method::kVedge:
      return "vedge";
  }
  return "unknown";
}

Eigen::Vector3d VerticalVanishingPoint(const Eigen::Vector3d& vertical_in_camera,
                                       const CameraIntrinsics& intrinsics) {
  return intrinsics.K() * vertical_in_camera;
}

double AngleToVanishingPointDeg(const LineSegment& segment, const Eigen::Vector3d& vp) {
  const Eigen::Vector2d d = segment.bottom - segment.top;
  const Eigen::Vector2d m = 0.5 * (segment.bottom + segment.top);
  // Direction from m towards vp, valid for finite and infinite vp alike.
  const Eigen::Vector2d to_vp = vp.head<2>() - vp.z() * m;
  const double nd = d.norm();
  const double nv = to_vp.norm();
  if (nd < 1e-9 || nv < 1e-9 * std::max(1.0, std::abs(vp.z()))) return 90.0;
  const double cos_angle = std::min(1.0, std::abs(d.dot(to_vp)) / (nd * nv));
  return std::acos(cos_angle) * 180.0 / kPi;
}

namespace {

// The chain linking of the kVedge detector: local maxima of |grad| (a w × h
// row-major horizontal gradient, zero where undefined) of at least
// `threshold`, linked down the rows (DetectVerticalEdgeChains()).
std::vector<cv::Vec4f> LinkGradientMaxima(const std::vector<float>& grad, int w, int h,
                                          double threshold, double link_px, int max_gap_rows) {
  std::vector<cv::Vec4f> out;

  // Least-squares line u = a + b·v through (u, v) points, unit weights.
  struct LineFit {
    int n = 0;
    double sv = 0, su = 0, svv = 0, suv = 0;
    void Add(double u, double v) {
      ++n;
      sv += v;
      su += u;
      svv += v * v;
      suv += u * v;
    }
    // u at row v; the mean u when the rows do not determine a slope.
    double At(double v) const {
      const double mv = sv / n, mu = su / n, var = svv / n - mv * mv;
      return var > 1e-9 ? mu + (suv / n - mu * mv) / var * (v - mv) : mu;
    }
  };
  struct Chain {
    int sign = 0;
    int last_row = 0;
    double last_x = 0;
    LineFit fit;
    std::vector<std::pair<float, int>> points;  // (x, row)
    // Where the chain continues in row v: its fitted line once it has 3
    // points (one per row, so the rows determine a slope), else its last x.
    double Predict(double v) const { return fit.n < 3 ? last_x : fit.At(v); }
    void Add(double x, int row) {
      last_row = row;
      last_x = x;
      fit.Add(x, row);
      points.emplace_back(static_cast<float>(x), row);
    }
  };
  std::vector<Chain> chains;
  std::vector<int> active, next_active;  // chain indices, sorted by last_x
  struct Point {
    double x;
    int sign;
  };
  std::vector<Point> points;
  std::vector<char> taken;
  std::vector<int> started;
  // A finished chain: ends that a gap separates from the rest are dropped
  // (a noise maximum just above a line's top end would otherwise lengthen
  // it), then at least 3 points remain and the line is refitted.
  auto close = [&](Chain& c) {
    auto& p = c.points;
    size_t b = 0, e = p.size();
    while (e - b >= 2 && p[b + 1].second - p[b].second > 1) ++b;
    while (e - b >= 2 && p[e - 1].second - p[e - 2].second > 1) --e;
    if (e - b < 3) return;
    LineFit fit;
    for (size_t i = b; i < e; ++i) fit.Add(p[i].first, p[i].second);
    const double top_v = p[b].second - 0.5, bottom_v = p[e - 1].second + 0.5;
    out.emplace_back(static_cast<float>(fit.At(top_v)), static_cast<float>(top_v),
                     static_cast<float>(fit.At(bottom_v)), static_cast<float>(bottom_v));
  };
  for (int r = 0; r < h; ++r) {
    const float* g = grad.data() + static_cast<size_t>(r) * w;
    // Local maxima of |gradient| (>= left, > right: one per plateau of two).
    points.clear();
    for (int u = 1; u + 1 < w; ++u) {
      const float m = std::abs(g[u]);
      if (m < threshold) continue;
      const float ml = std::abs(g[u - 1]), mr = std::abs(g[u + 1]);
      if (m < ml || m <= mr) continue;
      const double denom = ml - 2.0 * m + mr;
      const double offset = denom < 0 ? 0.5 * (ml - mr) / denom : 0.0;
      points.push_back({u + offset, g[u] > 0 ? 1 : -1});
    }
    // Each maximum continues the nearest chain of its sign within link_px
    // (by prediction) that has no point in this row yet; else starts one.
    taken.assign(active.size(), 0);
    started.clear();
    size_t lo = 0;
    for (const Point& p : points) {
      // active is sorted by last_x; chains are near-vertical, so their
      // prediction lies within a few pixels of last_x.
      const double reach = link_px + 2.0;
      while (lo < active.size() && chains[active[lo]].last_x < p.x - reach) ++lo;
      int best = -1;
      double best_d = link_px;
      for (size_t k = lo; k < active.size() && chains[active[k]].last_x <= p.x + reach; ++k) {
        if (taken[k]) continue;
        const Chain& c = chains[active[k]];
        if (c.sign != p.sign) continue;
        const double d = std::abs(c.Predict(r) - p.x);
        if (d <= best_d) {
          best_d = d;
          best = static_cast<int>(k);
        }
      }
      if (best >= 0) {
        taken[best] = 1;
        chains[active[best]].Add(p.x, r);
      } else {
        Chain c;
        c.sign = p.sign;
        c.Add(p.x, r);
        chains.push_back(std::move(c));
        started.push_back(static_cast<int>(chains.size()) - 1);
      }
    }
    // Chains that missed more than max_gap_rows rows end here.
    next_active.clear();
    for (int idx : active) {
      if (r - chains[idx].last_row > max_gap_rows) {
        close(chains[idx]);
        chains[idx].points = {};
      } else {
        next_active.push_back(idx);
      }
    }
    next_active.insert(next_active.end(), started.begin(), started.end());
    std::sort(next_active.begin(), next_active.end(), [&](int a, int b) {
      return chains[a].last_x < chains[b].last_x || (chains[a].last_x == chains[b].last_x && a < b);
    });
    active.swap(next_active);
  }
  for (int idx : active) close(chains[idx]);
  return out;
}

// Lower median of `values` (reordered), the element the sorted order puts
// at index (n - 1) / 2; 0 when empty.
float LowerMedian(std::vector<float>* values) {
  if (values->empty()) return 0.0f;
  auto mid = values->begin() + static_cast<std::ptrdiff_t>((values->size() - 1) / 2);
  std::nth_element(values->begin(), mid, values->end());
  return *mid;
}

}  // namespace

std::vector<cv::Vec4f> DetectVerticalEdgeChains(const cv::Mat& image, double min_gradient,
                                                double link_px, int max_gap_rows) {
  if (image.empty() || image.type() != CV_8UC1 || image.cols < 3) return {};
  const int w = image.cols, h = image.rows;
  // Horizontal gradient of every row, and its noise level: most pixels lie
  // on flat surfaces, so the median |gradient| is the noise's (sigma =
  // 1.4826 median for Gaussian noise). Maxima must clear 3.5 sigma as well
  // as min_gradient (about 1 in 2000 noise pixels do).
  std::vector<float> grad(static_cast<size_t>(w) * h, 0.0f);
  std::array<int, 256> histogram{};
  for (int r = 0; r < h; ++r) {
    const uint8_t* row = image.ptr<uint8_t>(r);
    float* g = grad.data() + static_cast<size_t>(r) * w;
    for (int u = 1; u + 1 < w; ++u) {
      const int d = static_cast<int>(row[u + 1]) - row[u - 1];
      g[u] = static_cast<float>(d);
      ++histogram[std::abs(d)];
    }
  }
  const int64_t total = static_cast<int64_t>(h) * (w - 2);
  int median = 0;
  for (int64_t seen = 0; median < 256; ++median) {
    seen += histogram[median];
    if (2 * seen >= total) break;
  }
  const double noise_sigma = 1.4826 * median;
  const int threshold = static_cast<int>(std::ceil(std::max(min_gradient, 3.5 * noise_sigma)));
  return LinkGradientMaxima(grad, w, h, threshold, link_px, max_gap_rows);
}

std::vector<cv::Vec4f> DetectFaintVerticalEdgeChains(const cv::Mat& image, int half_width,
                                                     double min_gradient, double link_px,
                                                     int max_gap_rows) {
  if (image.empty() || image.type() != CV_32FC1 || half_width < 1 || image.cols < 2 * half_width + 1) {
    return {};
  }
  const int w = image.cols, h = image.rows, k = half_width;
  // Box derivative: the mean of the k pixels right of u minus the mean of
  // the k pixels left of it, by a running sum per row. A step of contrast C
  // gives C at the step as I(u+1) - I(u-1) does, its noise sqrt(2/k) sigma
  // instead of sqrt(2) sigma.
  std::vector<float> grad(static_cast<size_t>(w) * h, 0.0f);
  std::vector<float> magnitudes;
  magnitudes.reserve(static_cast<size_t>(w - 2 * k) * h);
  std::vector<double> prefix(static_cast<size_t>(w) + 1);
  for (int r = 0; r < h; ++r) {
    const float* row = image.ptr<float>(r);
    prefix[0] = 0.0;
    for (int u = 0; u < w; ++u) prefix[u + 1] = prefix[u] + row[u];
    float* g = grad.data() + static_cast<size_t>(r) * w;
    for (int u = k; u + k < w; ++u) {
      const double right = prefix[u + k + 1] - prefix[u + 1];
      const double left = prefix[u] - prefix[u - k];
      g[u] = static_cast<float>((right - left) / k);
      magnitudes.push_back(std::abs(g[u]));
    }
  }
  const double noise_sigma = 1.4826 * LowerMedian(&magnitudes);
  const double threshold = std::max(min_gradient, 3.5 * noise_sigma);
  return LinkGradientMaxima(grad, w, h, threshold, link_px, max_gap_rows);
}

std::vector<LineSegment> MergeCollinearSegments(const std::vector<LineSegment>& segments,
                                                double gap_px, double offset_px) {
  const int n = static_cast<int>(segments.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const LineSegment& a = segments[i].Length() >= segments[j].Length() ? segments[i] : segments[j];
      const LineSegment& b = &a == &segments[i] ? segments[j] : segments[i];
      const double len = a.Length();
      if (len < 1e-9) continue;
      const Eigen::Vector2d dir = (a.bottom - a.top) / len;
      const Eigen::Vector2d normal(-dir.y(), dir.x());
      if (std::abs(normal.dot(b.top - a.top)) > offset_px) continue;
      if (std::abs(normal.dot(b.bottom - a.top)) > offset_px) continue;
      const double t0 = dir.dot(b.top - a.top);
      const double t1 = dir.dot(b.bottom - a.top);
      const double gap = std::max(std::min(t0, t1) - len, -std::max(t0, t1));
      if (gap > gap_px) continue;
      parent[Find(parent, i)] = Find(parent, j);
    }
  }
  std::vector<std::vector<int>> clusters(n);
  for (int i = 0; i < n; ++i) clusters[Find(parent, i)].push_back(i);

  std::vector<LineSegment> merged;
  for (const auto& cluster : clusters) {
    if (cluster.empty()) continue;
    if (cluster.size() == 1) {
      merged.push_back(segments[cluster[0]]);
      continue;
    }
    // Fit u = a + b·v through the end points weighted by fragment length (the
    // lines are images of vertical lines, so never horizontal), then span the
    // extreme v of all fragments.
    double sw = 0, sv = 0, su = 0, svv = 0, suv = 0;
    double v_min = 1e300, v_max = -1e300;
    for (int i : cluster) {
      const LineSegment& s = segments[i];
      const double w = s.Length();
      for (const Eigen::Vector2d& p : {s.top, s.bottom}) {
        sw += w;
        sv += w * p.y();
        su += w * p.x();
        svv += w * p.y() * p.y();
        suv += w * p.x() * p.y();
        v_min = std::min(v_min, p.y());
        v_max = std::max(v_max, p.y());
      }
    }
    const double mv = sv / sw, mu = su / sw;
    const double var = svv / sw - mv * mv;
    if (var < 1e-9) {
      merged.push_back(segments[cluster[0]]);
      continue;
    }
    const double slope = (suv / sw - mu * mv) / var;
    LineSegment s;
    s.top = Eigen::Vector2d(mu + slope * (v_min - mv), v_min);
    s.bottom = Eigen::Vector2d(mu + slope * (v_max - mv), v_max);
    merged.push_back(s);
  }
  return merged;
}

struct VerticalLineDetector::Impl {
  VerticalLineOptions options;
  cv::Ptr<cv::LineSegmentDetector> lsd;
  cv::Ptr<cv::ximgproc::FastLineDetector> fld;
  cv::Ptr<cv::ximgproc::EdgeDrawing> ed;
  cv::Mat chroma_buffer;
  cv::Mat gray_buffer;
  cv::Mat small;
  cv::Mat faint_float, faint_small;
  std::vector<cv::Vec4f> raw;
  std::vector<LineSegment> raw_segments;
};

Result<VerticalLineDetector> VerticalLineDetector::Create(const VerticalLineOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  // Raw fragment length threshold at the detection scale (the smaller axis).
  const double min_scale = options.scale * options.vertical_scale;
  const int min_len_scaled = std::max(4, static_cast<int>(options.min_fragment_px * min_scale));
  switch (options.method) {
    case VerticalLineOptions::Method::kLsd:
      // scale 1: the image is already resampled (with area averaging) here.
      impl->lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD, 1.0);
      break;
    case VerticalLineOptions::Method::kFld:
      impl->fld = cv::ximgproc::createFastLineDetector(min_len_scaled);
      break;
    case VerticalLineOptions::Method::kVedge:
      break;
    case VerticalLineOptions::Method::kEdLines: {
      impl->ed = cv::ximgproc::createEdgeDrawing();
      cv::ximgproc::EdgeDrawing::Params params;
      params.MinLineLength = min_len_scaled;
      impl->ed->setParams(params);
      break;
    }
  }
  return VerticalLineDetector(std::move(impl));
}

VerticalLineDetector::VerticalLineDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VerticalLineDetector::VerticalLineDetector(VerticalLineDetector&&) noexcept = default;
VerticalLineDetector& VerticalLineDetector::operator=(VerticalLineDetector&&) noexcept = default;
VerticalLineDetector::~VerticalLineDetector() = default;

const VerticalLineOptions& VerticalLineDetector::options() const { return impl_->options; }

const std::vector<LineSegment>& VerticalLineDetector::last_raw_segments() const {
  return impl_->raw_segments;
}

Status VerticalLineDetector::CheckInput(const cv::Mat& gray, const Eigen::Vector3d& vertical_in_camera,
                                        const CameraIntrinsics& intrinsics,
                                        const cv::Mat& floor_prob) const {
  if (gray.empty()) return Error{"image is empty"};
  if (gray.type() != CV_8UC1 && gray.type() != CV_8UC3 && gray.type() != CV_8UC4) {
    return Error{"image must be 8-bit with 1, 3 or 4 channels, got OpenCV type " +
                 cv::typeToString(gray.type())};
  }
  if (gray.cols != intrinsics.width || gray.rows != intrinsics.height) {
    return Error{"image is " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
                 " but the intrinsics say " + std::to_string(intrinsics.width) + "x" +
                 std::to_string(intrinsics.height)};
  }
  if (!floor_prob.empty()) {
    if (floor_prob.type() != CV_32FC1) {
      return Error{"floor_prob must be CV_32FC1, got " + cv::typeToString(floor_prob.type())};
    }
    if (floor_prob.size() != gray.size()) {
      return Error{"floor_prob is " + std::to_string(floor_prob.cols) + "x" +
                   std::to_string(floor_prob.rows) + " but the image is " +
                   std::to_string(gray.cols) + "x" + std::to_string(gray.rows)};
    }
  }
  if (!vertical_in_camera.allFinite() || vertical_in_camera.norm() < 1e-12) {
    return Error{"vertical_in_camera must be a finite non-zero vector"};
  }
  return Status::Ok();
}

std::vector<LineSegment> VerticalLineDetector::Detect(const cv::Mat& gray_in,
                                                      const Eigen::Vector3d& vertical_in_camera,
                                                      const CameraIntrinsics& intrinsics,
                                                      const cv::Mat& floor_prob) {
  Impl& d = *impl_;
  const VerticalLineOptions& o = d.options;
  d.raw_segments.clear();
  const Status input = CheckInput(gray_in, vertical_in_camera, intrinsics, floor_prob);
  if (!input.ok()) {
    std::fprintf(stderr, "warning: vertical lines: %s; no lines\n", input.error().message.c_str());
    return {};
  }
  // Grey input is used as is, BGRA converted; BGR is reduced first (below),
  // so `gray` only gives the size then.
  const cv::Mat* gray = &gray_in;
  if (gray_in.channels() == 4) {
    cv::cvtColor(gray_in, d.gray_buffer, cv::COLOR_BGRA2GRAY);
    gray = &d.gray_buffer;
  }

  // Detect at the (possibly anisotropic) reduced scale, on the grey image
  // and, for colour input, on a chroma image (2R - 2B + 128): adjacent walls
  // often differ in hue far more than in luminance.
  const int ws = std::max(1, static_cast<int>(std::lround(gray->cols * o.scale)));
  const int hs = std::max(1, static_cast<int>(std::lround(gray->rows * o.scale * o.vertical_scale)));
  const double sx = static_cast<double>(ws) / gray->cols;
  const double sy = static_cast<double>(hs) / gray->rows;
  d.raw.clear();
  auto detect_on = [&](const cv::Mat& full, bool faint) {
    const cv::Mat* input_image = &full;
    if (ws != full.cols || hs != full.rows) {
      cv::resize(full, d.small, cv::Size(ws, hs), 0, 0, cv::INTER_AREA);
      input_image = &d.small;
    }
    if (faint && o.method == VerticalLineOptions::Method::kVedge && o.vedge_faint_rows > 1) {
      // The faint-edge pass: rows averaged again by vedge_faint_rows, in
      // float, and its chains mapped back to the detection image's rows.
      const int hf = std::max(1, static_cast<int>(std::lround(static_cast<double>(hs) / o.vedge_faint_rows)));
      input_image->convertTo(d.faint_float, CV_32F);
      cv::resize(d.faint_float, d.faint_small, cv::Size(ws, hf), 0, 0, cv::INTER_AREA);
      const double fy = static_cast<double>(hs) / hf;
      for (cv::Vec4f r : DetectFaintVerticalEdgeChains(
               d.faint_small, o.vedge_faint_half_width, o.vedge_faint_min_gradient, o.vedge_faint_link_px,
               std::max(1, static_cast<int>(std::floor(o.merge_gap_px * sy / fy))))) {
        r[1] = static_cast<float>((r[1] + 0.5) * fy - 0.5);
        r[3] = static_cast<float>((r[3] + 0.5) * fy - 0.5);
        d.raw.push_back(r);
      }
    }
    std::vector<cv::Vec4f> found;
    switch (o.method) {
      case VerticalLineOptions::Method::kLsd:
        d.lsd->detect(*input_image, found);
        break;
      case VerticalLineOptions::Method::kFld:
        d.fld->detect(*input_image, found);
        break;
      case VerticalLineOptions::Method::kEdLines:
        d.ed->detectEdges(*input_image);
        d.ed->detectLines(found);
        break;
      case VerticalLineOptions::Method::kVedge:
        found = DetectVerticalEdgeChains(
            *input_image, o.vedge_min_gradient, o.vedge_link_px,
            std::max(0, static_cast<int>(std::floor(o.merge_gap_px * sy))));
        break;
    }
    d.raw.insert(d.raw.end(), found.begin(), found.end());
  };
  if (gray_in.channels() == 3) {
    // Colour: one resize to the detection scale, grey and chroma from it.
    cv::Mat small_bgr, small_gray;
    cv::resize(gray_in, small_bgr, cv::Size(ws, hs), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small_bgr, small_gray, cv::COLOR_BGR2GRAY);
    detect_on(small_gray, true);
    if (o.chroma) {
      std::vector<cv::Mat> channels;
      cv::split(small_bgr, channels);
      cv::addWeighted(channels[2], 2.0, channels[0], -2.0, 128.0, d.chroma_buffer);
      detect_on(d.chroma_buffer, false);
    }
  } else {
    detect_on(*gray, true);
  }

  // Back to full resolution (pixel centres: u = (u_s + 0.5) / s - 0.5) and
  // the vanishing-point test.
  const Eigen::Vector3d vp = VerticalVanishingPoint(vertical_in_camera, intrinsics);
  std::vector<LineSegment> candidates;
  d.raw_segments.reserve(d.raw.size());
  for (const cv::Vec4f& r : d.raw) {
    Eigen::Vector2d a((r[0] + 0.5) / sx - 0.5, (r[1] + 0.5) / sy - 0.5);
    Eigen::Vector2d b((r[2] + 0.5) / sx - 0.5, (r[3] + 0.5) / sy - 0.5);
    LineSegment s;
    s.bottom = a.y() >= b.y() ? a : b;
    s.top = a.y() >= b.y() ? b : a;
    d.raw_segments.push_back(s);
    const double len = s.Length();
    if (len < o.min_fragment_px) continue;
    // A short fragment's direction is known to about 1 px over its length:
    // widen its tolerance by that; the merged line is tested strictly below.
    const double tolerance = o.max_angle_deg + std::atan(1.0 / len) * 180.0 / kPi;
    if (AngleToVanishingPointDeg(s, vp) > tolerance) continue;
    candidates.push_back(s);
  }

  std::vector<LineSegment> merged = MergeCollinearSegments(candidates, o.merge_gap_px, o.merge_offset_px);

  std::vector<LineSegment> out;
  const int w = gray->cols, h = gray->rows;
  for (const LineSegment& s : merged) {
    if (s.Length() < o.min_length_px) continue;
    if (AngleToVanishingPointDeg(s, vp) > o.max_angle_deg) continue;
    if (!floor_prob.empty()) {
      const int u = static_cast<int>(std::lround(s.bottom.x()));
      const int v = static_cast<int>(std::lround(s.bottom.y()));
      const int hw = static_cast<int>(std::lround(o.floor_window_half_width_px));
      int u0 = std::max(0, u - hw), u1 = std::min(w - 1, u + hw);
      int v0 = std::max(0, v + 1), v1 = std::min(h - 1, v + static_cast<int>(std::lround(o.floor_touch_px)));
      // A bottom end on the last rows: test the last row (the line is cut by
      // the image border and its foot is not visible below it).
      if (v0 > v1) v0 = v1 = h - 1;
      if (u0 > u1) continue;  // bottom end left the image sideways
      const double mean = cv::mean(floor_prob(cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1)))[0];
      if (mean < o.floor_min_prob) continue;
    }
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const LineSegment& a, const LineSegment& b) {
    return a.bottom.x() < b.bottom.x();
  });
  return out;
}

}  // namespace monofrontier::detector
