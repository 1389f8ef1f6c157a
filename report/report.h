#pragma once

// Reports from a harness output directory OUT (contract: the harness output
// format of harness/README.md):
//   reads   OUT/results.json, OUT/<runs[i].dir>/run.json and the images it names
//   writes  OUT/table.md     the paper's tables (per method and distance: FP % and
//                            FN % per frontier type × approach angle, the paper's
//                            Tables 1 and 2 beside ours, denominators, Wilson 95 %
//                            intervals, latency, line recall, floor IoU, totals)
//           OUT/report.html  one self-contained page (inline CSS and SVG, images as
//                            data: URIs, no network): the same tables, FP/FN plots
//                            against the approach angle, one section per run
// Both files are written atomically. Absent or null optional fields show "–".

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace monofrontier::report {

struct ReportOptions {
  // Runs whose top-down, sparse-map and overlay images are embedded in
  // report.html, counted from the first run of results.json; later runs keep
  // their tables and plots but no images (the page says so). Default 400, >= 0.
  int max_runs_with_images = 400;
  // Whether report.html has the per-run sections (which read every run.json).
  // Default true.
  bool include_run_pages = true;
  // Embedded images wider than this are downscaled to it, pixels. Default 600, > 0.
  int max_image_width_px = 600;
  // JPEG quality of re-encoded images, 1..100. Default 85.
  int jpeg_quality = 85;
  // Per-track FP and FN targets (DESIGN §7), percent: the HTML tables colour a
  // rate green at or below its target, red above. Defaults 0.5 and 1.0, >= 0.
  double target_fp_percent = 0.5;
  double target_fn_percent = 1.0;

  // The first violated bound, e.g.
  // "ReportOptions.max_runs_with_images: must be >= 0, got -1".
  Status Check() const;
};

// Reads OUT/results.json (and, with include_run_pages, every listed run's
// run.json) and writes OUT/table.md and OUT/report.html. Prints one line per
// file written to `log`. Errors name the file and the field:
//   "out/results.json: no such file (run `monofrontier suite` first)"
//   "out/results.json: methods[0].cells[2].fp: expected a number"
//   "out/runs/paper/x/run.json: no such file (listed as runs[0] in out/results.json)"
Status WriteReports(const std::string& out_dir, const ReportOptions& options, std::ostream& log);

// The content of table.md for a parsed results.json. Errors name the field
// (without a file name), e.g. "methods[0].cells[2].fp: expected a number".
Result<std::string> RenderTableMarkdown(const nlohmann::json& results);

// The content of report.html. Run files and images are read relative to
// `out_dir` (OUT); errors as WriteReports'. A missing or unreadable image is
// noted in the page, not an error.
Result<std::string> RenderReportHtml(const nlohmann::json& results, const std::string& out_dir,
                                     const ReportOptions& options);

// The tables of table.md as compact aligned plain text for a terminal: per
// method and distance a row per frontier type with "FP/FN" percentages per
// angle and the paper's figures in brackets, then the method's totals. A
// results.json that does not parse prints its error instead.
void PrintTables(const nlohmann::json& results, std::ostream& out);

}  // namespace monofrontier::report
