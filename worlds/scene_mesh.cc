#include "worlds/scene_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "worlds/plan_geometry.h"
#include "worlds/polygon.h"
#include "worlds/props.h"

// Geometry conventions (the shared plan geometry is in plan_geometry.h):
//  - Walls: mitered outline (ComputeWallOutline), both faces cut into a grid
//    at every opening edge (s) and every opening height of the wall (z), so
//    that a wall is a closed surface except its bottom, without T-junctions.
//    Reveal faces (jambs, head soffit, sill) only where an opening has no
//    casing: a casing's inner faces coincide with them and would z-fight.
//  - Casings (DoorFrameBoxes, WindowFrameBoxes) are boxes overlapping the
//    wall, kCasingProtrusion out of each face; the clear opening keeps its
//    width. Door leaves: DoorLeafBox, hinge axis on the swing-side face.
//  - Window backdrops: see Builder::Window.
//  - Box bottoms resting on the floor are left out (never visible).

namespace monofrontier::worlds {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kEps = 1e-9;

void PushVertex(MeshBatch* batch, const Vector3d& p, const Vector3d& n, const Vector2d& uv) {
  MeshVertex v;
  for (int k = 0; k < 3; ++k) {
    v.position[k] = static_cast<float>(p[k]);
    v.normal[k] = static_cast<float>(n[k]);
  }
  v.uv[0] = static_cast<float>(uv.x());
  v.uv[1] = static_cast<float>(uv.y());
  batch->vertices.push_back(v);
}

// A planar quad a-b-c-d (in order around it) facing `normal`; the winding is
// fixed here so callers only choose the normal.
void AddQuad(MeshBatch* batch, const Vector3d& a, const Vector3d& b, const Vector3d& c,
             const Vector3d& d, const Vector3d& normal, const Vector2d& ua, const Vector2d& ub,
             const Vector2d& uc, const Vector2d& ud) {
  const Vector3d area = (c - a).cross(d - b);
  if (area.norm() < kEps) return;
  const uint32_t base = static_cast<uint32_t>(batch->vertices.size());
  PushVertex(batch, a, normal, ua);
  PushVertex(batch, b, normal, ub);
  PushVertex(batch, c, normal, uc);
  PushVertex(batch, d, normal, ud);
  if (area.dot(normal) > 0) {
    batch->indices.insert(batch->indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  } else {
    batch->indices.insert(batch->indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
  }
}

// A horizontal polygon at height z facing up (+z) or down (-z); uv from
// `uv_of` (plan point -> uv).
template <typename UvOf>
void AddHorizontalPolygon(MeshBatch* batch, const std::vector<Vector2d>& polygon, double z,
                          bool up, UvOf uv_of) {
  const auto triangles = TriangulatePolygon(polygon);
  if (triangles.empty()) return;
  const uint32_t base = static_cast<uint32_t>(batch->vertices.size());
  const Vector3d normal(0, 0, up ? 1 : -1);
  for (const Vector2d& p : polygon) PushVertex(batch, Vector3d(p.x(), p.y(), z), normal, uv_of(p));
  for (const auto& t : triangles) {
    // TriangulatePolygon gives counter-clockwise seen from +z.
    batch->indices.push_back(base + t[0]);
    batch->indices.push_back(base + (up ? t[1] : t[2]));
    batch->indices.push_back(base + (up ? t[2] : t[1]));
  }
}

// All six faces of a box (the bottom is left out when it rests on the
// floor). uv: metres along each face.
void AddBox(MeshBatch* batch, const PlanBox& box) {
  if (box.x1 - box.x0 < kEps || box.y1 - box.y0 < kEps || box.z1 - box.z0 < kEps) return;
  const Vector2d xa = box.x_axis, ya = box.YAxis();
  const auto P = [&](double x, double y, double z) {
    const Vector2d p = box.Point(x, y);
    return Vector3d(p.x(), p.y(), z);
  };
  const Vector3d nx(xa.x(), xa.y(), 0), ny(ya.x(), ya.y(), 0);
  const double x0 = box.x0, x1 = box.x1, y0 = box.y0, y1 = box.y1, z0 = box.z0, z1 = box.z1;
  // Faces at y = y0 and y = y1: u along x.
  AddQuad(batch, P(x0, y0, z0), P(x1, y0, z0), P(x1, y0, z1), P(x0, y0, z1), -ny, {x0, z0},
          {x1, z0}, {x1, z1}, {x0, z1});
  AddQuad(batch, P(x0, y1, z0), P(x1, y1, z0), P(x1, y1, z1), P(x0, y1, z1), ny, {x0, z0},
          {x1, z0}, {x1, z1}, {x0, z1});
  // Faces at x = x0 and x = x1: u along y.
  AddQuad(batch, P(x0, y0, z0), P(x0, y1, z0), P(x0, y1, z1), P(x0, y0, z1), -nx, {y0, z0},
          {y1, z0}, {y1, z1}, {y0, z1});
  AddQuad(batch, P(x1, y0, z0), P(x1, y1, z0), P(x1, y1, z1), P(x1, y0, z1), nx, {y0, z0},
          {y1, z0}, {y1, z1}, {y0, z1});
  AddQuad(batch, P(x0, y0, z1), P(x1, y0, z1), P(x1, y1, z1), P(x0, y1, z1), {0, 0, 1}, {x0, y0},
          {x1, y0}, {x1, y1}, {x0, y1});
  if (z0 > kEps) {
    AddQuad(batch, P(x0, y0, z0), P(x1, y0, z0), P(x1, y1, z0), P(x0, y1, z0), {0, 0, -1},
            {x0, y0}, {x1, y0}, {x1, y1}, {x0, y1});
  }
}

class Builder {
 public:
  explicit Builder(const World& world) : world_(world) {}

  uint16_t NewInstance(ClassId class_id, const std::string& name) {
    InstanceInfo info;
    info.id = static_cast<uint16_t>(mesh_.instances.size() + 1);
    info.class_id = class_id;
    info.name = name;
    mesh_.instances.push_back(info);
    return info.id;
  }

  MeshBatch* NewBatch(const std::string& material, ClassId class_id, uint16_t instance) {
    MeshBatch batch;
    batch.material = material;
    batch.class_id = class_id;
    batch.instance_id = instance;
    mesh_.batches.push_back(std::move(batch));
    return &mesh_.batches.back();
  }

  void Floor() {
    const auto& polygon = world_.floor.polygon;
    if (polygon.size() < 3) return;
    MeshBatch* batch = NewBatch(world_.floor.material, ClassId::kFloor,
                                NewInstance(ClassId::kFloor, "floor"));
    AddHorizontalPolygon(batch, polygon, 0.0, true, [](const Vector2d& p) { return p; });
  }

  void Ceiling() {
    const auto& polygon = world_.floor.polygon;
    if (!world_.ceiling.enabled || polygon.size() < 3) return;
    MeshBatch* batch = NewBatch(world_.ceiling.material, ClassId::kCeiling,
                                NewInstance(ClassId::kCeiling, "ceiling"));
    AddHorizontalPolygon(batch, polygon, world_.ceiling.height, false,
                         [](const Vector2d& p) { return p; });
  }

  void Wall(int index) {
    const worlds::Wall& wall = world_.walls[index];
    if (wall.points.size() < 2) return;
    wall_instances_.resize(world_.walls.size(), 0);
    wall_instances_[index] = NewInstance(ClassId::kWall, "walls[" + std::to_string(index) + "]");
    MeshBatch* batch = NewBatch(wall.material, ClassId::kWall, wall_instances_[index]);
    const WallOutline outline = ComputeWallOutline(wall);
    const double h = 0.5 * wall.thickness;
    const double H = wall.height;
    double along = 0.0;  // metres of centreline before this segment (u offset)
    std::vector<double> z_cuts = {0.0, H};
    for (int s = 0; s < wall.NumSegments(); ++s) {
      for (const WallOpening& o : SegmentOpenings(world_, index, s)) {
        z_cuts.push_back(std::clamp(o.z0, 0.0, H));
        z_cuts.push_back(std::clamp(o.z1, 0.0, H));
      }
    }
    std::sort(z_cuts.begin(), z_cuts.end());
    for (int s = 0; s < wall.NumSegments(); ++s) {
      const Vector2d p = SegmentStart(wall, s);
      const Vector2d d = (SegmentEnd(wall, s) - p).normalized();
      const Vector2d n = SegmentLeftNormal(wall, s);
      const double length = SegmentLength(wall, s);
      const size_t a = static_cast<size_t>(s), b = (a + 1) % wall.points.size();
      const std::vector<WallOpening> openings = SegmentOpenings(world_, index, s);
      const auto at = [&](double u, double t, double z) {
        const Vector2d q = p + d * u + n * t;
        return Vector3d(q.x(), q.y(), z);
      };
      const Vector3d d3(d.x(), d.y(), 0), n3(n.x(), n.y(), 0);

      // Both faces, minus the openings, as a grid of cells cut at every
      // opening edge in s and z (z: of the whole wall) so that neighbouring
      // cells, the next segment, the end caps, the reveals and the top share
      // their corner vertices: no T-junctions, no cracks.
      const auto in_hole = [&](double u, double z) {
        for (const WallOpening& o : openings) {
          if (o.s0 < u && u < o.s1 && o.z0 < z && z < o.z1) return true;
        }
        return false;
      };
      std::vector<double> top_cuts;  // s of every cut, for the top face
      for (const double side : {1.0, -1.0}) {
        const std::vector<Vector2d>& line = side > 0 ? outline.left : outline.right;
        const double s_begin = (line[a] - p).dot(d);
        const double s_end = (line[b] - p).dot(d);
        std::vector<double> cuts = {s_begin, s_end};
        for (const WallOpening& o : openings) {
          cuts.push_back(std::clamp(o.s0, s_begin, s_end));
          cuts.push_back(std::clamp(o.s1, s_begin, s_end));
        }
        std::sort(cuts.begin(), cuts.end());
        const double t = side * h;
        for (size_t i = 0; i + 1 < cuts.size(); ++i) {
          const double u0 = cuts[i], u1 = cuts[i + 1];
          if (u1 - u0 < kEps) continue;
          for (size_t j = 0; j + 1 < z_cuts.size(); ++j) {
            const double z0 = z_cuts[j], z1 = z_cuts[j + 1];
            if (z1 - z0 < kEps || in_hole(0.5 * (u0 + u1), 0.5 * (z0 + z1))) continue;
            AddQuad(batch, at(u0, t, z0), at(u1, t, z0), at(u1, t, z1), at(u0, t, z1), side * n3,
                    {along + u0, z0}, {along + u1, z0}, {along + u1, z1}, {along + u0, z1});
          }
        }
      }
      for (const WallOpening& o : openings) {
        top_cuts.push_back(o.s0);
        top_cuts.push_back(o.s1);
      }

      // Top, cut at the openings' edges; the parts over an opening that
      // reaches the top of the wall are left out.
      {
        const auto quad = SegmentQuad(outline, wall, s);
        const std::vector<Vector2d> polygon(quad.begin(), quad.end());
        std::sort(top_cuts.begin(), top_cuts.end());
        top_cuts.insert(top_cuts.begin(), -std::numeric_limits<double>::infinity());
        top_cuts.push_back(std::numeric_limits<double>::infinity());
        for (size_t i = 0; i + 1 < top_cuts.size(); ++i) {
          const double u0 = top_cuts[i], u1 = top_cuts[i + 1];
          if (u1 - u0 < kEps) continue;
          const double mid = std::isfinite(u0) && std::isfinite(u1) ? 0.5 * (u0 + u1)
                             : std::isfinite(u0)                     ? u0 + 1.0
                             : std::isfinite(u1)                     ? u1 - 1.0
                                                                     : 0.0;
          bool open_to_sky = false;
          for (const WallOpening& o : openings) {
            if (o.z1 >= H - kEps && o.s0 < mid && mid < o.s1) open_to_sky = true;
          }
          if (open_to_sky) continue;
          const std::vector<Vector2d> piece = ClipPolygonToSlab(polygon, p, d, u0, u1);
          if (piece.size() < 3) continue;
          AddHorizontalPolygon(batch, piece, H, true, [&](const Vector2d& q) {
            return Vector2d(along + (q - p).dot(d), (q - p).dot(n));
          });
        }
      }

      // Reveals inside the thickness. A casing (frame_width > 0) covers them
      // exactly with its own inner faces, so they are left out there: the
      // coincident faces would z-fight between two classes.
      for (const WallOpening& o : openings) {
        if (o.frame_width > 0) continue;
        const double z1 = std::min(o.z1, H);
        for (const double u : {o.s0, o.s1}) {
          const Vector3d normal = u == o.s0 ? d3 : Vector3d(-d3);
          for (size_t j = 0; j + 1 < z_cuts.size(); ++j) {
            const double za = std::max(z_cuts[j], o.z0), zb = std::min(z_cuts[j + 1], z1);
            if (zb - za < kEps) continue;
            AddQuad(batch, at(u, h, za), at(u, -h, za), at(u, -h, zb), at(u, h, zb), normal,
                    {h, za}, {-h, za}, {-h, zb}, {h, zb});
          }
        }
        if (o.z1 < H) {
          AddQuad(batch, at(o.s0, h, z1), at(o.s1, h, z1), at(o.s1, -h, z1), at(o.s0, -h, z1),
                  {0, 0, -1}, {along + o.s0, h}, {along + o.s1, h}, {along + o.s1, -h},
                  {along + o.s0, -h});
        }
        if (o.z0 > 0) {
          AddQuad(batch, at(o.s0, h, o.z0), at(o.s1, h, o.z0), at(o.s1, -h, o.z0),
                  at(o.s0, -h, o.z0), {0, 0, 1}, {along + o.s0, h}, {along + o.s1, h},
                  {along + o.s1, -h}, {along + o.s0, -h});
        }
      }
      along += length;
    }

    // End caps of open walls.
    if (!wall.closed) {
      const int last = static_cast<int>(wall.points.size()) - 1;
      for (const int i : {0, last}) {
        const int segment = i == 0 ? 0 : last - 1;
        const Vector2d d = (SegmentEnd(wall, segment) - SegmentStart(wall, segment)).normalized();
        const Vector3d normal = i == 0 ? Vector3d(-d.x(), -d.y(), 0) : Vector3d(d.x(), d.y(), 0);
        const Vector2d& l = outline.left[i];
        const Vector2d& r = outline.right[i];
        for (size_t j = 0; j + 1 < z_cuts.size(); ++j) {
          const double z0 = z_cuts[j], z1 = z_cuts[j + 1];
          if (z1 - z0 < kEps) continue;
          AddQuad(batch, {l.x(), l.y(), z0}, {r.x(), r.y(), z0}, {r.x(), r.y(), z1},
                  {l.x(), l.y(), z1}, normal, {h, z0}, {-h, z0}, {-h, z1}, {h, z1});
        }
      }
    }
  }

  void Door(int index) {
    const worlds::Door& door = world_.doors[index];
    const std::string name = "doors[" + std::to_string(index) + "]";
    MeshBatch* leaf =
        NewBatch(door.material, ClassId::kDoor, NewInstance(ClassId::kDoor, name + ".leaf"));
    AddBox(leaf, DoorLeafBox(world_, index));
    const std::vector<PlanBox> frame = DoorFrameBoxes(world_, index);
    door_frame_instances_.resize(world_.doors.size(), 0);
    if (frame.empty()) return;
    door_frame_instances_[index] = NewInstance(ClassId::kDoorFrame, name + ".frame");
    MeshBatch* batch = NewBatch(door.frame_material, ClassId::kDoorFrame,
                                door_frame_instances_[index]);
    for (const PlanBox& box : frame) AddBox(batch, box);
  }

  // Skirting boards of wall `index` (both faces of every segment), in the
  // wall's instance; stops at door casings and architraves.
  void Skirting(int index) {
    const worlds::Wall& wall = world_.walls[index];
    const worlds::Skirting& sk = wall.skirting;
    if (sk.height <= 0 || wall.points.size() < 2) return;
    MeshBatch* batch = NewBatch(sk.material.empty() ? wall.material : sk.material,
                                ClassId::kWall, wall_instances_[index]);
    const WallOutline outline = ComputeWallOutline(wall);
    const double h = 0.5 * wall.thickness;
    const double top = std::min(sk.height, wall.height);
    const int segments = wall.NumSegments();
    for (int s = 0; s < segments; ++s) {
      const Vector2d p = SegmentStart(wall, s);
      const Vector2d d = SegmentDirection(wall, s);
      const size_t a = static_cast<size_t>(s), b = (a + 1) % wall.points.size();
      // Gaps: door openings with their casing and architrave.
      std::vector<std::pair<double, double>> gaps;
      for (const WallOpening& o : SegmentOpenings(world_, index, s)) {
        if (o.kind != WallOpening::Kind::kDoor || o.z0 > kEps) continue;
        const double aw = world_.doors[o.index].architrave.width;
        gaps.push_back({o.s0 - o.frame_width - aw, o.s1 + o.frame_width + aw});
      }
      const bool free_start = !wall.closed && s == 0;
      const bool free_end = !wall.closed && s == segments - 1;
      for (const double side : {1.0, -1.0}) {
        const std::vector<Vector2d>& line = side > 0 ? outline.left : outline.right;
        // Each end reaches `depth` past the face so that strips meeting at
        // a convex corner close it.
        double lo = (line[a] - p).dot(d) - sk.depth;
        const double end = (line[b] - p).dot(d) + sk.depth;
        PlanBox box = SegmentBox(wall, s);
        box.y0 = side > 0 ? h : -h - sk.depth;
        box.y1 = side > 0 ? h + sk.depth : -h;
        box.z0 = 0.0;
        box.z1 = top;
        for (size_t g = 0; g <= gaps.size(); ++g) {
          const double hi = g < gaps.size() ? gaps[g].first : end;
          if (hi - lo > kEps) {
            box.x0 = lo;
            box.x1 = hi;
            AddBox(batch, box);
          }
          if (g < gaps.size()) lo = std::max(lo, gaps[g].second);
        }
      }
      // A free end: the strip runs across the end cap too.
      for (const bool at_start : {true, false}) {
        if (!(at_start ? free_start : free_end)) continue;
        const double u = at_start ? (outline.left[a] - p).dot(d) : (outline.left[b] - p).dot(d);
        PlanBox cap = SegmentBox(wall, s);
        cap.x0 = at_start ? u - sk.depth : u;
        cap.x1 = at_start ? u : u + sk.depth;
        cap.y0 = -h;
        cap.y1 = h;
        cap.z0 = 0.0;
        cap.z1 = top;
        AddBox(batch, cap);
      }
    }
  }

  // Architrave of door `index`: side strips and head on both wall faces,
  // outside the casing, in the frame's instance.
  void Architrave(int index) {
    const worlds::Door& door = world_.doors[index];
    const worlds::Architrave& ar = door.architrave;
    if (ar.width <= 0) return;
    const worlds::Wall& wall = world_.walls[door.at.wall];
    door_frame_instances_.resize(world_.doors.size(), 0);
    uint16_t instance = door_frame_instances_[index];
    if (instance == 0) {
      instance = NewInstance(ClassId::kDoorFrame, "doors[" + std::to_string(index) + "].architrave");
    }
    MeshBatch* batch = NewBatch(ar.material.empty() ? door.frame_material : ar.material,
                                ClassId::kDoorFrame, instance);
    const double fw = door.frame_width, aw = ar.width, h = 0.5 * wall.thickness;
    const double s0 = door.at.offset - 0.5 * door.at.width - fw;
    const double s1 = door.at.offset + 0.5 * door.at.width + fw;
    const double z1 = std::min(door.height + fw, wall.height);
    const double top = std::min(z1 + aw, wall.height);
    for (const double side : {1.0, -1.0}) {
      PlanBox box = SegmentBox(wall, door.at.segment);
      box.y0 = side > 0 ? h : -h - ar.depth;
      box.y1 = side > 0 ? h + ar.depth : -h;
      box.z0 = 0.0;
      box.z1 = top;
      box.x0 = s0 - aw;
      box.x1 = s0;
      AddBox(batch, box);
      box.x0 = s1;
      box.x1 = s1 + aw;
      AddBox(batch, box);
      if (top - z1 > kEps) {
        box.x0 = s0;
        box.x1 = s1;
        box.z0 = z1;
        AddBox(batch, box);
      }
    }
  }

  // The fixture of point light `index`: a housing box under the ceiling
  // and its emitting bottom face (the diffuser), both tied to the light.
  void Fixture(int index) {
    const worlds::Light& light = world_.lighting.lights[index];
    if (light.type != worlds::Light::Type::kPoint || light.fixture_size.x() <= 0 ||
        light.fixture_size.y() <= 0) {
      return;
    }
    const uint16_t instance =
        NewInstance(ClassId::kCeiling, "lighting.lights[" + std::to_string(index) + "].fixture");
    const double z1 = world_.ceiling.enabled ? world_.ceiling.height : light.position.z();
    PlanBox box;
    box.origin = light.position.head<2>();
    box.x0 = -0.5 * light.fixture_size.x();
    box.x1 = 0.5 * light.fixture_size.x();
    box.y0 = -0.5 * light.fixture_size.y();
    box.y1 = 0.5 * light.fixture_size.y();
    box.z0 = z1 - light.fixture_depth;
    box.z1 = z1;
    const double zb = box.z0;
    const auto c = box.Corners();  // counter-clockwise
    MeshBatch* housing = NewBatch(light.fixture_material, ClassId::kCeiling, instance);
    housing->light = index;
    // The sides (the top is in the ceiling, the bottom is the diffuser).
    for (size_t i = 0; i < 4; ++i) {
      const Vector2d& p = c[i];
      const Vector2d& q = c[(i + 1) % 4];
      const Vector2d e = (q - p).normalized();
      const double u0 = p.dot(e), u1 = q.dot(e);
      AddQuad(housing, {p.x(), p.y(), zb}, {q.x(), q.y(), zb}, {q.x(), q.y(), z1},
              {p.x(), p.y(), z1}, {e.y(), -e.x(), 0}, {u0, zb}, {u1, zb}, {u1, z1}, {u0, z1});
    }
    MeshBatch* diffuser = NewBatch(light.fixture_material, ClassId::kCeiling, instance);
    diffuser->light = index;
    diffuser->emission = (light.color * light.intensity).cast<float>();
    AddQuad(diffuser, {c[0].x(), c[0].y(), zb}, {c[1].x(), c[1].y(), zb},
            {c[2].x(), c[2].y(), zb}, {c[3].x(), c[3].y(), zb}, {0, 0, -1}, c[0], c[1], c[2],
            c[3]);
  }

  void Window(int index) {
    const worlds::Window& window = world_.windows[index];
    const std::string name = "windows[" + std::to_string(index) + "]";
    const std::vector<PlanBox> frame = WindowFrameBoxes(world_, index);
    if (!frame.empty()) {
      MeshBatch* batch = NewBatch(window.frame_material, ClassId::kWindowFrame,
                                  NewInstance(ClassId::kWindowFrame, name + ".frame"));
      for (const PlanBox& box : frame) AddBox(batch, box);
    }
    // The backdrop, parallel to the wall on its outside.
    const worlds::Wall& wall = world_.walls[window.at.wall];
    const int s = window.at.segment;
    const Vector2d p = SegmentStart(wall, s);
    const Vector2d d = (SegmentEnd(wall, s) - p).normalized();
    const Vector2d n = SegmentLeftNormal(wall, s);
    const Vector2d mid = p + d * window.at.offset;
    const auto& polygon = world_.floor.polygon;
    const bool left_out = polygon.size() < 3 || !PointInPolygon(mid + 0.5 * n, polygon);
    const bool right_out = polygon.size() < 3 || !PointInPolygon(mid - 0.5 * n, polygon);
    const double side = (left_out && !right_out) ? 1.0 : -1.0;
    // Backdrops of windows in the same segment would be coplanar and
    // overlap (instance ids fighting): each later one sits 1 mm further out.
    int earlier = 0;
    for (int k = 0; k < index; ++k) {
      const OpeningPlacement& other = world_.windows[k].at;
      if (other.wall == window.at.wall && other.segment == s) ++earlier;
    }
    const double distance = window.backdrop_distance + 0.001 * earlier;
    const Vector2d centre = mid + side * n * (0.5 * wall.thickness + distance);
    // Wide and tall enough to fill the view through the opening from
    // anywhere inside: a ray crossing the wall's thickness t through an
    // opening w wide moves at most w along the wall, so at most
    // distance * w / t more before it reaches the backdrop (10 % margin).
    const double half_width =
        0.5 * window.at.width + 1.1 * distance * window.at.width / wall.thickness;
    const double half_height =
        0.5 * window.height + 1.1 * distance * window.height / wall.thickness;
    const double zc = window.sill + 0.5 * window.height;
    const double z0 = std::max(-0.5, zc - half_height), z1 = zc + half_height;
    const Vector2d a = centre - d * half_width, b = centre + d * half_width;
    const double ua = window.at.offset - half_width, ub = window.at.offset + half_width;
    MeshBatch* batch = NewBatch(window.material, ClassId::kWindow,
                                NewInstance(ClassId::kWindow, name + ".backdrop"));
    AddQuad(batch, {a.x(), a.y(), z0}, {b.x(), b.y(), z0}, {b.x(), b.y(), z1}, {a.x(), a.y(), z1},
            Vector3d(-side * n.x(), -side * n.y(), 0), {ua, z0}, {ub, z0}, {ub, z1}, {ua, z1});
  }

  void Desk(int index) {
    const worlds::Desk& desk = world_.desks[index];
    MeshBatch* batch =
        NewBatch(desk.material, ClassId::kDesk,
                 NewInstance(ClassId::kDesk, "desks[" + std::to_string(index) + "]"));
    for (const PlanBox& box : DeskBoxes(desk)) AddBox(batch, box);
  }

  Status Prop(int index) {
    const worlds::Prop& prop = world_.props[index];
    MF_ASSIGN_OR_RETURN(auto parts, LoadPropParts(prop, index));
    const uint16_t instance =
        NewInstance(ClassId::kProp, "props[" + std::to_string(index) + "]");
    const double c = std::cos(prop.yaw), sn = std::sin(prop.yaw);
    MeshBatch* batch = nullptr;
    for (const PropPart& part : parts) {
      const bool own_uvs = !part.uvs.empty();
      const Eigen::Vector3f color =
          prop.material.empty() ? part.color : Eigen::Vector3f(1.0f, 1.0f, 1.0f);
      if (batch == nullptr || batch->uv_in_metres == own_uvs || batch->base_color != color) {
        batch = NewBatch(prop.material, ClassId::kProp, instance);
        batch->uv_in_metres = !own_uvs;
        batch->base_color = color;
      }
      const uint32_t base = static_cast<uint32_t>(batch->vertices.size());
      for (size_t v = 0; v < part.positions.size(); ++v) {
        const Vector3d p = PropToWorld(prop, part.positions[v]);
        const Vector3d& ln = part.normals[v];
        const Vector3d normal(c * ln.x() - sn * ln.y(), sn * ln.x() + c * ln.y(), ln.z());
        Vector2d uv;
        if (own_uvs) {
          uv = part.uvs[v];
        } else {  // planar projection along the dominant normal axis, metres
          const Vector3d an = normal.cwiseAbs();
          if (an.z() >= an.x() && an.z() >= an.y()) uv = {p.x(), p.y()};
          else if (an.x() >= an.y()) uv = {p.y(), p.z()};
          else uv = {p.x(), p.z()};
        }
        PushVertex(batch, p, normal, uv);
      }
      for (const uint32_t i : part.indices) batch->indices.push_back(base + i);
    }
    return Status::Ok();
  }

  SceneMesh Take() { return std::move(mesh_); }

 private:
  const World& world_;
  SceneMesh mesh_;
  std::vector<uint16_t> wall_instances_;        // per wall
  std::vector<uint16_t> door_frame_instances_;  // per door, 0 = no casing
};

}  // namespace

Result<SceneMesh> BuildSceneMesh(const World& world) {
  Builder builder(world);
  builder.Floor();
  builder.Ceiling();
  for (size_t i = 0; i < world.walls.size(); ++i) builder.Wall(static_cast<int>(i));
  for (size_t i = 0; i < world.doors.size(); ++i) builder.Door(static_cast<int>(i));
  for (size_t i = 0; i < world.windows.size(); ++i) builder.Window(static_cast<int>(i));
  for (size_t i = 0; i < world.desks.size(); ++i) builder.Desk(static_cast<int>(i));
  for (size_t i = 0; i < world.props.size(); ++i) {
    MF_RETURN_IF_ERROR(builder.Prop(static_cast<int>(i)));
  }
  for (size_t i = 0; i < world.walls.size(); ++i) builder.Skirting(static_cast<int>(i));
  for (size_t i = 0; i < world.doors.size(); ++i) builder.Architrave(static_cast<int>(i));
  for (size_t i = 0; i < world.lighting.lights.size(); ++i) builder.Fixture(static_cast<int>(i));
  return builder.Take();
}

}  // namespace monofrontier::worlds
