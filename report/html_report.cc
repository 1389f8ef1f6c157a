// report.html (report.h: RenderReportHtml).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/files.h"
#include "report/format.h"
#include "report/html.h"
#include "report/paper_tables.h"
#include "report/report.h"
#include "report/results_file.h"

namespace monofrontier::report {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Series colours (matplotlib's tab10); the first is the one the screenshot
// test looks for.
const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

const char kStyle[] = R"(
body{font-family:"DejaVu Sans","Liberation Sans",Helvetica,Arial,sans-serif;color:#1d2330;
  margin:24px 32px;line-height:1.4;font-size:14px;background:#fff}
h1{font-size:24px;margin:0 0 8px}h2{font-size:19px;border-bottom:2px solid #d8dee8;
  padding-bottom:3px;margin-top:30px}h3{font-size:16px;margin:22px 0 6px}
h4{font-size:14px;margin:14px 0 6px}
table{border-collapse:collapse;margin:6px 0 10px}
th,td{border:1px solid #c9d1dd;padding:3px 8px}th{background:#e4e9f1;font-weight:600}
tbody tr:nth-child(even){background:#f3f6fa}
td.num{text-align:right;font-variant-numeric:tabular-nums}
td.good,span.good{color:#176b2c;background:#e3f4e8}td.bad,span.bad{color:#a8231b;background:#fbe7e5}
table.paper{color:#4a5363}table.paper th{background:#eef0f4}
p.cap{margin:8px 0 2px;font-weight:600;color:#4a5363}
div.pair{display:flex;flex-wrap:wrap;gap:0 36px;align-items:flex-start}
nav a{margin-right:14px}
ul.cells{margin:4px 0 8px;padding-left:20px;font-size:13px}
p.note,p.missing{color:#5b6475;font-size:13px}p.missing{color:#a8231b}
table.kv td:first-child{font-weight:600;background:#eef1f6}
figure{display:inline-block;margin:6px 12px 6px 0;vertical-align:top}
figcaption{font-size:12px;color:#4a5363;max-width:640px}
div.trackplots figure{width:470px}
details{border:1px solid #d8dee8;border-radius:4px;margin:6px 0;padding:4px 10px}
summary{cursor:pointer;font-weight:600}summary .cell{font-weight:400;color:#5b6475}
img{border:1px solid #d8dee8}
svg.plot{background:#fff}
svg .t{font-size:13px;font-weight:600;text-anchor:middle}
svg .xt{font-size:11px;text-anchor:middle}svg .yt{font-size:11px;text-anchor:end}
svg .xl,svg .yl{font-size:12px;text-anchor:middle}svg .lg{font-size:11px}
svg .g{stroke:#e3e7ee;stroke-width:1}svg .a{stroke:#333;stroke-width:1}
svg .box{fill:none;stroke:#333;stroke-width:1}
svg .ln{fill:none;stroke-width:2}svg .eb{fill:none;stroke-width:1.3}
)";

std::string RunAnchor(size_t index) { return "run-" + std::to_string(index + 1); }

std::string Td(const std::string& text, const std::string& css_class = "") {
  return (css_class.empty() ? "<td>" : "<td class=\"" + css_class + "\">") + HtmlEscape(text) +
         "</td>";
}

std::string RateClass(const Proportion& p, double target_percent) {
  if (p.total <= 0) return "num";
  return 100.0 * p.Rate() <= target_percent + 1e-9 ? "num good" : "num bad";
}

void HtmlRateTable(const DistanceTable& table, const RateGrid& grid, bool paper,
                   const ReportOptions& options, std::ostream& html) {
  html << "<table class=\"rates" << (paper ? " paper" : "")
       << "\"><thead><tr><th rowspan=\"2\">frontier type</th>";
  for (const double a : table.angles) html << "<th colspan=\"2\">" << HtmlEscape(FormatAngle(a)) << "</th>";
  html << "</tr><tr>";
  for (size_t i = 0; i < table.angles.size(); ++i) html << "<th>FP %</th><th>FN %</th>";
  html << "</tr></thead><tbody>";
  for (size_t row = 0; row < table.types.size(); ++row) {
    html << "<tr>" << Td(table.types[row]);
    for (size_t col = 0; col < table.angles.size(); ++col) {
      const ResultCell* cell = table.cells[row][col];
      if (paper || cell == nullptr) {
        html << Td(grid[row][col].first, "num") << Td(grid[row][col].second, "num");
      } else {
        html << Td(grid[row][col].first, RateClass(cell->stats.fp, options.target_fp_percent))
             << Td(grid[row][col].second, RateClass(cell->stats.fn, options.target_fn_percent));
      }
    }
    html << "</tr>";
  }
  html << "</tbody></table>";
}

void HtmlMethodTables(const MethodResults& method, const ReportOptions& options,
                      std::ostream& html) {
  html << "<h3>" << HtmlEscape(method.Label()) << "</h3>";
  const std::vector<DistanceTable> tables = TablesOf(method);
  if (tables.empty()) html << "<p class=\"note\">No cells.</p>";
  for (const DistanceTable& table : tables) {
    html << "<h4>" << HtmlEscape(method.Label() + ", " + FormatDistance(table.distance_m)) << "</h4>";
    // Ours and the paper's side by side: same rows and columns.
    html << "<div class=\"pair\"><div><p class=\"cap\">" << HtmlEscape(method.Label()) << "</p>";
    HtmlRateTable(table, OurRates(table), false, options, html);
    html << "</div>";
    if (const auto paper = PaperRates(table)) {
      html << "<div><p class=\"cap\">" << HtmlEscape(PaperCaption(table)) << "</p>";
      HtmlRateTable(table, *paper, true, options, html);
      html << "</div>";
    }
    html << "</div>";
    html << "<p class=\"note\">Denominators (tracks) and Wilson 95 % intervals:</p><ul class=\"cells\">";
    for (size_t row = 0; row < table.types.size(); ++row) {
      for (size_t col = 0; col < table.angles.size(); ++col) {
        const ResultCell* cell = table.cells[row][col];
        if (cell == nullptr) continue;
        html << "<li>" << HtmlEscape(cell->frontier_type + " " + FormatAngle(cell->angle_deg) + ": " +
                                     CellDetailsText(cell->stats))
             << "</li>";
      }
    }
    html << "</ul>";
  }
  html << "<p><b>Totals, " << HtmlEscape(method.Label()) << ":</b> "
       << HtmlEscape(method.totals ? CellDetailsText(*method.totals) : std::string(kDash)) << "</p>";
  if (!method.failures.empty()) {
    html << "<p><b>Runs " << HtmlEscape(method.Label()) << " failed on (not scored):</b></p><ul>";
    for (const auto& [run, reason] : method.failures) {
      html << "<li>" << HtmlEscape(run) << ": " << HtmlEscape(reason) << "</li>";
    }
    html << "</ul>";
  }
}

// FP % and FN % against the approach angle, one line per frontier type,
// Wilson intervals as error bars, the paper's figures dashed.
std::string RatePlot(const MethodResults& method, const DistanceTable& table) {
  std::vector<PlotPanel> panels(2);
  for (int which = 0; which < 2; ++which) {
    PlotPanel& p = panels[which];
    double y_top = 1.0;  // percent; FP and FN have their own scales (FP is often 10× smaller)
    p.title = which == 0 ? "FP % (non-frontier tracks called frontier)"
                         : "FN % (frontier tracks missed)";
    p.x_label = "approach angle";
    p.y_label = which == 0 ? "FP %" : "FN %";
    p.x_tick_suffix = "°";
    p.x_ticks = table.angles;
    const double span = table.angles.back() - table.angles.front();
    const double pad = span > 0 ? span * 0.08 : 5.0;
    p.x_min = table.angles.front() - pad;
    p.x_max = table.angles.back() + pad;
    for (size_t row = 0; row < table.types.size(); ++row) {
      const std::string color = kPalette[row % std::size(kPalette)];
      PlotSeries ours, paper;
      ours.label = table.types[row];
      ours.color = color;
      ours.markers = true;
      paper.label = table.types[row] + " (paper)";
      paper.color = color;
      paper.dash = "5,4";
      paper.markers = true;
      paper.hollow = true;
      for (size_t col = 0; col < table.angles.size(); ++col) {
        const double angle = table.angles[col];
        if (const ResultCell* cell = table.cells[row][col]) {
          const Proportion& pr = which == 0 ? cell->stats.fp : cell->stats.fn;
          const bool defined = pr.total > 0;
          ours.x.push_back(angle);
          ours.y.push_back(defined ? 100.0 * pr.Rate() : kNaN);
          ours.y_low.push_back(defined ? 100.0 * pr.ci_low : kNaN);
          ours.y_high.push_back(defined ? 100.0 * pr.ci_high : kNaN);
          if (defined) y_top = std::max(y_top, 100.0 * pr.ci_high);
        }
        if (const auto f = FindPaperFigure(table.types[row], angle, table.distance_m)) {
          paper.x.push_back(angle);
          paper.y.push_back(which == 0 ? f->fp_percent : f->fn_percent);
          y_top = std::max(y_top, paper.y.back());
        }
      }
      p.series.push_back(std::move(ours));
      if (!paper.x.empty()) p.series.push_back(std::move(paper));
    }
    p.y_ticks = NiceTicks(0.0, y_top * 1.05, 5);
    p.y_min = 0.0;
    p.y_max = std::max(p.y_ticks.back(), y_top * 1.05);
  }
  return SvgPlot(panels, 500, 270,
                 method.Label() + ", " + FormatDistance(table.distance_m) +
                     ": FP % and FN % against the approach angle");
}

std::string DecisionText(const std::optional<bool>& decision, bool truth) {
  if (!decision) return kDash;
  return std::string(*decision ? "frontier" : "non-frontier") + (*decision == truth ? " ✓" : " ✗");
}

std::string DecisionClass(const std::optional<bool>& decision, bool truth) {
  if (!decision) return "";
  return *decision == truth ? "good" : "bad";
}

// FP and FN of one run's tracks under one decision mode.
struct RunCounts {
  int64_t fp = 0, negatives = 0, fn = 0, positives = 0;
};

RunCounts CountTracks(const RunMethod& m, bool smoothing) {
  RunCounts c;
  for (const TrackRecord& t : m.tracks) {
    const std::optional<bool>& d = smoothing ? t.smoothing : t.filtering;
    if (t.truth) {
      ++c.positives;
      if (d && !*d) ++c.fn;
    } else {
      ++c.negatives;
      if (d && *d) ++c.fp;
    }
  }
  return c;
}

std::string CountCell(int64_t count, int64_t total) {
  return Td(std::to_string(count) + "/" + std::to_string(total),
            total == 0 ? "num" : (count == 0 ? "num good" : "num bad"));
}

std::string TrackPlot(const TrackRecord& t) {
  PlotPanel p;
  p.title = "track " + std::to_string(t.id);
  p.x_label = "frame";
  p.y_label = "P(frontier)";
  // Margins keep a truth step at 0 or 1 off the frame's border.
  p.y_min = -0.08;
  p.y_max = 1.08;
  p.y_ticks = {0.0, 0.5, 1.0};
  std::vector<double> x = t.frames;
  if (x.empty()) {
    const size_t n = std::max({t.p_filtered.size(), t.p_smoothed.size(), t.truth_at.size()});
    for (size_t i = 0; i < n; ++i) x.push_back(static_cast<double>(t.first_frame.value_or(0) + i));
  }
  p.x_min = x.empty() ? 0.0 : x.front();
  p.x_max = x.empty() ? 1.0 : std::max(x.back() + 1.0, p.x_min + 1.0);
  const auto line = [&x](const char* label, const char* color, const char* dash,
                         std::vector<double> y) {
    PlotSeries s;
    s.label = label;
    s.color = color;
    s.dash = dash;
    s.x = x;
    s.y = std::move(y);
    return s;
  };
  std::vector<double> truth;
  for (const int v : t.truth_at) truth.push_back(v < 0 ? kNaN : static_cast<double>(v));
  p.series.push_back(line("truth", "#3a3a3a", "", std::move(truth)));
  p.series.back().step = true;
  p.series.push_back(line("P filtered", "#1f77b4", "", t.p_filtered));
  p.series.push_back(line("P smoothed", "#ff7f0e", "5,3", t.p_smoothed));
  return SvgPlot({p}, 470, 170, "track " + std::to_string(t.id) + ": P(frontier) over frames");
}

std::string TrackCaption(const TrackRecord& t) {
  std::string text = "track " + std::to_string(t.id) + " · ";
  text += t.edge_id >= 0 ? "edge " + std::to_string(t.edge_id) +
                               (t.edge_kind.empty() ? "" : " (" + t.edge_kind + ")")
                         : "no edge (unmatched)";
  return HtmlEscape(text + " · truth " + (t.truth ? "frontier" : "non-frontier")) + " · filtering " +
         "<span class=\"" + DecisionClass(t.filtering, t.truth) + "\">" +
         HtmlEscape(DecisionText(t.filtering, t.truth)) + "</span> · smoothing <span class=\"" +
         DecisionClass(t.smoothing, t.truth) + "\">" + HtmlEscape(DecisionText(t.smoothing, t.truth)) +
         "</span>";
}

void Image(const fs::path& path, const std::string& caption, const ReportOptions& options,
           std::ostream& html) {
  const Result<std::string> uri =
      ImageJpegDataUri(path.string(), options.max_image_width_px, options.jpeg_quality);
  if (!uri.ok()) {
    html << "<p class=\"missing\">" << HtmlEscape(caption + ": " + uri.error().message) << "</p>";
    return;
  }
  html << "<figure><img alt=\"" << HtmlEscape(caption) << "\" src=\"" << *uri << "\"><figcaption>"
       << HtmlEscape(caption) << "</figcaption></figure>";
}

std::string CellText(const RunEntry& run) {
  return (run.frontier_type.empty() ? std::string(kDash) : run.frontier_type) + " · " +
         (run.angle_deg ? FormatAngle(*run.angle_deg) : std::string(kDash)) + " · " +
         (run.distance_m ? FormatDistance(*run.distance_m) : std::string(kDash));
}

void RunSection(size_t index, const RunEntry& entry, const RunFile& run, const fs::path& run_dir,
                bool images, const ReportOptions& options, std::ostream& html) {
  html << "<details id=\"" << RunAnchor(index) << "\"><summary>" << HtmlEscape(entry.name)
       << " <span class=\"cell\">" << HtmlEscape(CellText(entry));
  if (entry.seed) html << " · seed " << *entry.seed;
  if (run.frames) html << " · " << *run.frames << " frames";
  if (!run.world.empty()) html << " · world " << HtmlEscape(run.world);
  html << "</span></summary>";
  if (images) {
    html << "<div class=\"imgs\">";
    if (!run.topdown.empty()) Image(run_dir / run.topdown, "top-down (oracle, last frame)", options, html);
    if (!run.sparse_map_image.empty()) {
      Image(run_dir / run.sparse_map_image, "sparse map and its frontiers", options, html);
    }
    for (const OverlayRef& o : run.overlays) {
      Image(run_dir / o.file, "overlay, frame " + std::to_string(o.frame), options, html);
    }
    html << "</div>";
  }
  for (const RunMethod& m : run.methods) {
    if (!m.tracks.empty()) {
      html << "<h4>" << HtmlEscape(m.name) << ": " << m.tracks.size()
           << (m.tracks.size() == 1 ? " track" : " tracks")
           << "; lines matched " << FormatOptional(m.lines_matched) << "/"
           << FormatOptional(m.lines_visible) << "; floor IoU " << FormatOptional(m.floor_iou, 2)
           << "</h4><table class=\"tracks\"><thead><tr><th>track</th><th>frames</th><th>edge</th>"
              "<th>kind</th><th>truth</th><th>filtering</th><th>smoothing</th>"
              "<th>latency (frames)</th><th>latency (m)</th></tr></thead><tbody>";
      for (const TrackRecord& t : m.tracks) {
        html << "<tr>" << Td(std::to_string(t.id), "num")
             << Td(FormatOptional(t.first_frame) + "–" + FormatOptional(t.last_frame))
             << Td(t.edge_id >= 0 ? std::to_string(t.edge_id) : std::string(kDash), "num")
             << Td(t.edge_kind.empty() ? kDash : t.edge_kind)
             << Td(t.truth ? "frontier" : "non-frontier")
             << Td(DecisionText(t.filtering, t.truth), DecisionClass(t.filtering, t.truth))
             << Td(DecisionText(t.smoothing, t.truth), DecisionClass(t.smoothing, t.truth))
             << Td(FormatOptional(t.latency_frames, 0), "num")
             << Td(FormatOptional(t.latency_m, 2), "num") << "</tr>";
      }
      html << "</tbody></table><div class=\"trackplots\">";
      for (const TrackRecord& t : m.tracks) {
        html << "<figure>" << TrackPlot(t) << "<figcaption>" << TrackCaption(t)
             << "</figcaption></figure>";
      }
      html << "</div>";
    }
    if (!m.edges.empty() || m.frontier_cells) {
      html << "<h4>" << HtmlEscape(m.name) << ": frontier cells " << FormatOptional(m.frontier_cells)
           << ", into walls " << FormatOptional(m.frontier_cells_into_walls) << ", map points "
           << FormatOptional(m.map_points) << "</h4>";
    }
    if (!m.edges.empty()) {
      html << "<table class=\"edges\"><thead><tr><th>edge</th><th>kind</th><th>truth</th>"
              "<th>decision</th><th>last frame</th></tr></thead><tbody>";
      for (const EdgeRecord& e : m.edges) {
        html << "<tr>" << Td(std::to_string(e.edge_id), "num")
             << Td(e.edge_kind.empty() ? kDash : e.edge_kind)
             << Td(e.truth ? "frontier" : "non-frontier")
             << Td(DecisionText(e.decision, e.truth), DecisionClass(e.decision, e.truth))
             << Td(FormatOptional(e.last_frame), "num") << "</tr>";
      }
      html << "</tbody></table>";
    }
  }
  html << "</details>";
}

Result<RunFile> LoadRun(const fs::path& path, size_t index, const std::string& results_path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return Error{path.string() + ": no such file (listed as runs[" + std::to_string(index) +
                 "] in " + results_path + ")"};
  }
  return ReadRunFile(path.string());
}

// The runs list and, with include_run_pages, one <details> per run.
Status HtmlRuns(const ResultsFile& r, const fs::path& out, const ReportOptions& options,
                std::ostream& html) {
  html << "<section id=\"runs\"><h2>Runs</h2>";
  if (r.runs.empty()) {
    html << "<p>No runs: results.json lists no runs.</p></section>";
    return Status::Ok();
  }
  if (!options.include_run_pages) {
    html << "<p class=\"note\">Per-run pages are off (ReportOptions::include_run_pages).</p>";
  } else if (r.runs.size() > static_cast<size_t>(options.max_runs_with_images)) {
    html << "<p class=\"note\">Images are embedded for the first " << options.max_runs_with_images
         << " of " << r.runs.size()
         << " runs (ReportOptions::max_runs_with_images); the others show tables and plots only.</p>";
  }
  std::ostringstream sections;
  html << "<table class=\"runs\"><thead><tr><th>#</th><th>run</th><th>cell</th><th>frames</th>"
          "<th>FP (filtering)</th><th>FN (filtering)</th><th>FP (smoothing)</th>"
          "<th>FN (smoothing)</th></tr></thead><tbody>";
  const std::string results_path = (out / "results.json").string();
  for (size_t i = 0; i < r.runs.size(); ++i) {
    const RunEntry& entry = r.runs[i];
    html << "<tr>" << Td(std::to_string(i + 1), "num");
    if (!options.include_run_pages) {
      html << Td(entry.name) << Td(CellText(entry)) << Td(FormatOptional(entry.frames), "num")
           << "<td colspan=\"4\">" << kDash << "</td></tr>";
      continue;
    }
    const fs::path run_dir = out / entry.dir;
    MF_ASSIGN_OR_RETURN(RunFile run, LoadRun(run_dir / "run.json", i, results_path));
    html << "<td><a href=\"#" << RunAnchor(i) << "\">" << HtmlEscape(entry.name) << "</a></td>"
         << Td(CellText(entry))
         << Td(FormatOptional(run.frames ? run.frames : entry.frames), "num");
    const auto tracked = std::find_if(run.methods.begin(), run.methods.end(),
                                      [](const RunMethod& m) { return !m.tracks.empty(); });
    if (tracked == run.methods.end()) {
      html << "<td colspan=\"4\">no tracks</td>";
    } else {
      const RunCounts f = CountTracks(*tracked, false), s = CountTracks(*tracked, true);
      html << CountCell(f.fp, f.negatives) << CountCell(f.fn, f.positives)
           << CountCell(s.fp, s.negatives) << CountCell(s.fn, s.positives);
    }
    html << "</tr>";
    const bool images = i < static_cast<size_t>(options.max_runs_with_images);
    RunSection(i, entry, run, run_dir, images, options, sections);
  }
  html << "</tbody></table>" << sections.str() << "</section>";
  return Status::Ok();
}

}  // namespace

Result<std::string> RenderReportHtml(const nlohmann::json& results, const std::string& out_dir,
                                     const ReportOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  const fs::path out(out_dir);
  Result<ResultsFile> parsed = ParseResults(results);
  if (!parsed.ok()) return Error{(out / "results.json").string() + ": " + parsed.error().message};
  const ResultsFile& r = *parsed;

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>"
       << HtmlEscape(ResultsTitle(r)) << "</title><style>" << kStyle << "</style></head><body>\n";
  html << "<header><h1>" << HtmlEscape(ResultsTitle(r)) << "</h1><table class=\"kv\"><tbody>"
       << "<tr>" << Td("version") << Td(r.version.empty() ? kDash : r.version) << "</tr>"
       << "<tr>" << Td("model") << Td(r.model.empty() ? kDash : r.model) << "</tr>"
       << "<tr>" << Td("runs") << Td(std::to_string(r.runs.size())) << "</tr>";
  if (r.shard_index && r.shard_count) {
    html << "<tr>" << Td("shard")
         << Td(std::to_string(*r.shard_index) + " of " + std::to_string(*r.shard_count)) << "</tr>";
  }
  html << "<tr>" << Td("timing") << Td(TimingText(r.timing)) << "</tr></tbody></table>"
       << "<p class=\"note\">Per track (DESIGN §5): FP % = false positives / non-frontier tracks, "
          "FN % = false negatives / frontier tracks, decided at the track's last frame. Green: at "
          "or below the target (FP "
       << HtmlEscape(FormatCompact(options.target_fp_percent)) << " %, FN "
       << HtmlEscape(FormatCompact(options.target_fn_percent))
       << " %), red: above.</p><nav><a href=\"#tables\">Tables</a><a href=\"#plots\">Plots</a>"
          "<a href=\"#runs\">Runs</a></nav></header>\n";

  const bool any_cells = std::any_of(r.methods.begin(), r.methods.end(),
                                     [](const MethodResults& m) { return !m.cells.empty(); });
  html << "<section id=\"tables\"><h2>Tables</h2>";
  if (r.runs.empty()) html << "<p><b>No runs:</b> results.json lists no runs.</p>";
  if (!any_cells) html << "<p>No scored cells.</p>";
  for (const MethodResults& m : r.methods) {
    if (!m.cells.empty() || m.totals) HtmlMethodTables(m, options, html);
  }
  if (r.sparse_map) {
    const SparseMapFigures& s = *r.sparse_map;
    html << "<h3>Frontiers into walls</h3><p class=\"note\">Sparse-map baseline (the paper's §4): "
            "frontier cells of the sparse map that lie on a wall the map did not see.</p>"
         << "<table><thead><tr><th>frontier cells</th><th>into walls</th><th>into walls %</th>"
            "<th>true frontier edges</th><th>missed (unseen floor)</th><th>map points</th></tr>"
            "</thead><tbody><tr>"
         << Td(FormatOptional(s.frontier_cells), "num")
         << Td(FormatOptional(s.frontier_cells_into_walls), "num")
         << Td(s.into_walls_rate ? FormatFixed(100.0 * *s.into_walls_rate, 1) : std::string(kDash), "num")
         << Td(FormatOptional(s.true_frontier_edges), "num")
         << Td(FormatOptional(s.missed_unseen_floor), "num")
         << Td(FormatOptional(s.map_points), "num") << "</tr></tbody></table>";
  }
  html << "</section>\n<section id=\"plots\"><h2>Plots</h2>";
  if (!any_cells) html << "<p>No scored cells to plot.</p>";
  for (const MethodResults& m : r.methods) {
    for (const DistanceTable& table : TablesOf(m)) {
      html << "<figure>" << RatePlot(m, table) << "<figcaption>"
           << HtmlEscape(m.Label() + ", " + FormatDistance(table.distance_m) +
                         ": per-track FP % and FN % with Wilson 95 % intervals; dashed, open circles: the paper")
           << "</figcaption></figure>";
    }
  }
  html << "</section>\n";
  MF_RETURN_IF_ERROR(HtmlRuns(r, out, options, html));
  html << "\n</body></html>\n";
  return html.str();
}

}  // namespace monofrontier::report
