#pragma once

// The methods a harness run can score (`--methods`): one table, read by the
// CLI's help text, the harness (which checks `--methods` against it and
// builds each method: harness/method_runner.cc) and the scoring (which
// scores track methods per track and map methods per oracle edge).
//
// Adding a method: one row in Methods() (methods.cc) and its construction in
// harness/method_runner.cc (a test checks that every row is built).

#include <string>
#include <string_view>
#include <vector>

namespace monofrontier::scoring {

enum class MethodKind {
  kTrack,   // the CRF detector or an ablation of it: tracks labelled by the CRF
  kSanity,  // a sanity labeller of the scoring: the crf tracks with other labels
  kMap,     // a map method (the sparse-map baseline): decisions on the oracle's edges
};

struct MethodInfo {
  const char* name;
  MethodKind kind;
  const char* description;  // one line

  // Scored per track (kTrack and kSanity) rather than per oracle edge.
  bool tracks() const { return kind != MethodKind::kMap; }
};

// The shipped detector, the default of `--methods`.
constexpr const char* kShippedMethod = "crf";

// Every method, in the order of the help text.
const std::vector<MethodInfo>& Methods();
// nullptr when `name` is not a method.
const MethodInfo* FindMethod(std::string_view name);
// A kMap method of the table (scored on the oracle's edges); false for
// names not in it.
bool IsMapMethod(std::string_view name);
// "crf, crf_deepflow, ..." in table order.
std::string MethodNameList();

}  // namespace monofrontier::scoring
