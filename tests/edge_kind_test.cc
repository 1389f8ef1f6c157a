// Edge kinds (core/edge_kind.h): names only at the file boundary, and every
// name reads back to its kind.
#include "core/edge_kind.h"

#include <gtest/gtest.h>

namespace monofrontier {
namespace {

TEST(EdgeKind, EveryNameReadsBackToItsKind) {
  ASSERT_EQ(EdgeKindNames().size(), 8u);
  for (size_t k = 0; k < EdgeKindNames().size(); ++k) {
    const EdgeKind kind = static_cast<EdgeKind>(k);
    EXPECT_EQ(EdgeKindNames()[k], EdgeKindName(kind));
    EXPECT_EQ(ParseEdgeKind(EdgeKindName(kind)), kind);
  }
  EXPECT_STREQ(EdgeKindName(EdgeKind::kDoorLeafEdge), "door_leaf_edge");
  EXPECT_EQ(ParseEdgeKind("wall_end"), EdgeKind::kWallEnd);
  EXPECT_FALSE(ParseEdgeKind("wall_edn").has_value());
  EXPECT_FALSE(ParseEdgeKind("").has_value());
}

}  // namespace
}  // namespace monofrontier
