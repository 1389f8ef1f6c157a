#include "core/edge_kind.h"

namespace monofrontier {

const char* EdgeKindName(EdgeKind kind) {
  switch (kind) {
    case EdgeKind::kConvexCorner: return "convex_corner";
    case EdgeKind::kConcaveCorner: return "concave_corner";
    case EdgeKind::kWallEnd: return "wall_end";
    case EdgeKind::kDoorJamb: return "door_jamb";
    case EdgeKind::kDoorLeafEdge: return "door_leaf_edge";
    case EdgeKind::kWindowFrame: return "window_frame";
    case EdgeKind::kDeskEdge: return "desk_edge";
    case EdgeKind::kPropEdge: return "prop_edge";
  }
  return "convex_corner";
}

const std::vector<std::string>& EdgeKindNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (int k = 0; k <= static_cast<int>(EdgeKind::kPropEdge); ++k) {
      names.push_back(EdgeKindName(static_cast<EdgeKind>(k)));
    }
    return names;
  }();
  return kNames;
}

std::optional<EdgeKind> ParseEdgeKind(std::string_view name) {
  const std::vector<std::string>& names = EdgeKindNames();
  for (size_t k = 0; k < names.size(); ++k) {
    if (name == names[k]) return static_cast<EdgeKind>(k);
  }
  return std::nullopt;
}

}  // namespace monofrontier
