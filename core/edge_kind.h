#pragma once

// The kinds of candidate vertical edges (worlds::CandidateVerticalEdges,
// DESIGN §4 step 4), shared by the worlds, the oracle, the dataset layer and
// the scoring. Names ("convex_corner", ...) appear only where edges cross a
// file boundary: edges.jsonl, run.json, scenario YAML, reports.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace monofrontier {

enum class EdgeKind {
  kConvexCorner,   // wall joint, convex side
  kConcaveCorner,  // wall joint, concave side
  kWallEnd,        // open end of a wall
  kDoorJamb,       // door casing at the clear opening
  kDoorLeafEdge,   // free end of an open door leaf
  kWindowFrame,    // window casing at the clear opening
  kDeskEdge,       // desk leg or side panel corner
  kPropEdge,       // corner of a prop's bounding box
};

// "convex_corner", "concave_corner", "wall_end", "door_jamb",
// "door_leaf_edge", "window_frame", "desk_edge", "prop_edge".
const char* EdgeKindName(EdgeKind kind);
// The kind named `name`; nullopt for any other text.
std::optional<EdgeKind> ParseEdgeKind(std::string_view name);
// Every name, in enum order.
const std::vector<std::string>& EdgeKindNames();

}  // namespace monofrontier
