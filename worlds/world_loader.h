#pragma once

// Loads a world YAML file (format: worlds/README.md) into a validated World.

#include <map>
#include <string>

#include "core/status.h"
#include "worlds/world.h"

namespace monofrontier::worlds {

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
