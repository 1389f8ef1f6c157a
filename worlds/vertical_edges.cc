#include "worlds/vertical_edges.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace monofrontier::worlds {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d Rotate(const Eigen::Vector2d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

Eigen::Vector2d SegmentDirection(const Wall& wall, int segment) {
  return (SegmentEnd(wall, segment) - SegmentStart(wall, segment)).normalized();
}

// Inside triangle abc (counter-clockwise) or on its boundary: a vertex on an
// edge of a candidate ear (a reflex vertex touching the diagonal) must block
// it, or the ear would cover area outside the polygon.
bool InTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                const Eigen::Vector2d& c) {
  constexpr double kEps = 1e-12;
  return Cross(b - a, p - a) >= -kEps && Cross(c - b, p - b) >= -kEps &&
         Cross(a - c, p - c) >= -kEps;
}

// Segment frame: origin at SegmentStart, x along the segment.
PlanBox SegmentBox(const Wall& wall, int segment) {
  PlanBox box;
  box.origin = SegmentStart(wall, segment);
  box.x_axis = SegmentDirection(wall, segment);
  return box;
}

void AddEdge(std::vector<VerticalEdge>* edges, const std::string& kind, const Eigen::Vector2d& base,
             double z_bottom, double height, const std::string& owner) {
  VerticalEdge edge;
  edge.id = static_cast<int>(edges->size());
  edge.kind = kind;
  edge.base = base;
  edge.z_bottom = z_bottom;
  edge.height = height;
  edge.owner = owner;
  edges->push_back(std::move(edge));
}

std::string Indexed(const char* field, int index) {
  return std::string(field) + "[" + std::to_string(index) + "]";
}

}  // namespace

// ---------------------------------------------------------------------------
// Polygons.

double SignedArea(const std::vector<Eigen::Vector2d>& polygon) {
  double area = 0.0;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) area += Cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * area;
}

bool PointInPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  bool inside = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

std::vector<std::array<int, 3>> TriangulatePolygon(const std::vector<Eigen::Vector2d>& polygon) {
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> ring(polygon.size());
  for (size_t i = 0; i < polygon.size(); ++i) ring[i] = static_cast<int>(i);
  if (SignedArea(polygon) < 0) std::reverse(ring.begin(), ring.end());
  constexpr double kCollinear = 1e-14;
  while (ring.size() >= 3) {
    const size_t n = ring.size();
    bool clipped = false;
    for (size_t k = 0; k < n && !clipped; ++k) {
      const int ia = ring[(k + n - 1) % n], ib = ring[k], ic = ring[(k + 1) % n];
      const Eigen::Vector2d &a = polygon[ia], &b = polygon[ib], &c = polygon[ic];
      const double turn = Cross(b - a, c - b);
      if (std::abs(turn) <= kCollinear) {  // collinear or repeated: drop it
        ring.erase(ring.begin() + static_cast<long>(k));
        clipped = true;
        break;
      }
      if (turn < 0) continue;  // reflex
      bool ear = true;
      for (size_t m = 0; m < n && ear; ++m) {
        const int ip = ring[m];
        if (ip == ia || ip == ib || ip == ic) continue;
        const Eigen::Vector2d& p = polygon[ip];
        if (p == a || p == b || p == c) continue;
        if (InTriangle(p, a, b, c)) ear = false;
      }
      if (!ear) continue;
      if (n > 3 || turn > kCollinear) triangles.push_back({ia, ib, ic});
      ring.erase(ring.begin() + static_cast<long>(k));
      clipped = true;
    }
    if (!clipped) break;  // not a simple polygon; give up on the rest
    if (ring.size() < 3) break;
  }
  return triangles;
}

