// CI scenario tests (DESIGN §6.5): every run of scenarios/ci.yaml driven through
// the real renderer, oracle and detector (the shipped model), its per-cell
// FP and FN rates held to bounds set from measured results; and the proof
// that the bounds can fail: the same harness scoring labellers that say
// "frontier" always or at random falls outside them.
//
// Bounds: measured on this machine (Mesa 22.3.6 llvmpipe) with
//   monofrontier suite scenarios/ci.yaml --out out/ci
// and set to one more error than measured over the measured denominator:
// bound = (errors + 1) / tracks (pooled over the suite: two more). The
// margin absorbs a decision flipping on another machine. A cell whose bound
// is 1 (every track already wrong, or one track) checks nothing by itself;
// the pooled bound covers it. Re-measure and update when the detector or its
// model changes.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "harness/harness.h"
#include "scenarios/suite.h"
#include "tests/test_util.h"

namespace monofrontier::harness {
namespace {

using nlohmann::json;

struct CellBound {
  const char* run;
  int fp, neg;  // measured false positives of `neg` negative tracks
  int fn, pos;  // measured false negatives of `pos` positive tracks
  double MaxFp() const { return neg > 0 ? std::min(1.0, (fp + 1.0) / neg) : 1.0; }
  double MaxFn() const { return pos > 0 ? std::min(1.0, (fn + 1.0) / pos) : 1.0; }
};

// Measured 2026-12-17 with the shipped model (six named features, oracle
// labels version 2) at 15 frames/s (filtering decisions):
//   monofrontier suite scenarios/ci.yaml --out out/ci --methods crf,always_frontier,random_labels
// pooled FP 7/75, FN 19/26; always-frontier FP 75/75; random labels FP
// 40/75, FN 11/26.
const CellBound kBounds[] = {
    {"ci/corridor_a0_d2_s2000", 0, 8, 1, 1},
    {"ci/corridor_a30_d2_s2000", 0, 4, 1, 1},
    {"ci/door_a0_d2_s2000", 3, 25, 1, 2},
    {"ci/door_a30_d2_s2000", 2, 8, 4, 5},
    {"ci/desk_a0_d2_s2000", 0, 2, 5, 7},
    {"ci/desk_a30_d2_s2000", 1, 3, 7, 10},
    {"ci/door_closed_a15_d2_s2000", 1, 25, 0, 0},
};

void PrintTo(const CellBound& b, std::ostream* os) { *os << b.run; }

const CellBound* BoundOf(const std::string& run) {
  for (const CellBound& b : kBounds) {
    if (run == b.run) return &b;
  }
  return nullptr;
}

HarnessOptions CiOptions(const std::string& out, std::vector<std::string> methods) {
  HarnessOptions o;
  o.input = testing::SourcePath("scenarios/ci.yaml");
  o.out = out;
  o.methods = std::move(methods);
  o.overlays = 0;
  o.reports = false;
  o.progress = false;
  return o;
}

TEST(CiScenarioBounds, EveryCiRunHasABound) {
  auto runs = scenarios::LoadSuite(testing::SourcePath("scenarios/ci.yaml"));
  ASSERT_TRUE(runs.ok()) << runs.error().message;
  ASSERT_EQ(runs->size(), std::size(kBounds));
  for (const scenarios::SuiteRun& r : *runs) EXPECT_NE(BoundOf(r.name), nullptr) << r.name;
}

class CiScenario : public ::testing::TestWithParam<CellBound> {};

TEST_P(CiScenario, CrfStaysWithinItsMeasuredBounds) {
  const CellBound& bound = GetParam();
  testing::TempDir dir;
  HarnessOptions o = CiOptions(dir.File("out"), {"crf"});
  o.runs = {bound.run};
  std::ostringstream log;
  auto r = RunHarness(o, log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const json& cell = r->results["methods"][0]["cells"].at(0);
  const double fp = cell["fp_rate"].get<double>(), fn = cell["fn_rate"].get<double>();
  std::cout << bound.run << ": FP " << cell["fp"] << "/" << cell["tracks_neg"] << ", FN "
            << cell["fn"] << "/" << cell["tracks_pos"] << "\n";
  EXPECT_LE(fp, bound.MaxFp() + 1e-12) << "FP " << cell["fp"] << "/" << cell["tracks_neg"];
  EXPECT_LE(fn, bound.MaxFn() + 1e-12) << "FN " << cell["fn"] << "/" << cell["tracks_pos"];
  // Every ci scene but the closed door is approached towards a frontier:
  // some track must follow one. Every scene holds non-frontier edges.
  if (std::string(bound.run).find("door_closed") == std::string::npos) {
    EXPECT_GT(cell["tracks_pos"].get<int>(), 0);
  }
  EXPECT_GT(cell["tracks_neg"].get<int>(), 0);
}

std::string CellName(const ::testing::TestParamInfo<CellBound>& info) {
  std::string name = std::string(info.param.run).substr(3);  // drop "ci/"
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Ci, CiScenario, ::testing::ValuesIn(kBounds), CellName);

// Pooled over the whole ci suite, measured like the cells (see above).
constexpr int kTotalFp = 7, kTotalNeg = 75, kTotalFn = 19, kTotalPos = 26;
double MaxTotalFp() { return (kTotalFp + 2.0) / kTotalNeg; }
double MaxTotalFn() { return (kTotalFn + 2.0) / kTotalPos; }

// The whole suite: the crf's pooled rates within their bounds, and the
// bounds are a real check — labellers that know nothing break them, pooled
// and in every cell whose bound can be broken.
TEST(CiScenarioBounds, SuiteTotalsInsideAndChanceLabellersOutside) {
  testing::TempDir dir;
  std::ostringstream log;
  auto r = RunHarness(CiOptions(dir.File("out"), {"crf", "always_frontier", "random_labels"}),
                      log);
  ASSERT_TRUE(r.ok()) << r.error().message;
  for (const json& method : r->results["methods"]) {
    if (method["mode"] != "filtering") continue;
    const json& totals = method["totals"];
    const double fp = totals["fp_rate"].get<double>(), fn = totals["fn_rate"].get<double>();
    std::cout << method["name"] << ": FP " << totals["fp"] << "/" << totals["tracks_neg"] << ", FN "
              << totals["fn"] << "/" << totals["tracks_pos"] << "\n";
    const bool inside = fp <= MaxTotalFp() + 1e-12 && fn <= MaxTotalFn() + 1e-12;
    if (method["name"] == "crf") {
      EXPECT_TRUE(inside) << "crf pooled FP " << fp << " (bound " << MaxTotalFp() << "), FN "
                          << fn << " (bound " << MaxTotalFn() << ")";
      continue;
    }
    EXPECT_FALSE(inside) << method["name"] << " is inside the pooled bounds";
    int outside = 0, breakable = 0;
    for (const json& cell : method["cells"]) {
      const std::string prefix = "ci/" + cell["frontier_type"].get<std::string>() + "_a" +
                                 std::to_string(std::lround(cell["angle_deg"].get<double>())) +
                                 "_";
      const CellBound* bound = nullptr;
      for (const CellBound& b : kBounds) {
        if (std::string(b.run).rfind(prefix, 0) == 0) bound = &b;
      }
      ASSERT_NE(bound, nullptr) << prefix;
      const bool fp_out = cell["fp_rate"].get<double>() > bound->MaxFp() + 1e-12;
      const bool fn_out = cell["fn_rate"].get<double>() > bound->MaxFn() + 1e-12;
      outside += (fp_out || fn_out) ? 1 : 0;
      // Calling everything frontier can only break an FP bound below 1.
      const bool breakable_here = method["name"] == "always_frontier"
                                      ? bound->MaxFp() < 1.0
                                      : (bound->MaxFp() < 1.0 || bound->MaxFn() < 1.0);
      breakable += breakable_here ? 1 : 0;
      if (method["name"] == "always_frontier" && breakable_here) {
        EXPECT_TRUE(fp_out) << prefix << ": always-frontier inside the FP bound";
      }
    }
    std::cout << method["name"] << ": outside the bounds in " << outside << " of " << breakable
              << " breakable cells\n";
    if (method["name"] == "always_frontier") {
      EXPECT_GE(outside, breakable);
    } else {
      // Random labels are right half the time; measured: outside in 5 of 7.
      EXPECT_GE(outside, 2);
    }
  }
}

}  // namespace
}  // namespace monofrontier::harness
