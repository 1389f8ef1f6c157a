// table.md and the terminal tables (report.h: RenderTableMarkdown, PrintTables).
#include <algorithm>
#include <sstream>

#include "report/format.h"
#include "report/report.h"
#include "report/results_file.h"

namespace monofrontier::report {
namespace {

// A Markdown table cell: pipes would end the cell, newlines the row.
std::string MdCell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

void MdRateTable(const DistanceTable& table, const RateGrid& grid, std::ostream& md) {
  md << "| frontier type |";
  for (const double a : table.angles) md << " " << FormatAngle(a) << " FP % | " << FormatAngle(a) << " FN % |";
  md << "\n|:---|";
  for (size_t i = 0; i < table.angles.size(); ++i) md << "---:|---:|";
  md << "\n";
  for (size_t row = 0; row < table.types.size(); ++row) {
    md << "| " << MdCell(table.types[row]) << " |";
    for (const auto& [fp, fn] : grid[row]) md << " " << fp << " | " << fn << " |";
    md << "\n";
  }
}

void MdMethod(const MethodResults& method, std::ostream& md) {
  const std::string label = MdCell(method.Label());
  md << "## " << label << "\n\n";
  const std::vector<DistanceTable> tables = TablesOf(method);
  if (tables.empty()) md << "No cells.\n\n";
  for (const DistanceTable& table : tables) {
    md << "### " << label << ", " << FormatDistance(table.distance_m) << "\n\n";
    MdRateTable(table, OurRates(table), md);
    if (const auto paper = PaperRates(table)) {
      md << "\n**" << PaperCaption(table) << "**\n\n";
      MdRateTable(table, *paper, md);
    }
    md << "\nDenominators (tracks) and Wilson 95 % intervals:\n\n";
    for (size_t row = 0; row < table.types.size(); ++row) {
      for (size_t col = 0; col < table.angles.size(); ++col) {
        const ResultCell* cell = table.cells[row][col];
        if (cell == nullptr) continue;
        md << "- " << MdCell(cell->frontier_type) << " " << FormatAngle(cell->angle_deg) << ": "
           << CellDetailsText(cell->stats) << "\n";
      }
    }
    md << "\n";
  }
  md << "**Totals, " << label << ":** "
     << (method.totals ? CellDetailsText(*method.totals) : std::string(kDash)) << "\n\n";
  if (!method.failures.empty()) {
    md << "**Runs " << label << " failed on (not scored):**\n\n";
    for (const auto& [run, reason] : method.failures) {
      md << "- " << MdCell(run) << ": " << MdCell(reason) << "\n";
    }
    md << "\n";
  }
}

void MdSparseMap(const SparseMapFigures& s, std::ostream& md) {
  md << "## Frontiers into walls\n\n"
     << "Sparse-map baseline (the paper's §4): frontier cells of the sparse map that lie on a "
        "wall the map did not see.\n\n"
     << "| frontier cells | into walls | into walls % | true frontier edges | missed (unseen "
        "floor) | map points |\n"
     << "|---:|---:|---:|---:|---:|---:|\n"
     << "| " << FormatOptional(s.frontier_cells) << " | "
     << FormatOptional(s.frontier_cells_into_walls) << " | "
     << (s.into_walls_rate ? FormatFixed(100.0 * *s.into_walls_rate, 1) : std::string(kDash))
     << " | " << FormatOptional(s.true_frontier_edges) << " | "
     << FormatOptional(s.missed_unseen_floor) << " | " << FormatOptional(s.map_points) << " |\n\n";
}

bool HasCells(const ResultsFile& r) {
  return std::any_of(r.methods.begin(), r.methods.end(),
                     [](const MethodResults& m) { return !m.cells.empty(); });
}

std::string ShardText(const ResultsFile& r) {
  if (!r.shard_index || !r.shard_count) return "";
  return " (shard " + std::to_string(*r.shard_index) + " of " + std::to_string(*r.shard_count) + ")";
}

// Pads `s` to `width` terminal columns.
std::string Pad(const std::string& s, size_t width) {
  const size_t w = DisplayWidth(s);
  return w >= width ? s : s + std::string(width - w, ' ');
}

void PrintTable(const std::string& label, const DistanceTable& table, std::ostream& out) {
  const RateGrid ours = OurRates(table);
  const std::optional<RateGrid> paper = PaperRates(table);
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"type"});
  for (const double a : table.angles) rows[0].push_back(FormatAngle(a));
  for (size_t row = 0; row < table.types.size(); ++row) {
    std::vector<std::string> line = {table.types[row]};
    for (size_t col = 0; col < table.angles.size(); ++col) {
      std::string text = ours[row][col].first + "/" + ours[row][col].second;
      if (paper) text += " [" + (*paper)[row][col].first + "/" + (*paper)[row][col].second + "]";
      line.push_back(text);
    }
    rows.push_back(std::move(line));
  }
  std::vector<size_t> widths(rows[0].size(), 0);
  for (const auto& line : rows) {
    for (size_t i = 0; i < line.size(); ++i) widths[i] = std::max(widths[i], DisplayWidth(line[i]));
  }
  out << label << ", " << FormatDistance(table.distance_m) << ": FP/FN % per track"
      << (paper ? " [" + PaperCaption(table) + "]" : std::string()) << "\n";
  for (const auto& line : rows) {
    std::string text;
    for (size_t i = 0; i < line.size(); ++i) text += "  " + Pad(line[i], widths[i]);
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << text << "\n";
  }
}