namespace {

std::vector<Eigen::Vector2d> ClipHalfPlane(const std::vector<Eigen::Vector2d>& polygon,
                                           const Eigen::Vector2d& origin,
                                           const Eigen::Vector2d& axis, double limit) {
  std::vector<Eigen::Vector2d> out;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const double da = (a - origin).dot(axis) - limit;
    const double db = (b - origin).dot(axis) - limit;
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector2d> ClipPolygonToSlab(const std::vector<Eigen::Vector2d>& polygon,
                                               const Eigen::Vector2d& origin,
                                               const Eigen::Vector2d& axis, double lo, double hi) {
  std::vector<Eigen::Vector2d> out = polygon;
  if (std::isfinite(lo)) out = ClipHalfPlane(out, origin, axis, lo);
  if (std::isfinite(hi)) out = ClipHalfPlane(out, origin, -axis, -hi);
  return out;
}

// ---------------------------------------------------------------------------
// Walls and openings.

WallOutline ComputeWallOutline(const Wall& wall) {
  WallOutline outline;
  const int n = static_cast<int>(wall.points.size());
  const double h = 0.5 * wall.thickness;
  outline.left.resize(n);
  outline.right.resize(n);
  const int segments = wall.NumSegments();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = wall.points[i];
    const bool has_prev = wall.closed || i > 0;
    const bool has_next = wall.closed || i < n - 1;
    Eigen::Vector2d offset;
    if (!has_prev || !has_next) {
      const int segment = has_next ? i : i - 1;
      offset = SegmentLeftNormal(wall, segment) * h;
    } else {
      const int prev = (i - 1 + segments) % segments;
      const int next = i % segments;
      const Eigen::Vector2d n1 = SegmentLeftNormal(wall, prev);
      const Eigen::Vector2d n2 = SegmentLeftNormal(wall, next);
      Eigen::Vector2d bisector = n1 + n2;
      double ratio = kMaxMiterRatio;
      if (bisector.norm() < 1e-9) {
        bisector = n1;  // the wall folds back on itself
      } else {
        bisector.normalize();
        const double cos_half = bisector.dot(n1);
        if (cos_half > 1.0 / kMaxMiterRatio) ratio = 1.0 / cos_half;
      }
      offset = bisector * h * ratio;
    }
    outline.left[i] = p + offset;
    outline.right[i] = p - offset;
  }
  return outline;
}

std::array<Eigen::Vector2d, 4> SegmentQuad(const WallOutline& outline, const Wall& wall,
                                           int segment) {
  const size_t a = static_cast<size_t>(segment);
  const size_t b = (a + 1) % wall.points.size();
  return {outline.left[a], outline.left[b], outline.right[b], outline.right[a]};
}

std::vector<WallOpening> SegmentOpenings(const World& world, int wall, int segment) {
  std::vector<WallOpening> openings;
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& door = world.doors[i];
    if (door.at.wall != wall || door.at.segment != segment) continue;
    WallOpening o;
    o.kind = WallOpening::Kind::kDoor;
    o.index = static_cast<int>(i);
    o.s0 = door.at.offset - 0.5 * door.at.width;
    o.s1 = door.at.offset + 0.5 * door.at.width;
    o.z0 = 0.0;
    o.z1 = door.height;
    o.frame_width = door.frame_width;
    openings.push_back(o);
  }
  for (size_t i = 0; i < world.windows.size(); ++i) {
    const Window& window = world.windows[i];
    if (window.at.wall != wall || window.at.segment != segment) continue;
    WallOpening o;
    o.kind = WallOpening::Kind::kWindow;
    o.index = static_cast<int>(i);
    o.s0 = window.at.offset - 0.5 * window.at.width;
    o.s1 = window.at.offset + 0.5 * window.at.width;
    o.z0 = window.sill;
    o.z1 = window.sill + window.height;
    o.frame_width = window.frame_width;
    openings.push_back(o);
  }
  std::stable_sort(openings.begin(), openings.end(),
                   [](const WallOpening& a, const WallOpening& b) { return a.s0 < b.s0; });
  return openings;
}

std::array<Eigen::Vector2d, 4> PlanBox::Corners() const {
  return {Point(x0, y0), Point(x1, y0), Point(x1, y1), Point(x0, y1)};
}

