#pragma once

// Suites: a YAML file that expands a matrix of scenario variations into
// runs with stable names (format: scenarios/README.md "Suites").
//
//   name: paper
//   base: corridor_base.yaml            # optional: scenario all runs start from
//   override: {sensor: kinect_v1}       # optional: dotted path -> value, every run
//   matrix:                             # a map, or a list of maps (blocks)
//     frontier_type: {corridor: corridor_base.yaml, door: door_base.yaml}
//     angle_deg: [0, 10, 20, 30]        # -> trajectory.approach.angle_deg
//     distance: [2, 3]                  # -> trajectory.approach.distance
//     seeds: {count: 10, first: 1000}   # -> seed (or a list of seeds)
//     sensor: [ideal, kinect_v1]        # any scenario field by dotted path
//
// Expansion is the Cartesian product of the matrix keys in file order, the
// first key outermost (a list of blocks expands block after block). Every
// run is a complete scenario parsed from its base file with the overrides
// applied, then validated with Scenario::Check(); ResolveScenario() is left
// to the caller (it opens the world and is the expensive part).
//
// Run names: "<suite>/<label>_a<angle_deg>_d<distance>_s<seed>" followed by
// "_<last path component>-<value>" for every other matrix key in file order,
// e.g. "paper/corridor_a10_d2_s1003", "stress/door_a45_d2_s3001_speed-0.5".
// <label> is the frontier_type (or `scenario`) key of the cell, else the
// scenario's frontier_type; _a and _d are left out for waypoint
// trajectories. Characters other than [A-Za-z0-9._-] in values become '_'.
// Names are unique within a suite (an error otherwise) and depend only on
// the cell, so they are stable when other cells are added.

#include <map>
#include <string>
#include <vector>

#include "core/status.h"
#include "scenarios/scenario.h"

namespace monofrontier::scenarios {

struct SuiteRun {
  std::string name;    // unique run name; also scenario.name
  Scenario scenario;   // validated (Check() passed), not yet resolved
  // The matrix cell: key as written in the matrix ("frontier_type",
  // "angle_deg", "distance", "seed", "sensor", ...) -> value text.
  std::map<std::string, std::string> cell;
};

// Expands a suite file. Base scenario paths are relative to the suite file;
// paths given as override values (e.g. `world`) are relative to the run's
// base scenario file.
Result<std::vector<SuiteRun>> LoadSuite(const std::string& path);
Result<std::vector<SuiteRun>> LoadSuiteFromString(const std::string& yaml,
                                                  const std::string& path);

// A suite (a file with a top-level `matrix`) or a plain scenario, which
// gives one run named after the scenario with an empty cell.
Result<std::vector<SuiteRun>> LoadScenarioOrSuite(const std::string& path);

}  // namespace monofrontier::scenarios
