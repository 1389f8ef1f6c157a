#pragma once

// The in-memory world: what a world YAML file (worlds/README.md) describes,
// after parameters are substituted and every field is validated.
//
// Frames and units: world frame z up, floor at z = 0 (REP-103); metres and
// radians (YAML may say degrees in fields named *_deg; the loader converts).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"

namespace monofrontier::worlds {

// Semantic class ids written to class.png. Stable: tests and datasets use
// these numbers (README "Class ids").
enum class ClassId : uint8_t {
  kNone = 0,         // nothing hit (no geometry along the ray)
  kFloor = 1,
  kWall = 2,
  kDoor = 3,         // door leaf
  kDoorFrame = 4,    // door jambs and head casing
  kDesk = 5,
  kWindow = 6,       // window opening: glass / the outside backdrop
  kProp = 7,
  kCeiling = 8,
  kWindowFrame = 9,  // window jambs, sill and head casing
};
constexpr int kNumClasses = 10;
const char* ClassName(ClassId id);

// A surface appearance. Procedural kinds are generated from the render seed.
struct Material {
  enum class Kind {
    kPainted,  // plain paint: base colour, very low-contrast smooth mottling
    kTiles,    // square tiles of side scale_m, grout lines in color2
    kWood,     // grain stripes along u, color and color2
    kCarpet,   // fine high-frequency fibre noise
    kOutdoor,  // backdrop seen through windows: sky, horizon, trees
    kImage,    // texture from image_path, one image per scale_m metres
  };
  std::string name;
  Kind kind = Kind::kPainted;
  Eigen::Vector3d color{0.8, 0.8, 0.8};   // linear RGB in [0,1]
  Eigen::Vector3d color2{0.3, 0.3, 0.3};  // secondary colour (grout, grain)
  double scale_m = 1.0;     // metres covered by one texture repeat, > 0
  double contrast = 0.05;   // amplitude of the procedural variation, [0,1]
  std::string image_path;   // absolute path, kind == kImage only
  std::string image_where;  // "<file>:<line>:<col>" of `image`, for load-time errors
  // Baked lighting only (Lighting::Model::kBaked; vertex lighting ignores
  // them): light the surface emits, linear RGB added to the texture's
  // colour times it (light panels, a bright outdoors), and a Blinn-Phong
  // highlight of every point light for glossy surfaces (floor tiles).
  Eigen::Vector3d emission{0, 0, 0};  // >= 0 per channel
  double specular = 0.0;              // [0, 1], highlight strength
  double shininess = 50.0;            // [1, 1000], Blinn-Phong exponent
};

// A skirting board at the foot of a wall face: a strip `height` tall
// standing `depth` out of the face, along both faces of every segment,
// stopping at door casings and architraves. height 0 = none.
struct Skirting {
  double height = 0.0;  // metres, [0, 1]
  double depth = 0.015; // metres, (0, 0.2]
  std::string material;
};

// Door architrave: trim around the opening on both wall faces, outside the
// casing (frame_width): two side strips and a head. width 0 = none.
struct Architrave {
  double width = 0.0;   // metres, [0, 0.5]
  double depth = 0.012; // metres out of the wall face, (0, 0.2]
  std::string material;
};

// A wall: a polyline extruded to `height`, `thickness` wide centred on it.
struct Wall {
  std::string name;
  std::vector<Eigen::Vector2d> points;  // >= 2 points, metres
  bool closed = false;                  // true: last point joins the first
  double thickness = 0.1;               // metres, > 0
  double height = 2.5;                  // metres, > 0
  std::string material;                 // key into World::materials
  Skirting skirting;                    // the world's default unless given
  int NumSegments() const {
    return static_cast<int>(points.size()) - (closed ? 0 : 1);
  }
};

// Position of an opening (door or window) inside one wall segment.
struct OpeningPlacement {
  int wall = 0;          // index into World::walls
  int segment = 0;       // segment i joins points[i] and points[i+1]
  double offset = 0.0;   // metres from points[i] to the opening's centre
  double width = 0.9;    // metres, clear width of the opening
};

struct Door {
  enum class Hinge { kStart, kEnd };  // jamb nearer points[i] / points[i+1]
  enum class Swing { kLeft, kRight }; // side of the wall the leaf opens into,
                                      // seen walking from points[i] to [i+1]
  std::string name;
  OpeningPlacement at;
  double height = 2.0;         // metres, clear height of the opening
  double open = 0.0;           // radians, 0 = closed (flush in the frame)
  Hinge hinge = Hinge::kStart;
  Swing swing = Swing::kLeft;
  double leaf_thickness = 0.04;  // metres
  double frame_width = 0.05;     // metres, casing visible around the opening
  std::string material;          // leaf
  std::string frame_material;    // jambs and head
  Architrave architrave;         // the world's default unless given
};

struct Window {
  std::string name;
  OpeningPlacement at;
  double sill = 0.9;               // metres above the floor
  double height = 1.2;             // metres, opening height
  double frame_width = 0.05;       // metres
  double backdrop_distance = 3.0;  // metres from the wall to the outside view
  std::string material;            // the outside backdrop (kind kOutdoor usually)
  std::string frame_material;
};

struct Desk {
  enum class Style { kLegs, kPanels };  // four legs / two side panels + back
  std::string name;
  Eigen::Vector2d center{0.0, 0.0};  // metres
  double yaw = 0.0;                  // radians; local x = width direction
  double width = 1.2;                // metres along local x
  double depth = 0.6;                // metres along local y
  double height = 0.75;              // metres, top surface
  double top_thickness = 0.03;       // metres
  Style style = Style::kLegs;
  std::string material;
};

// A mesh file placed in the world (OBJ, PLY, glTF, ... through assimp).
struct Prop {
  std::string name;
  std::string mesh_path;              // absolute path
  std::string mesh_where;             // "<file>:<line>:<col>" of `mesh`, for load-time errors
  Eigen::Vector3d position{0, 0, 0};  // metres, of the mesh origin
  double yaw = 0.0;                   // radians about world z
  Eigen::Vector3d scale{1, 1, 1};     // per-axis scale of the mesh
  bool z_up = true;                   // false: the file is y-up (glTF) and is
                                      // rotated to z-up first
  std::string material;               // empty: use the file's diffuse colours
};

struct Light {
  enum class Type { kPoint, kDirectional };
  Type type = Type::kPoint;
  Eigen::Vector3d position{0, 0, 2.4};    // metres (point lights)
  Eigen::Vector3d direction{0, 0, -1};    // unit, travel direction (directional)
  Eigen::Vector3d color{1, 1, 1};         // linear RGB
  double intensity = 1.0;                 // point: radiant scale at 1 m
  double range = 10.0;                    // metres, point-light falloff radius
  // Baked lighting only: the light is a sphere of this radius (soft
  // shadows); 0 = a point (hard shadows).
  double radius = 0.0;                    // metres, [0, 2]
  // A ceiling fixture drawn at the light's (x, y), hanging from the
  // ceiling: a box `size` wide, `depth` deep, its bottom face emitting the
  // light's colour * intensity (baked lighting). size 0 = no fixture.
  Eigen::Vector2d fixture_size{0, 0};     // metres, [0, 5] each
  double fixture_depth = 0.04;            // metres, (0, 0.5]
  std::string fixture_material;           // the housing; "" = default
};

struct Lighting {
  // kVertex: today's model, DiffuseLight at the vertices of a 1 m grid, no
  // shadows. kBaked: lightmaps per surface texel baked with a ray tracer
  // (renderer/lightmap_bake.h): soft shadows, diffuse bounces, ambient
  // occlusion, emissive surfaces, glossy reflection of the surroundings;
  // glossy highlights at run time.
  enum class Model { kVertex, kBaked };
  Model model = Model::kVertex;
  double ambient = 0.35;  // ambient term, multiplies albedo
  // kBaked: diffuse bounces ray traced, [1, 16]; `ambient` times the
  // texel's occlusion stands for the bounces after the last one.
  int bounces = 1;
  // Indirect light is not isotropic indoors: the ambient term is scaled by
  // 1 + ambient_anisotropy * dot(normal, ambient_direction), so faces of a
  // corner differ in brightness as they do in real rooms (with isotropic
  // ambient two perpendicular walls can render identically).
  double ambient_anisotropy = 0.25;                  // [0, 1)
  Eigen::Vector3d ambient_direction{0.6, 0.8, 0.0};  // unit
  std::vector<Light> lights;
};

// A named scalar a scenario can override or jitter, used in expressions.
struct Parameter {
  std::string name;
  double value = 0.0;  // default value
  double min = 0.0;    // jitter range; min <= value <= max
  double max = 0.0;
};

struct Floor {
  std::vector<Eigen::Vector2d> polygon;  // building outline, >= 3 points, any
                                         // winding (default: the walls'
                                         // bounding box, counter-clockwise)
  std::string material;
};

struct Ceiling {
  bool enabled = true;
  double height = 2.5;  // metres
  std::string material;
};

struct World {
  std::string name;
  std::string source_path;  // the YAML file it came from, as passed to the
                            // loader ("" if built in code)
  std::vector<Parameter> parameters;   // with overrides already applied
  std::map<std::string, Material> materials;
  std::vector<Wall> walls;
  std::vector<Door> doors;
  std::vector<Window> windows;
  std::vector<Desk> desks;
  std::vector<Prop> props;
  Lighting lighting;
  Floor floor;
  Ceiling ceiling;
  Pose2 start;                          // the named `start` pose
  std::map<std::string, Pose2> poses;   // further named poses

  const Material& MaterialOrDefault(const std::string& name) const;
};

// Geometry helpers shared by the mesh builder, the plan image and the oracle.
// Segment i of a wall runs from points[i] to points[(i + 1) % size].
Eigen::Vector2d SegmentStart(const Wall& wall, int segment);
Eigen::Vector2d SegmentEnd(const Wall& wall, int segment);
double SegmentLength(const Wall& wall, int segment);
// Left normal (direction rotated +90 degrees).
Eigen::Vector2d SegmentLeftNormal(const Wall& wall, int segment);

}  // namespace monofrontier::worlds
