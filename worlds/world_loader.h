#pragma once

// Loads a world YAML file (format: worlds/README.md) into a validated World.

#include <map>
#include <string>

#include "core/status.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

// Physical limits of an indoor world (DESIGN §8.3), checked by the loader
// with the field's located message ("walls[0].thickness: must be in (0, 10],
// got 1000000"): coordinates (wall points, offsets, positions, poses) in
// [-500, 500] m; the world's extent (the bounding box of wall and floor
// points, desk centres and prop positions) at most 150 m per side, so that
// the oracle's grid at its default 5 cm cells and the plan image at 50
// pixels per metre fit their limits ("walls[1].points[0]: the world would
// span 300 x 4 m, more than the limit of 150 m per side"); wall and door
// thicknesses, desk tops and frame widths at most 10 m; heights, widths and
// lengths at most 100 m; prop scales at most 100.
constexpr double kMaxWorldCoordinate = 500.0;
constexpr double kMaxWorldExtentM = 150.0;
constexpr double kMaxThicknessM = 10.0;
constexpr double kMaxSizeM = 100.0;
constexpr double kMaxPropScale = 100.0;

struct WorldLoadOptions {
  // Parameter values replacing the file's defaults, by parameter name.
  // An unknown name is an error; a value outside [min, max] is an error.
  std::map<std::string, double> parameter_overrides;
};

// Every problem is reported as
//   "<path>:<line>:<column>: <field path>: <what is wrong and expected>"
// e.g. "worlds/door.yaml:12:5: doors[0].width: must be > 0, got -0.9".
Result<World> LoadWorld(const std::string& path, const WorldLoadOptions& options = {});
// Same, from text; `path` is used in messages and to resolve relative files.
Result<World> LoadWorldFromString(const std::string& yaml, const std::string& path,
                                  const WorldLoadOptions& options = {});

}  // namespace monofrontier::worlds