PlanBox DoorLeafBox(const World& world, int index) {
  const Door& door = world.doors[index];
  const Wall& wall = world.walls[door.at.wall];
  const int segment = door.at.segment;
  const Eigen::Vector2d p = SegmentStart(wall, segment);
  const Eigen::Vector2d d = SegmentDirection(wall, segment);
  const Eigen::Vector2d n = SegmentLeftNormal(wall, segment);
  const double g = kDoorLeafGap;
  const double s0 = door.at.offset - 0.5 * door.at.width;
  const double s1 = door.at.offset + 0.5 * door.at.width;
  const bool start = door.hinge == Door::Hinge::kStart;
  const double swing = door.swing == Door::Swing::kLeft ? 1.0 : -1.0;
  // In the leaf frame (x from the hinge to the free end, y = x + 90 deg) the
  // swing side is +y when sy > 0; positive rotation turns x towards +y.
  const double sy = swing * (start ? 1.0 : -1.0);
  const double lt = door.leaf_thickness;
  PlanBox box;
  // The hinge axis runs along the leaf's swing-side face at the hinge jamb.
  box.origin = p + d * (start ? s0 + g : s1 - g) + n * (swing * 0.5 * lt);
  box.x_axis = Rotate(start ? d : Eigen::Vector2d(-d), sy * door.open);
  box.x0 = 0.0;
  box.x1 = door.at.width - 2.0 * g;
  box.y0 = sy > 0 ? -lt : 0.0;
  box.y1 = sy > 0 ? 0.0 : lt;
  box.z0 = g;
  box.z1 = door.height - g;
  return box;
}

namespace {

std::vector<PlanBox> CasingBoxes(const Wall& wall, int segment, double s0, double s1, double z0,
                                 double z1, double fw) {
  std::vector<PlanBox> boxes;
  if (fw <= 0) return boxes;
  const double e = 0.5 * wall.thickness + kCasingProtrusion;
  const double bottom = std::max(0.0, z0 > 0 ? z0 - fw : 0.0);
  const double top = std::min(wall.height, z1 + fw);
  PlanBox base = SegmentBox(wall, segment);
  base.y0 = -e;
  base.y1 = e;
  PlanBox jamb = base;
  jamb.z0 = bottom;
  jamb.z1 = top;
  jamb.x0 = s0 - fw;
  jamb.x1 = s0;
  boxes.push_back(jamb);
  jamb.x0 = s1;
  jamb.x1 = s1 + fw;
  boxes.push_back(jamb);
  if (z1 < top) {
    PlanBox head = base;
    head.x0 = s0;
    head.x1 = s1;
    head.z0 = z1;
    head.z1 = top;
    boxes.push_back(head);
  }
  if (z0 > bottom) {
    PlanBox sill = base;
    sill.x0 = s0;
    sill.x1 = s1;
    sill.z0 = bottom;
    sill.z1 = z0;
    boxes.push_back(sill);
  }
  return boxes;
}

}  // namespace

std::vector<PlanBox> DoorFrameBoxes(const World& world, int index) {
  const Door& door = world.doors[index];
  return CasingBoxes(world.walls[door.at.wall], door.at.segment,
                     door.at.offset - 0.5 * door.at.width, door.at.offset + 0.5 * door.at.width,
                     0.0, door.height, door.frame_width);
}

std::vector<PlanBox> WindowFrameBoxes(const World& world, int index) {
  const Window& window = world.windows[index];
  return CasingBoxes(world.walls[window.at.wall], window.at.segment,
                     window.at.offset - 0.5 * window.at.width,
                     window.at.offset + 0.5 * window.at.width, window.sill,
                     window.sill + window.height, window.frame_width);
}

