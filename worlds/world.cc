#include "worlds/world.h"

namespace monofrontier::worlds {

const char* ClassName(ClassId id) {
  switch (id) {
    case ClassId::kNone: return "none";
    case ClassId::kFloor: return "floor";
    case ClassId::kWall: return "wall";
    case ClassId::kDoor: return "door";
    case ClassId::kDoorFrame: return "door_frame";
    case ClassId::kDesk: return "desk";
    case ClassId::kWindow: return "window";
    case ClassId::kProp: return "prop";
    case ClassId::kCeiling: return "ceiling";
    case ClassId::kWindowFrame: return "window_frame";
  }
  return "unknown";
}

const Material& World::MaterialOrDefault(const std::string& name) const {
  static const Material kDefault{};
  const auto it = materials.find(name);
  return it == materials.end() ? kDefault : it->second;
}

Eigen::Vector2d SegmentStart(const Wall& wall, int segment) {
  return wall.points[segment];
}

Eigen::Vector2d SegmentEnd(const Wall& wall, int segment) {
  return wall.points[(segment + 1) % wall.points.size()];
}

double SegmentLength(const Wall& wall, int segment) {
  return (SegmentEnd(wall, segment) - SegmentStart(wall, segment)).norm();
}

Eigen::Vector2d SegmentLeftNormal(const Wall& wall, int segment) {
  const Eigen::Vector2d d =
      (SegmentEnd(wall, segment) - SegmentStart(wall, segment)).normalized();
  return {-d.y(), d.x()};
}

}  // namespace monofrontier::worlds
