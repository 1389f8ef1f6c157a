#pragma once

// 2-D obstacle footprints of a world on the floor plan: what blocks a robot
// of a given height (DESIGN §4.1). Shared by the oracle's occupancy
// grid and the scenario collision check so both agree.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "worlds/world.h"

namespace monofrontier::worlds {

struct Footprint {
  std::vector<Eigen::Vector2d> polygon;  // simple polygon, metres, world plan
  std::string owner;                     // "walls[0]", "doors[1].leaf",
                                         // "desks[0]", "props[2]", ...
};

// Footprints of everything that occupies some height in (0, max_height]:
// wall segments (mitered quads, minus door openings; window openings stay
// blocked: windows are not passable), door leaves at their open angle, door
// and window casings, desk parts whose z-range reaches below max_height
// (legs and panels; a desk top above max_height does not block), props
// (their yawed bounding box) whose bottom is below max_height.
std::vector<Footprint> ObstacleFootprints(const World& world, double max_height);

// Distance in metres from `p` to the nearest footprint polygon: 0 inside one,
// +infinity without footprints (polygons of fewer than 3 vertices are
// skipped). It does not look at the floor polygon: the collision check of a
// robot of radius r at p (scenarios::FirstCollision) is worlds::PointInPolygon(p,
// floor polygon) and this distance >= r.
double DistanceToObstacles(const std::vector<Footprint>& footprints, const Eigen::Vector2d& p);

}  // namespace monofrontier::worlds