std::vector<PlanBox> DeskBoxes(const Desk& desk) {
  constexpr double kLeg = 0.05;
  constexpr double kLegInset = 0.05;
  constexpr double kPanel = 0.03;
  constexpr double kBackPanelLift = 0.1;
  const double w = 0.5 * desk.width, d = 0.5 * desk.depth;
  const double under = desk.height - desk.top_thickness;
  PlanBox base;
  base.origin = desk.center;
  base.x_axis = {std::cos(desk.yaw), std::sin(desk.yaw)};
  std::vector<PlanBox> boxes;
  PlanBox top = base;
  top.x0 = -w, top.x1 = w, top.y0 = -d, top.y1 = d, top.z0 = under, top.z1 = desk.height;
  boxes.push_back(top);
  if (desk.style == Desk::Style::kLegs) {
    const double signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& s : signs) {
      PlanBox leg = base;
      const double xa = s[0] * (w - kLegInset), xb = s[0] * (w - kLegInset - kLeg);
      const double ya = s[1] * (d - kLegInset), yb = s[1] * (d - kLegInset - kLeg);
      leg.x0 = std::min(xa, xb), leg.x1 = std::max(xa, xb);
      leg.y0 = std::min(ya, yb), leg.y1 = std::max(ya, yb);
      leg.z0 = 0.0, leg.z1 = under;
      boxes.push_back(leg);
    }
  } else {
    PlanBox panel = base;
    panel.y0 = -d, panel.y1 = d, panel.z0 = 0.0, panel.z1 = under;
    panel.x0 = -w, panel.x1 = -w + kPanel;
    boxes.push_back(panel);
    panel.x0 = w - kPanel, panel.x1 = w;
    boxes.push_back(panel);
    PlanBox back = base;
    back.x0 = -w + kPanel, back.x1 = w - kPanel;
    back.y0 = d - kPanel, back.y1 = d;
    back.z0 = kBackPanelLift, back.z1 = under;
    boxes.push_back(back);
  }
  return boxes;
}

// ---------------------------------------------------------------------------
// Props.

void PropPartsBounds(const std::vector<PropPart>& parts, Eigen::Vector3d* lo,
                     Eigen::Vector3d* hi) {
  *lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  *hi = -*lo;
  for (const PropPart& part : parts) {
    for (const Eigen::Vector3d& p : part.positions) {
      *lo = lo->cwiseMin(p);
      *hi = hi->cwiseMax(p);
    }
  }
}

Result<std::vector<PropPart>> LoadPropParts(const Prop& prop, int index) {
  const std::string field = Indexed("props", index) + ".mesh: ";
  Assimp::Importer importer;
  // No aiProcess_FlipUVs: the glTF2 importer of assimp 5.2 flips V already.
  const aiScene* scene =
      importer.ReadFile(prop.mesh_path, aiProcess_Triangulate | aiProcess_GenSmoothNormals |
                                            aiProcess_JoinIdenticalVertices |
                                            aiProcess_PreTransformVertices);
  if (scene == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    return Error{field + "cannot load " + prop.mesh_path + ": " + importer.GetErrorString()};
  }
  // y-up files: x stays, y_file -> z_world, z_file -> -y_world.
  const auto axes = [&](const aiVector3D& v) -> Eigen::Vector3d {
    return prop.z_up ? Eigen::Vector3d(v.x, v.y, v.z) : Eigen::Vector3d(v.x, -v.z, v.y);
  };
  const Eigen::Vector3d& scale = prop.scale;
  const bool mirrored = scale.x() * scale.y() * scale.z() < 0;
  std::vector<PropPart> parts;
  size_t triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    PropPart part;
    part.positions.reserve(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      part.positions.push_back(axes(mesh->mVertices[v]).cwiseProduct(scale));
      Eigen::Vector3d normal(0, 0, 1);
      if (mesh->HasNormals()) {
        normal = axes(mesh->mNormals[v]).cwiseQuotient(scale);
        if (normal.norm() > 1e-12) normal.normalize();
        else normal = Eigen::Vector3d(0, 0, 1);
      }
      part.normals.push_back(normal);
      if (mesh->HasTextureCoords(0)) {
        part.uvs.emplace_back(mesh->mTextureCoords[0][v].x, mesh->mTextureCoords[0][v].y);
      }
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      part.indices.push_back(face.mIndices[0]);
      part.indices.push_back(face.mIndices[mirrored ? 2 : 1]);
      part.indices.push_back(face.mIndices[mirrored ? 1 : 2]);
    }
    if (part.indices.empty()) continue;
    triangles += part.indices.size() / 3;
    if (mesh->HasVertexColors(0) && mesh->mNumVertices > 0) {
      // MeshVertex has no colour: a vertex-coloured mesh (PLY) gets its mean.
      Eigen::Vector3d sum(0, 0, 0);
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiColor4D& c = mesh->mColors[0][v];
        sum += Eigen::Vector3d(c.r, c.g, c.b);
      }
      part.color = (sum / mesh->mNumVertices).cast<float>();
    } else if (mesh->mMaterialIndex < scene->mNumMaterials) {
      const aiMaterial* material = scene->mMaterials[mesh->mMaterialIndex];
      aiColor4D base;
      aiColor3D diffuse;
      if (material->Get(AI_MATKEY_BASE_COLOR, base) == AI_SUCCESS) {
        part.color = Eigen::Vector3f(base.r, base.g, base.b);
      } else if (material->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS) {
        part.color = Eigen::Vector3f(diffuse.r, diffuse.g, diffuse.b);
      }
    }
    parts.push_back(std::move(part));
  }
  if (triangles == 0) return Error{field + prop.mesh_path + " has no triangles"};
  return parts;
}

