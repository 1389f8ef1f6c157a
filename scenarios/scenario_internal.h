#pragma once

// What the scenario sources share; not part of the public API
// (scenario.h). The scenario code is split by concern:
//   scenario.cc          names, positions, loading, seeds
//   scenario_parse.cc    YAML -> Scenario (ParseScenario)
//   scenario_check.cc    Scenario::Check
//   scenario_resolve.cc  target and approach selection (ResolveScenario)
//   scenario_yaml.cc     ResolvedScenarioYaml

#include <string>

#include <yaml-cpp/yaml.h>

#include "core/status.h"
#include "scenarios/scenario.h"
#include "worlds/yaml_fields.h"

namespace monofrontier::scenarios::internal {

using worlds::yaml_fields::Bound;
using worlds::yaml_fields::FormatNumber;
using worlds::yaml_fields::MakeError;
using worlds::yaml_fields::MapFields;
using worlds::yaml_fields::Position;
using worlds::yaml_fields::QuoteText;
using worlds::yaml_fields::Source;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

inline std::string Deg(double radians) { return FormatNumber(radians / kDeg); }

inline std::string Indexed(const std::string& list, size_t i) {
  return list + "[" + std::to_string(i) + "]";
}

// The scenario in `root` (read from `path`), not yet checked.
Result<Scenario> ParseScenario(const YAML::Node& root, const std::string& path);

}  // namespace monofrontier::scenarios::internal
