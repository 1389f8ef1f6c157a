#pragma once

// The per-track error rates printed in the paper (Upadhyay, Kumar, Krishna,
// ICVGIP 2014): Table 1 (approach from 2 m) and Table 2 (from 3 m), rows
// Corridor / Door / Desk edges, columns 0°, 10°, 20°, 30°. Values are the
// printed percentages, one decimal, exactly as in the paper.

#include <optional>
#include <string>
#include <vector>

namespace monofrontier::report {

struct PaperFigure {
  std::string frontier_type;  // "corridor", "door" or "desk" (our suite's names)
  double angle_deg = 0.0;     // approach angle, degrees
  double distance_m = 0.0;    // initial camera-to-edge distance, metres
  double fp_percent = 0.0;    // FP %, as printed
  double fn_percent = 0.0;    // FN %, as printed
};

// All 24 figures of Tables 1 and 2.
const std::vector<PaperFigure>& PaperFigures();

// The paper's table number for a distance: 1 for 2 m, 2 for 3 m, nullopt
// otherwise (distances within 1e-6 m).
std::optional<int> PaperTableNumber(double distance_m);

// The paper's figure for a cell, nullopt when the paper has none. Angles and
// distances match within 1e-6.
std::optional<PaperFigure> FindPaperFigure(const std::string& frontier_type, double angle_deg,
                                           double distance_m);

}  // namespace monofrontier::report