Eigen::Vector3d PropToWorld(const Prop& prop, const Eigen::Vector3d& p) {
  const double c = std::cos(prop.yaw), s = std::sin(prop.yaw);
  return Eigen::Vector3d(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()) + prop.position;
}

// ---------------------------------------------------------------------------
// Candidate edges.

std::vector<VerticalEdge> CandidateVerticalEdges(const World& world, double min_height) {
  constexpr double kFloorTolerance = 0.05;              // metres: "starts at the floor"
  constexpr double kStraightJoint = 0.5 * M_PI / 180;   // radians
  constexpr double kLeafOpen = M_PI / 180;              // radians
  std::vector<VerticalEdge> edges;

  for (size_t wi = 0; wi < world.walls.size(); ++wi) {
    const Wall& wall = world.walls[wi];
    if (wall.points.size() < 2 || wall.height < min_height) continue;
    const std::string owner = Indexed("walls", static_cast<int>(wi));
    const WallOutline outline = ComputeWallOutline(wall);
    const int n = static_cast<int>(wall.points.size());
    const int segments = wall.NumSegments();
    if (!wall.closed) {
      AddEdge(&edges, "wall_end", outline.left[0], 0.0, wall.height, owner);
      AddEdge(&edges, "wall_end", outline.right[0], 0.0, wall.height, owner);
    }
    for (int i = 0; i < n; ++i) {
      if (!wall.closed && (i == 0 || i == n - 1)) continue;
      const Eigen::Vector2d d1 = SegmentDirection(wall, (i - 1 + segments) % segments);
      const Eigen::Vector2d d2 = SegmentDirection(wall, i % segments);
      const double turn = std::atan2(Cross(d1, d2), d1.dot(d2));
      if (std::abs(turn) < kStraightJoint) continue;
      // Turning left, the left side is inside the bend.
      const bool left_turn = turn > 0;
      AddEdge(&edges, left_turn ? "concave_corner" : "convex_corner", outline.left[i], 0.0,
              wall.height, owner);
      AddEdge(&edges, left_turn ? "convex_corner" : "concave_corner", outline.right[i], 0.0,
              wall.height, owner);
    }
    if (!wall.closed) {
      AddEdge(&edges, "wall_end", outline.left[n - 1], 0.0, wall.height, owner);
      AddEdge(&edges, "wall_end", outline.right[n - 1], 0.0, wall.height, owner);
    }
  }

  for (size_t di = 0; di < world.doors.size(); ++di) {
    const Door& door = world.doors[di];
    const Wall& wall = world.walls[door.at.wall];
    const std::string owner = Indexed("doors", static_cast<int>(di));
    const PlanBox frame = SegmentBox(wall, door.at.segment);
    const double e = 0.5 * wall.thickness + (door.frame_width > 0 ? kCasingProtrusion : 0.0);
    if (door.height >= min_height) {
      for (double s : {door.at.offset - 0.5 * door.at.width, door.at.offset + 0.5 * door.at.width}) {
        AddEdge(&edges, "door_jamb", frame.Point(s, e), 0.0, door.height, owner);
        AddEdge(&edges, "door_jamb", frame.Point(s, -e), 0.0, door.height, owner);
      }
    }
    const PlanBox leaf = DoorLeafBox(world, static_cast<int>(di));
    if (std::abs(door.open) > kLeafOpen && leaf.z1 >= min_height) {
      AddEdge(&edges, "door_leaf_edge", leaf.Point(leaf.x1, leaf.y0), leaf.z0, leaf.z1, owner);
      AddEdge(&edges, "door_leaf_edge", leaf.Point(leaf.x1, leaf.y1), leaf.z0, leaf.z1, owner);
    }
  }

  for (size_t wi = 0; wi < world.windows.size(); ++wi) {
    const Window& window = world.windows[wi];
    const Wall& wall = world.walls[window.at.wall];
    const std::string owner = Indexed("windows", static_cast<int>(wi));
    const PlanBox frame = SegmentBox(wall, window.at.segment);
    const double e = 0.5 * wall.thickness + (window.frame_width > 0 ? kCasingProtrusion : 0.0);
    const double top = window.sill + window.height;
    if (top < min_height) continue;
    for (double s :
         {window.at.offset - 0.5 * window.at.width, window.at.offset + 0.5 * window.at.width}) {
      AddEdge(&edges, "window_frame", frame.Point(s, e), window.sill, top, owner);
      AddEdge(&edges, "window_frame", frame.Point(s, -e), window.sill, top, owner);
    }
  }

  for (size_t di = 0; di < world.desks.size(); ++di) {
    const Desk& desk = world.desks[di];
    const std::string owner = Indexed("desks", static_cast<int>(di));
    const std::vector<PlanBox> boxes = DeskBoxes(desk);
    const size_t supports = desk.style == Desk::Style::kLegs ? 4 : 2;  // legs / side panels
    for (size_t b = 1; b <= supports && b < boxes.size(); ++b) {
      const PlanBox& box = boxes[b];
      const double xs[4] = {box.x0, box.x1, box.x1, box.x0};
      const double ys[4] = {box.y0, box.y0, box.y1, box.y1};
      for (int c = 0; c < 4; ++c) {
        // A panel's outer corners continue up the top slab's corner.
        const bool outer = std::abs(std::abs(xs[c]) - 0.5 * desk.width) < 1e-9 &&
                           std::abs(std::abs(ys[c]) - 0.5 * desk.depth) < 1e-9;
        const double top = outer ? desk.height : box.z1;
        if (top < min_height) continue;
        AddEdge(&edges, "desk_edge", box.Point(xs[c], ys[c]), 0.0, top, owner);
      }
    }
  }

  for (size_t pi = 0; pi < world.props.size(); ++pi) {
    const Prop& prop = world.props[pi];
    auto parts = LoadPropParts(prop, static_cast<int>(pi));
    if (!parts.ok()) {
      std::fprintf(stderr, "warning: %s (no candidate edges for it)\n",
                   parts.error().message.c_str());
      continue;
    }
    Eigen::Vector3d lo, hi;
    PropPartsBounds(*parts, &lo, &hi);
    const double z_bottom = prop.position.z() + lo.z();
    const double z_top = prop.position.z() + hi.z();
    if (z_bottom > kFloorTolerance || z_top < min_height) continue;
    const std::string owner = Indexed("props", static_cast<int>(pi));
    const double xs[4] = {lo.x(), hi.x(), hi.x(), lo.x()};
    const double ys[4] = {lo.y(), lo.y(), hi.y(), hi.y()};
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d p = PropToWorld(prop, Eigen::Vector3d(xs[c], ys[c], 0.0));
      AddEdge(&edges, "prop_edge", p.head<2>(), z_bottom, z_top, owner);
    }
  }
  return edges;
}

}  // namespace monofrontier::worlds
