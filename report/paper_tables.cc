#include "report/paper_tables.h"

#include <cmath>

namespace monofrontier::report {
namespace {

bool Near(double a, double b) { return std::abs(a - b) < 1e-6; }

}  // namespace

const std::vector<PaperFigure>& PaperFigures() {
  static const std::vector<PaperFigure> kFigures = {
      // Table 1: Analysis with respect to Angle of Approach at 2m.
      {"corridor", 0, 2, 0.8, 5.0},  {"corridor", 10, 2, 0.8, 0.2},
      {"corridor", 20, 2, 0.6, 0.0}, {"corridor", 30, 2, 0.8, 0.0},
      {"door", 0, 2, 0.4, 5.2},      {"door", 10, 2, 0.6, 0.6},
      {"door", 20, 2, 0.4, 0.2},     {"door", 30, 2, 0.4, 0.2},
      {"desk", 0, 2, 0.8, 4.8},      {"desk", 10, 2, 0.6, 0.8},
      {"desk", 20, 2, 0.6, 0.4},     {"desk", 30, 2, 0.6, 0.2},
      // Table 2: Analysis with respect to Angle of Approach at 3m.
      {"corridor", 0, 3, 1.2, 6.3},  {"corridor", 10, 3, 0.9, 0.4},
      {"corridor", 20, 3, 0.4, 0.2}, {"corridor", 30, 3, 0.6, 0.0},
      {"door", 0, 3, 1.5, 6.0},      {"door", 10, 3, 0.3, 0.3},
      {"door", 20, 3, 0.2, 0.4},     {"door", 30, 3, 0.4, 0.1},
      {"desk", 0, 3, 1.2, 5.8},      {"desk", 10, 3, 0.7, 0.6},
      {"desk", 20, 3, 0.8, 0.4},     {"desk", 30, 3, 0.3, 0.4},
  };
  return kFigures;
}

std::optional<int> PaperTableNumber(double distance_m) {
  if (Near(distance_m, 2.0)) return 1;
  if (Near(distance_m, 3.0)) return 2;
  return std::nullopt;
}

std::optional<PaperFigure> FindPaperFigure(const std::string& frontier_type, double angle_deg,
                                           double distance_m) {
  for (const PaperFigure& f : PaperFigures()) {
    if (f.frontier_type == frontier_type && Near(f.angle_deg, angle_deg) &&
        Near(f.distance_m, distance_m)) {
      return f;
    }
  }
  return std::nullopt;
}

}  // namespace monofrontier::report
