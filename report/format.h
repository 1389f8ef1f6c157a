#pragma once

// Text formatting and table layout shared by the Markdown, plain-text and
// HTML renderers, so the three show the same numbers in the same words.

#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "report/results_file.h"

namespace monofrontier::report {

// Shown for a value that is absent, null or undefined (0 of 0).
inline constexpr const char* kDash = "–";

// `value` with `decimals` decimals ("%.*f").
std::string FormatFixed(double value, int decimals);
// FormatFixed, or kDash for nullopt.
std::string FormatOptional(const std::optional<double>& value, int decimals);
std::string FormatOptional(const std::optional<int64_t>& value);
// Shortest of up to 3 decimals without trailing zeros: 2 -> "2", 2.5 -> "2.5".
std::string FormatCompact(double value);
// "10°".
std::string FormatAngle(double angle_deg);
// "2 m".
std::string FormatDistance(double distance_m);

// 100·count/total with one decimal, kDash when total is 0.
std::string PercentText(const Proportion& p);
// "FP 1/140 [0.1, 3.9] %", or "FP 0/0 –" when total is 0.
std::string ProportionText(const std::string& label, const Proportion& p);
// "0.6 %" of a per-frame proportion with its counts: "30/5000 (0.6 %)".
std::string FrameRateText(const std::optional<Proportion>& p);
// Everything of a cell after its name: "FP 1/140 [0.1, 3.9] %, FN 2/12
// [4.7, 44.8] %; 10 runs; latency median 14.0 frames, 0.42 m; line recall
// 75.0 % (600/800); floor IoU 0.81; per frame FP 30/5000 (0.6 %), FN
// 200/900 (22.2 %)", and for sparse-map cells "; frontier cells into walls
// 40/100 (40.0 %)".
std::string CellDetailsText(const CellStats& s);

// One of the paper-layout tables: a method's cells at one distance.
struct DistanceTable {
  double distance_m = 0.0;
  std::vector<std::string> types;  // rows, in order of first appearance in the cells
  std::vector<double> angles;      // columns, ascending
  // cells[row][column]; nullptr where the suite has no such cell.
  std::vector<std::vector<const ResultCell*>> cells;
};

// The method's tables, one per distance present, ascending. Angles and
// distances equal within 1e-6 share a column / table.
std::vector<DistanceTable> TablesOf(const MethodResults& method);

// The FP % and FN % texts of a table, [row][column] = {fp, fn}; kDash where
// the suite has no cell.
using RateGrid = std::vector<std::vector<std::pair<std::string, std::string>>>;
RateGrid OurRates(const DistanceTable& table);
// The paper's figures laid out on `table`'s rows and columns (kDash where the
// paper has none), or nullopt when the paper has no figure for any of them.
std::optional<RateGrid> PaperRates(const DistanceTable& table);
// "Paper (Table 1, 2 m)" for a table with paper figures.
std::string PaperCaption(const DistanceTable& table);

// "MonoFrontier results: paper" (or without the suite when it is empty).
std::string ResultsTitle(const ResultsFile& r);
// "19200 frames; ms per frame: render 4.10, oracle 0.10, detect 5.20, baseline
// 0.00; wall 150.2 s" (kDash for each absent figure).
std::string TimingText(const std::optional<ResultsTiming>& t);

// A string's width in a terminal: its UTF-8 code points.
size_t DisplayWidth(const std::string& s);

}  // namespace monofrontier::report
