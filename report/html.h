#pragma once

// HTML building blocks of report.html: escaping, base64 data URIs, SVG plots.

#include <string>
#include <vector>

#include "core/status.h"

namespace monofrontier::report {

// `text` with & < > " ' replaced by entities: safe in element content and in
// quoted attribute values.
std::string HtmlEscape(const std::string& text);

// RFC 4648 base64 with padding.
std::string Base64Encode(const std::string& bytes);

// The image at `path` as "data:image/jpeg;base64,...": decoded with OpenCV,
// downscaled (area interpolation) to `max_width_px` when wider, and
// re-encoded as JPEG at `jpeg_quality`; a JPEG that needs no downscaling is
// embedded byte for byte. Errors name the path.
Result<std::string> ImageJpegDataUri(const std::string& path, int max_width_px, int jpeg_quality);

// One data series of a plot. NaN in `y` breaks the line (a gap).
struct PlotSeries {
  std::string label;   // legend text; "" keeps it out of the legend
  std::string color;   // CSS colour, e.g. "#1f77b4"
  std::string dash;    // SVG stroke-dasharray, "" for solid
  bool markers = false;  // a circle at every point, filled
  bool hollow = false;   // with markers: white circles with a coloured outline
  bool step = false;     // a step line: each y holds until the next x
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> y_low;   // error bars: empty, or as long as y
  std::vector<double> y_high;  // as long as y_low
};

// One panel: axes with ticks and labels, a title, a legend.
struct PlotPanel {
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_min = 0.0, x_max = 1.0;  // data range shown; widened when empty
  double y_min = 0.0, y_max = 1.0;
  std::vector<double> x_ticks;  // empty: ~6 "nice" ticks
  std::vector<double> y_ticks;  // empty: ~5 "nice" ticks
  std::string x_tick_suffix;    // appended to x tick labels, e.g. "°"
  std::vector<PlotSeries> series;
};

// Panels side by side in one <svg> (no xmlns: inline in HTML), each
// `panel_width` × `panel_height` pixels, with `aria_label` as its <title>.
std::string SvgPlot(const std::vector<PlotPanel>& panels, int panel_width, int panel_height,
                    const std::string& aria_label);

// Ticks at 1, 2 or 5 × 10^k covering [lo, hi], about `count` of them.
std::vector<double> NiceTicks(double lo, double hi, int count);

}  // namespace monofrontier::report
