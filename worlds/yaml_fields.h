#pragma once

// The world's side of the YAML field reader (core/yaml_fields.h): in world,
// scenario and suite files a number may be an expression over the world's
// parameters (worlds/expression.h). Everything else is core's reader, named
// here as worlds::yaml_fields for the loaders of worlds/ and scenarios/.

#include <map>
#include <string>
#include <utility>

#include "core/yaml_fields.h"
#include "worlds/expression.h"

namespace monofrontier::worlds::yaml_fields {

using namespace ::monofrontier::yaml_fields;  // NOLINT: this header re-exports core's reader

// A world, scenario or suite file: numbers may be expressions over
// `variables`, and the root map holds world keys.
struct Source : ::monofrontier::yaml_fields::Source {
  Source(std::string path = "", std::map<std::string, double> variables = {})  // NOLINT: implicit
      : ::monofrontier::yaml_fields::Source(std::move(path), std::move(variables),
                                            &EvaluateExpression, "world") {}
};

}  // namespace monofrontier::worlds::yaml_fields
