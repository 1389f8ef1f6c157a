#include "report/html.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/files.h"
#include "report/format.h"

namespace monofrontier::report {
namespace {

// Pixel coordinates with one decimal keep the SVG small and exact enough.
std::string Px(double v) { return FormatFixed(v, 1); }

bool IsJpeg(const std::string& bytes) {
  return bytes.size() > 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
         static_cast<unsigned char>(bytes[1]) == 0xD8 && static_cast<unsigned char>(bytes[2]) == 0xFF;
}

struct Frame {
  double left, top, width, height;
  double x_min, x_max, y_min, y_max;
  double X(double x) const { return left + (x - x_min) / (x_max - x_min) * width; }
  double Y(double y) const { return top + (1.0 - (y - y_min) / (y_max - y_min)) * height; }
};

// The series' line as SVG path data; NaN values start a new piece.
std::string PathData(const Frame& f, const PlotSeries& s) {
  std::string d;
  bool pen_down = false;
  for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    if (!std::isfinite(s.y[i])) {
      pen_down = false;
      continue;
    }
    d += (pen_down ? "L" : "M") + Px(f.X(s.x[i])) + "," + Px(f.Y(s.y[i]));
    pen_down = true;
    if (s.step) {
      // Hold the value until the next step, or one frame past the last one.
      const double next = i + 1 < s.x.size() ? s.x[i + 1] : s.x[i] + 1.0;
      d += "L" + Px(f.X(std::min(next, f.x_max))) + "," + Px(f.Y(s.y[i]));
    }
  }
  return d;
}

void DrawPanel(const PlotPanel& p, double x0, int width, int height, std::ostream& svg) {
  const bool legend = std::any_of(p.series.begin(), p.series.end(),
                                  [](const PlotSeries& s) { return !s.label.empty(); });
  Frame f;
  f.left = x0 + 52;
  f.top = 28;
  f.width = width - 52 - (legend ? 140 : 14);
  f.height = height - 28 - 42;
  f.x_min = p.x_min;
  f.x_max = p.x_max > p.x_min ? p.x_max : p.x_min + 1.0;
  f.y_min = p.y_min;
  f.y_max = p.y_max > p.y_min ? p.y_max : p.y_min + 1.0;

  svg << "<text class=\"t\" x=\"" << Px(f.left + f.width / 2) << "\" y=\"16\">"
      << HtmlEscape(p.title) << "</text>";
  const std::vector<double> xt = p.x_ticks.empty() ? NiceTicks(f.x_min, f.x_max, 6) : p.x_ticks;
  const std::vector<double> yt = p.y_ticks.empty() ? NiceTicks(f.y_min, f.y_max, 5) : p.y_ticks;
  for (const double y : yt) {
    if (y < f.y_min - 1e-9 || y > f.y_max + 1e-9) continue;
    svg << "<line class=\"g\" x1=\"" << Px(f.left) << "\" x2=\"" << Px(f.left + f.width)
        << "\" y1=\"" << Px(f.Y(y)) << "\" y2=\"" << Px(f.Y(y)) << "\"/>"
        << "<text class=\"yt\" x=\"" << Px(f.left - 5) << "\" y=\"" << Px(f.Y(y) + 4) << "\">"
        << FormatCompact(y) << "</text>";
  }
  for (const double x : xt) {
    if (x < f.x_min - 1e-9 || x > f.x_max + 1e-9) continue;
    svg << "<line class=\"a\" x1=\"" << Px(f.X(x)) << "\" x2=\"" << Px(f.X(x)) << "\" y1=\""
        << Px(f.top + f.height) << "\" y2=\"" << Px(f.top + f.height + 5) << "\"/>"
        << "<text class=\"xt\" x=\"" << Px(f.X(x)) << "\" y=\"" << Px(f.top + f.height + 17)
        << "\">" << HtmlEscape(FormatCompact(x) + p.x_tick_suffix) << "</text>";
  }
  svg << "<rect class=\"box\" x=\"" << Px(f.left) << "\" y=\"" << Px(f.top) << "\" width=\""
      << Px(f.width) << "\" height=\"" << Px(f.height) << "\"/>";
  svg << "<text class=\"xl\" x=\"" << Px(f.left + f.width / 2) << "\" y=\"" << (height - 6)
      << "\">" << HtmlEscape(p.x_label) << "</text>";
  const double yl_x = x0 + 13, yl_y = f.top + f.height / 2;
  svg << "<text class=\"yl\" transform=\"rotate(-90 " << Px(yl_x) << " " << Px(yl_y) << ")\" x=\""
      << Px(yl_x) << "\" y=\"" << Px(yl_y) << "\">" << HtmlEscape(p.y_label) << "</text>";

  for (const PlotSeries& s : p.series) {
    const std::string color = HtmlEscape(s.color);
    for (size_t i = 0; i < s.y_low.size() && i < s.y_high.size() && i < s.x.size(); ++i) {
      if (!std::isfinite(s.y_low[i]) || !std::isfinite(s.y_high[i])) continue;
      const double x = f.X(s.x[i]), lo = f.Y(s.y_low[i]), hi = f.Y(s.y_high[i]);
      svg << "<path stroke=\"" << color << "\" class=\"eb\" d=\"M" << Px(x) << "," << Px(lo) << "L"
          << Px(x) << "," << Px(hi) << "M" << Px(x - 4) << "," << Px(lo) << "L" << Px(x + 4) << ","
          << Px(lo) << "M" << Px(x - 4) << "," << Px(hi) << "L" << Px(x + 4) << "," << Px(hi)
          << "\"/>";
    }
    const std::string d = PathData(f, s);
    if (!d.empty()) {
      svg << "<path class=\"ln\" stroke=\"" << color << "\""
          << (s.dash.empty() ? "" : " stroke-dasharray=\"" + HtmlEscape(s.dash) + "\"") << " d=\""
          << d << "\"/>";
    }
    if (s.markers) {
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!std::isfinite(s.y[i])) continue;
        svg << "<circle r=\"4\" "
            << (s.hollow ? "fill=\"#fff\" stroke-width=\"1.5\" stroke=\"" : "fill=\"") << color
            << "\" cx=\"" << Px(f.X(s.x[i])) << "\" cy=\""
            << Px(f.Y(s.y[i])) << "\"/>";
      }
    }
  }
  if (legend) {
    double y = f.top + 8;
    const double lx = f.left + f.width + 10;
    for (const PlotSeries& s : p.series) {
      if (s.label.empty()) continue;
      svg << "<path class=\"ln\" stroke=\"" << HtmlEscape(s.color) << "\""
          << (s.dash.empty() ? "" : " stroke-dasharray=\"" + HtmlEscape(s.dash) + "\"") << " d=\"M"
          << Px(lx) << "," << Px(y) << "L" << Px(lx + 22) << "," << Px(y) << "\"/>";
      if (s.markers) {
        svg << "<circle r=\"3.5\" "
            << (s.hollow ? "fill=\"#fff\" stroke-width=\"1.5\" stroke=\"" : "fill=\"")
            << HtmlEscape(s.color) << "\" cx=\"" << Px(lx + 11) << "\" cy=\"" << Px(y) << "\"/>";
      }
      svg << "<text class=\"lg\" x=\"" << Px(lx + 27) << "\" y=\"" << Px(y + 4) << "\">"
          << HtmlEscape(s.label) << "</text>";
      y += 16;
    }
  }
}

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Base64Encode(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const uint32_t v = static_cast<unsigned char>(bytes[i]) << 16 |
                       (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += two ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

Result<std::string> ImageJpegDataUri(const std::string& path, int max_width_px, int jpeg_quality) {
  MF_ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  cv::Mat image;
  try {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data()),
                         cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) return Error{path + ": not a readable image"};
  const std::string prefix = "data:image/jpeg;base64,";
  if (image.cols <= max_width_px && IsJpeg(bytes)) return prefix + Base64Encode(bytes);
  if (image.cols > max_width_px) {
    const int height = std::max(1, static_cast<int>(std::lround(
                                       static_cast<double>(image.rows) * max_width_px / image.cols)));
    cv::Mat small;
    cv::resize(image, small, cv::Size(max_width_px, height), 0, 0, cv::INTER_AREA);
    image = small;
  }
  std::vector<uchar> jpeg;
  if (!cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality})) {
    return Error{path + ": cannot encode as JPEG"};
  }
  return prefix + Base64Encode(std::string(jpeg.begin(), jpeg.end()));
}

std::vector<double> NiceTicks(double lo, double hi, int count) {
  if (!(hi > lo) || count < 1) return {lo};
  const double raw = (hi - lo) / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

std::string SvgPlot(const std::vector<PlotPanel>& panels, int panel_width, int panel_height,
                    const std::string& aria_label) {
  std::ostringstream svg;
  const int width = panel_width * static_cast<int>(std::max<size_t>(1, panels.size()));
  svg << "<svg class=\"plot\" width=\"" << width << "\" height=\"" << panel_height
      << "\" viewBox=\"0 0 " << width << " " << panel_height << "\" role=\"img\" aria-label=\""
      << HtmlEscape(aria_label) << "\"><title>" << HtmlEscape(aria_label) << "</title>";
  for (size_t i = 0; i < panels.size(); ++i) {
    DrawPanel(panels[i], static_cast<double>(i * panel_width), panel_width, panel_height, svg);
  }
  svg << "</svg>";
  return svg.str();
}

}  // namespace monofrontier::report