// "FP 1.0 % (4/410, [0.4, 2.5] %)".
std::string TotalText(const std::string& label, const Proportion& p) {
  if (p.total <= 0) return label + " " + kDash + " (0/0)";
  return label + " " + PercentText(p) + " % (" + std::to_string(p.count) + "/" +
         std::to_string(p.total) + ", [" + FormatFixed(100.0 * p.ci_low, 1) + ", " +
         FormatFixed(100.0 * p.ci_high, 1) + "] %)";
}

}  // namespace

Result<std::string> RenderTableMarkdown(const nlohmann::json& results) {
  MF_ASSIGN_OR_RETURN(ResultsFile parsed, ParseResults(results));
  const ResultsFile& r = parsed;
  std::ostringstream md;
  md << "# " << MdCell(ResultsTitle(r)) << "\n\n"
     << "- version: " << (r.version.empty() ? kDash : MdCell(r.version)) << "\n"
     << "- model: " << (r.model.empty() ? kDash : MdCell(r.model)) << "\n"
     << "- runs: " << r.runs.size() << ShardText(r) << "\n"
     << "- timing: " << TimingText(r.timing) << "\n\n"
     << "Per track (DESIGN §5): FP % = false positives / non-frontier tracks, FN % = false "
        "negatives / frontier tracks, decided at the track's last frame.\n\n";
  if (r.runs.empty()) md << "**No runs:** results.json lists no runs.\n\n";
  if (!HasCells(r)) md << "No scored cells.\n\n";
  for (const MethodResults& method : r.methods) {
    if (!method.cells.empty() || method.totals) MdMethod(method, md);
  }
  if (r.sparse_map) MdSparseMap(*r.sparse_map, md);
  std::string text = md.str();
  while (text.size() >= 2 && text.substr(text.size() - 2) == "\n\n") text.pop_back();
  return text;
}

void PrintTables(const nlohmann::json& results, std::ostream& out) {
  Result<ResultsFile> parsed = ParseResults(results);
  if (!parsed.ok()) {
    out << "results.json: " << parsed.error().message << "\n";
    return;
  }
  const ResultsFile& r = *parsed;
  out << ResultsTitle(r) << " (version " << (r.version.empty() ? kDash : r.version) << ", model "
      << (r.model.empty() ? kDash : r.model) << ", " << r.runs.size()
      << (r.runs.size() == 1 ? " run" : " runs");
  if (r.shard_index && r.shard_count) out << ", shard " << *r.shard_index << " of " << *r.shard_count;
  out << ")\n"
      << "timing: " << TimingText(r.timing) << "\n";
  if (r.runs.empty() || !HasCells(r)) out << "no runs\n";
  for (const MethodResults& method : r.methods) {
    for (const DistanceTable& table : TablesOf(method)) {
      out << "\n";
      PrintTable(method.Label(), table, out);
    }
    if (method.totals) {
      out << "totals " << method.Label() << ": " << TotalText("FP", method.totals->fp) << ", "
          << TotalText("FN", method.totals->fn) << "\n";
    }
    if (!method.failures.empty()) {
      out << method.Label() << ": failed on " << method.failures.size() << " run"
          << (method.failures.size() > 1 ? "s" : "") << " (not scored; reasons in table.md)\n";
    }
  }
  if (r.sparse_map) {
    const SparseMapFigures& s = *r.sparse_map;
    out << "\nfrontiers into walls (sparse map): " << FormatOptional(s.frontier_cells_into_walls)
        << "/" << FormatOptional(s.frontier_cells) << " frontier cells ("
        << (s.into_walls_rate ? FormatFixed(100.0 * *s.into_walls_rate, 1) : std::string(kDash))
        << " %), " << FormatOptional(s.missed_unseen_floor) << " of "
        << FormatOptional(s.true_frontier_edges) << " true frontier edges missed\n";
  }
}

}  // namespace monofrontier::report
