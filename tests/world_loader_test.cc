#include "worlds/world_loader.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace monofrontier::worlds {
namespace {

using ::monofrontier::testing::SourcePath;
using ::monofrontier::testing::TempDir;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTolerance = 1e-12;  // metres/radians; a few flops from the YAML text

// The error message of loading `yaml` as "test.yaml", or "<loaded>".
std::string LoadError(const std::string& yaml, const WorldLoadOptions& options = {}) {
  Result<World> result = LoadWorldFromString(yaml, "test.yaml", options);
  return result.ok() ? "<loaded>" : result.error().message;
}

World LoadOk(const std::string& yaml, const WorldLoadOptions& options = {}) {
  Result<World> result = LoadWorldFromString(yaml, "test.yaml", options);
  EXPECT_TRUE(result.ok()) << result.error().message;
  return result.ok() ? *result : World{};
}

World LoadCanonical(const std::string& name, const WorldLoadOptions& options = {}) {
  Result<World> result = LoadWorld(SourcePath("worlds/" + name), options);
  EXPECT_TRUE(result.ok()) << result.error().message;
  return result.ok() ? *result : World{};
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A valid 4 x 3 m closed room; lines 1-8. Tests append sections from line 9.
const std::string kRoom =
    "name: t\n"
    "materials:\n"
    "  paint: {kind: painted}\n"
    "walls:\n"
    "  - name: box\n"
    "    points: [[0, 0], [4, 0], [4, 3], [0, 3]]\n"
    "    closed: true\n"
    "start: {x: 1, y: 1}\n";

// Distance from p to segment ab.
double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Clearance of a pose from every wall surface (centreline minus half thickness).
double WallClearance(const World& world, const Pose2& pose) {
  double clearance = 1e9;
  for (const Wall& wall : world.walls) {
    for (int s = 0; s < wall.NumSegments(); ++s) {
      clearance = std::min(clearance, SegmentDistance({pose.x, pose.y}, SegmentStart(wall, s),
                                                      SegmentEnd(wall, s)) -
                                          wall.thickness / 2);
    }
  }
  return clearance;
}

// ---- canonical worlds ------------------------------------------------------

class CanonicalWorld : public ::testing::TestWithParam<const char*> {};

TEST_P(CanonicalWorld, LoadsWithStartClearOfWalls) {
  const World world = LoadCanonical(GetParam());
  ASSERT_FALSE(world.name.empty());
  EXPECT_EQ(world.name + ".yaml", GetParam());
  EXPECT_EQ(world.source_path, SourcePath(std::string("worlds/") + GetParam()));
  EXPECT_GE(WallClearance(world, world.start), 0.3);
  for (const auto& [name, pose] : world.poses) {
    EXPECT_GE(WallClearance(world, pose), 0.3) << name;
  }
  for (const Wall& wall : world.walls) {
    EXPECT_DOUBLE_EQ(wall.height, 2.5) << wall.name;
    EXPECT_GE(wall.thickness, 0.1) << wall.name;
    EXPECT_LE(wall.thickness, 0.2) << wall.name;
  }
  EXPECT_FALSE(world.parameters.empty());
  EXPECT_FALSE(world.lighting.lights.empty());
  EXPECT_GT(world.lighting.ambient, 0.0);
  EXPECT_EQ(world.lighting.bounces, 1);  // the default: one bounce plus the ambient term
  // Non-frontier vertical edges: every canonical world has a closed door.
  bool has_closed_door = false;
  for (const Door& door : world.doors) has_closed_door = has_closed_door || door.open == 0.0;
  EXPECT_TRUE(has_closed_door);
}

INSTANTIATE_TEST_SUITE_P(LoadWorld, CanonicalWorld,
                         ::testing::Values("corridor_t.yaml", "corridor_l.yaml", "door_open.yaml",
                                           "door_closed.yaml", "desk.yaml", "window.yaml",
                                           "office.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

TEST(LoadWorld, CorridorT) {
  const World world = LoadCanonical("corridor_t.yaml");
  ASSERT_EQ(world.walls.size(), 4u);
  EXPECT_EQ(world.walls[2].name, "branch");
  // points[1] = [main_length / 2 + branch_width / 2, corridor_width + branch_length]
  EXPECT_NEAR(world.walls[2].points[1].x(), 6.9, kTolerance);
  EXPECT_NEAR(world.walls[2].points[1].y(), 8.0, kTolerance);
  EXPECT_EQ(world.floor.polygon.size(), 8u);
  EXPECT_EQ(world.doors.size(), 1u);
  EXPECT_NEAR(world.start.y, 1.0, kTolerance);
  EXPECT_EQ(world.poses.count("junction"), 1u);
  EXPECT_NEAR(world.poses.at("junction").yaw, kPi / 2, kTolerance);
}

TEST(LoadWorld, CorridorL) {
  const World world = LoadCanonical("corridor_l.yaml");
  ASSERT_EQ(world.walls.size(), 5u);
  EXPECT_NEAR(world.walls[2].points[1].x(), 10.0 - 1.8, kTolerance);
  EXPECT_NEAR(world.walls[2].points[1].y(), 1.8, kTolerance);
  ASSERT_EQ(world.doors.size(), 1u);
  EXPECT_EQ(world.doors[0].at.wall, 1);
  EXPECT_EQ(world.doors[0].at.segment, 1);
  EXPECT_NEAR(world.doors[0].at.offset, 4.0, kTolerance);
  EXPECT_EQ(world.doors[0].hinge, Door::Hinge::kEnd);
}

TEST(LoadWorld, DoorOpen) {
  const World world = LoadCanonical("door_open.yaml");
  ASSERT_EQ(world.doors.size(), 2u);
  const Door& door = world.doors[0];
  EXPECT_EQ(door.name, "office_door");
  EXPECT_EQ(door.at.wall, 1);
  EXPECT_NEAR(door.open, kPi / 2, kTolerance);
  EXPECT_NEAR(door.at.offset, 5.5, kTolerance);
  EXPECT_NEAR(door.at.width, 0.9, kTolerance);
  EXPECT_NEAR(door.height, 2.05, kTolerance);
  EXPECT_EQ(door.swing, Door::Swing::kLeft);
  EXPECT_EQ(door.material, "door_wood");
  EXPECT_EQ(door.frame_material, "frame_paint");
  EXPECT_NEAR(world.start.x, 5.5, kTolerance);
  EXPECT_NEAR(world.start.y, 0.6, kTolerance);
  EXPECT_NEAR(world.start.yaw, kPi / 2, kTolerance);
  EXPECT_TRUE(world.ceiling.enabled);
  EXPECT_DOUBLE_EQ(world.ceiling.height, 2.5);  // default: highest wall
  EXPECT_EQ(world.materials.at("door_wood").kind, Material::Kind::kWood);
}

TEST(LoadWorld, DoorClosed) {
  const World world = LoadCanonical("door_closed.yaml");
  ASSERT_EQ(world.doors.size(), 2u);
  EXPECT_EQ(world.doors[0].name, "office_door");
  EXPECT_EQ(world.doors[0].open, 0.0);
  EXPECT_EQ(world.walls.size(), 5u);
}

TEST(LoadWorld, Desk) {
  const World world = LoadCanonical("desk.yaml");
  ASSERT_EQ(world.desks.size(), 3u);
  EXPECT_NEAR(world.desks[0].center.x(), 2.5, kTolerance);
  EXPECT_NEAR(world.desks[0].center.y(), 2.5, kTolerance);
  EXPECT_EQ(world.desks[1].style, Desk::Style::kPanels);
  EXPECT_NEAR(world.desks[2].yaw, kPi / 2, kTolerance);
  EXPECT_NEAR(world.desks[2].height, 0.75, kTolerance);  // default
  // Default floor polygon: bounding box of the wall points, counter-clockwise.
  ASSERT_EQ(world.floor.polygon.size(), 4u);
  EXPECT_EQ(world.floor.polygon[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(world.floor.polygon[2], Eigen::Vector2d(8, 6));
  EXPECT_EQ(world.materials.at("carpet_grey").kind, Material::Kind::kCarpet);
}

TEST(LoadWorld, Window) {
  const World world = LoadCanonical("window.yaml");
  ASSERT_EQ(world.windows.size(), 3u);
  EXPECT_NEAR(world.windows[0].at.offset, 2.5, kTolerance);
  EXPECT_NEAR(world.windows[2].at.offset, 9.5, kTolerance);
  EXPECT_NEAR(world.windows[1].sill, 0.9, kTolerance);
  EXPECT_EQ(world.materials.at(world.windows[1].material).kind, Material::Kind::kOutdoor);
  ASSERT_EQ(world.lighting.lights.size(), 3u);
  const Light& sun = world.lighting.lights[2];
  EXPECT_EQ(sun.type, Light::Type::kDirectional);
  EXPECT_NEAR(sun.direction.norm(), 1.0, kTolerance);
  EXPECT_LT(sun.direction.z(), 0.0);
  EXPECT_NEAR(world.start.yaw, -20 * kPi / 180, kTolerance);
}

TEST(LoadWorld, Office) {
  const World world = LoadCanonical("office.yaml");
  EXPECT_EQ(world.walls.size(), 6u);
  EXPECT_EQ(world.doors.size(), 5u);
  EXPECT_EQ(world.windows.size(), 5u);
  EXPECT_EQ(world.desks.size(), 5u);
  ASSERT_EQ(world.props.size(), 3u);
  EXPECT_TRUE(world.walls[0].closed);
  EXPECT_NEAR(world.walls[0].points[2].y(), 10.0, kTolerance);  // 2 * room_depth + corridor_width
  EXPECT_NEAR(world.doors[1].open, 80 * kPi / 180, kTolerance);
  EXPECT_EQ(world.props[0].mesh_path, SourcePath("worlds/meshes/cabinet.obj"));
  EXPECT_EQ(world.props[1].mesh_path, SourcePath("worlds/meshes/bin.ply"));
  EXPECT_EQ(world.props[1].scale, Eigen::Vector3d(1, 1, 1.2));
  EXPECT_EQ(world.props[2].mesh_path, SourcePath("worlds/meshes/plant.gltf"));
  EXPECT_FALSE(world.props[2].z_up);
  EXPECT_NEAR(world.props[2].yaw, kPi / 6, kTolerance);
  const Material& poster = world.materials.at("poster_wall");
  EXPECT_EQ(poster.kind, Material::Kind::kImage);
  EXPECT_EQ(poster.image_path, SourcePath("worlds/textures/poster.png"));
  ASSERT_EQ(world.floor.polygon.size(), 4u);
  EXPECT_EQ(world.floor.polygon[2], Eigen::Vector2d(16, 10));
}

TEST(LoadWorld, ReadmeExampleLoads) {
  std::ifstream readme(SourcePath("worlds/README.md"));
  std::stringstream text;
  text << readme.rdbuf();
  const std::string markdown = text.str();
  const size_t begin = markdown.find("```yaml\n");
  ASSERT_NE(begin, std::string::npos);
  const size_t end = markdown.find("```\n", begin + 8);
  ASSERT_NE(end, std::string::npos);
  // Resolved against worlds/, where the example's meshes and textures live.
  Result<World> world = LoadWorldFromString(markdown.substr(begin + 8, end - begin - 8),
                                            SourcePath("worlds/README_example.yaml"));
  ASSERT_TRUE(world.ok()) << world.error().message;
  EXPECT_EQ(world->name, "door_open");
  EXPECT_EQ(world->doors.size(), 1u);
  EXPECT_EQ(world->props.size(), 2u);
  EXPECT_NEAR(world->doors[0].open, kPi / 2, kTolerance);
}

// ---- parameters and overrides ---------------------------------------------

TEST(LoadWorld, ParameterOverrideChangesGeometry) {
  WorldLoadOptions options;
  options.parameter_overrides = {{"corridor_width", 2.4}, {"door_angle_deg", 60}};
  const World world = LoadCanonical("door_open.yaml", options);
  ASSERT_EQ(world.walls.size(), 5u);
  EXPECT_NEAR(world.walls[1].points[0].y(), 2.4, kTolerance);
  EXPECT_NEAR(world.doors[0].open, kPi / 3, kTolerance);
  ASSERT_EQ(world.parameters.size(), 4u);
  EXPECT_EQ(world.parameters[0].name, "corridor_width");
  EXPECT_EQ(world.parameters[0].value, 2.4);
  EXPECT_EQ(world.parameters[0].min, 1.8);
  EXPECT_EQ(world.parameters[0].max, 2.4);
  EXPECT_NEAR(world.poses.at("in_office").y, 2.4 + 2.0, kTolerance);
}

TEST(LoadWorld, ParameterOverrideUnknownName) {
  WorldLoadOptions options;
  options.parameter_overrides = {{"corridr_width", 2.0}};
  Result<World> result = LoadWorld(SourcePath("worlds/door_open.yaml"), options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message,
            SourcePath("worlds/door_open.yaml") +
                ": parameter override 'corridr_width': unknown parameter (did you mean "
                "'corridor_width'?)");
  options.parameter_overrides = {{"zzz", 2.0}};
  EXPECT_EQ(LoadError(kRoom, options),
            "test.yaml: parameter override 'zzz': unknown parameter (the world has no "
            "parameters)");
}

TEST(LoadWorld, ParameterOverrideOutOfRange) {
  const std::string yaml = kRoom +
                           "parameters:\n"
                           "  door_angle_deg: {value: 90, min: 60, max: 110}\n";
  WorldLoadOptions options;
  options.parameter_overrides = {{"door_angle_deg", 120}};
  EXPECT_EQ(LoadError(yaml, options),
            "test.yaml:10:3: parameter override 'door_angle_deg': must be in [60, 110], got 120");
  options.parameter_overrides = {{"door_angle_deg", std::nan("")}};
  EXPECT_EQ(LoadError(yaml, options),
            "test.yaml:10:3: parameter override 'door_angle_deg': must be a finite number, got "
            "nan");
  options.parameter_overrides = {{"door_angle_deg", 60}};
  EXPECT_EQ(LoadError(yaml, options), "<loaded>");
}

TEST(LoadWorld, ParameterErrors) {
  EXPECT_EQ(LoadError(kRoom +
                      "parameters:\n"
                      "  w: {value: w2}\n"),
            "test.yaml:10:14: parameters.w.value: must be a plain number (no expressions here), "
            "got 'w2'");
  EXPECT_EQ(LoadError(kRoom +
                      "parameters:\n"
                      "  w: {value: 3, min: 1, max: 2}\n"),
            "test.yaml:10:14: parameters.w.value: must be in [1, 2], got 3 (min, max)");
  EXPECT_EQ(LoadError(kRoom +
                      "parameters:\n"
                      "  w: {value: 1.5, min: 2, max: 1}\n"),
            "test.yaml:10:32: parameters.w.max: must be >= min (2), got 1");
  EXPECT_EQ(LoadError(kRoom +
                      "parameters:\n"
                      "  2w: {value: 1}\n"),
            "test.yaml:10:3: parameters.2w: a parameter name must be a letter or '_' followed "
            "by letters, digits or '_'");
  EXPECT_EQ(LoadError(kRoom +
                      "parameters:\n"
                      "  w: {min: 1}\n"),
            "test.yaml:10:6: parameters.w.value: missing (required)");
  EXPECT_EQ(LoadError(kRoom +
                      "parameters:\n"
                      "  w: 2.0\n"),
            "test.yaml:10:6: parameters.w: must be a map, got '2.0'");
}

TEST(LoadWorld, ExpressionsUseParameters) {
  const World world = LoadOk(
      "name: t\n"
      "parameters:\n"
      "  w: {value: 2.0, min: 1.0, max: 3.0}\n"
      "walls:\n"
      "  - points: [[0, 0], [\"2 * w\", 0], [\"max(w, 5)\", \"-w / 4 + abs(-3)\"]]\n"
      "start: {x: w / 2, y: 0.5, yaw_deg: -(w * 45)}\n");
  ASSERT_EQ(world.walls.size(), 1u);
  EXPECT_EQ(world.walls[0].name, "walls[0]");
  EXPECT_NEAR(world.walls[0].points[1].x(), 4.0, kTolerance);
  EXPECT_NEAR(world.walls[0].points[2].x(), 5.0, kTolerance);
  EXPECT_NEAR(world.walls[0].points[2].y(), 2.5, kTolerance);
  EXPECT_NEAR(world.start.x, 1.0, kTolerance);
  EXPECT_NEAR(world.start.yaw, -kPi / 2, kTolerance);
}

// ---- file errors -----------------------------------------------------------

TEST(LoadWorld, UnreadableFile) {
  EXPECT_EQ(LoadWorld("/nonexistent/dir/world.yaml").error().message,
            "cannot read /nonexistent/dir/world.yaml: No such file or directory");
  TempDir dir;
  EXPECT_EQ(LoadWorld(dir.path()).error().message,
            "cannot read " + dir.path() + ": Is a directory");
}

TEST(LoadWorld, SyntaxError) {
  EXPECT_EQ(LoadError("name: t\n"
                      "walls: [[0, 0]\n"),
            "test.yaml:3:1: YAML syntax error: end of sequence flow not found");
  EXPECT_EQ(LoadError("name: t\n"
                      "  bad: indentation\n"),
            "test.yaml:2:6: YAML syntax error: illegal map value");
}

TEST(LoadWorld, MultipleDocuments) {
  EXPECT_EQ(LoadError(kRoom + "---\nname: u\n"),
            "test.yaml:10:1: more than one YAML document (a world file holds exactly one)");
}

// ---- key errors ------------------------------------------------------------

TEST(LoadWorld, UnknownKey) {
  EXPECT_EQ(LoadError(kRoom +
                      "doors:\n"
                      "  - wall: box\n"
                      "    offset: 2.0\n"
                      "    widht: 0.9\n"),
            "test.yaml:12:5: doors[0].widht: unknown key (did you mean 'width'?)");
  EXPECT_EQ(LoadError(kRoom + "colour: red\n"),
            "test.yaml:9:1: colour: unknown key (expected one of: name, parameters, materials, "
            "walls, doors, windows, desks, props, lighting, floor, ceiling, start, poses, skirting, "
            "architrave)");
  EXPECT_EQ(LoadError(kRoom + "wals: []\n"), "test.yaml:9:1: wals: unknown key (did you mean 'walls'?)");
  EXPECT_EQ(LoadError(kRoom +
                      "lighting:\n"
                      "  lights:\n"
                      "    - {type: directional, direction: [0, 0, -1], range: 5}\n"),
            "test.yaml:11:50: lighting.lights[0].range: unknown key (expected one of: type, "
            "direction, color, intensity)");
}

TEST(LoadWorld, DuplicateKey) {
  EXPECT_EQ(LoadError(kRoom +
                      "doors:\n"
                      "  - wall: box\n"
                      "    offset: 2.0\n"
                      "    width: 0.9\n"
                      "    width: 1.0\n"),
            "test.yaml:13:5: doors[0].width: duplicate key (first at line 12)");
  EXPECT_EQ(LoadError(kRoom + "name: u\n"), "test.yaml:9:1: name: duplicate key (first at line 1)");
  EXPECT_EQ(LoadError(kRoom +
                      "poses:\n"
                      "  a: {x: 1, y: 1}\n"
                      "  a: {x: 2, y: 1}\n"),
            "test.yaml:11:3: poses.a: duplicate key (first at line 10)");
}

TEST(LoadWorld, MissingRequiredKey) {
  EXPECT_EQ(LoadError("walls: []\n"), "test.yaml:1:1: name: missing (required)");
  EXPECT_EQ(LoadError(kRoom +
                      "doors:\n"
                      "  - segment: 0\n"
                      "    offset: 2.0\n"),
            "test.yaml:10:5: doors[0].wall: missing (required)");
  EXPECT_EQ(LoadError(kRoom +
                      "doors:\n"
                      "  - {wall: box}\n"),
            "test.yaml:10:5: doors[0].offset: missing (required)");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 3]]\n"
                      "start:\n"
                      "  y: 1\n"),
            "test.yaml:5:3: start.x: missing (required)");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 3]]\n"),
            "test.yaml:1:1: start: missing (required)");
  EXPECT_EQ(LoadError("name: t\n"
                      "start:\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 3]]\n"),
            "test.yaml:2:1: start.x: missing (required)");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - closed: true\n"),
            "test.yaml:3:5: walls[0].points: missing (required)");
  EXPECT_EQ(LoadError("name: t\n"
                      "start: {x: 0, y: 0}\n"),
            "test.yaml:1:1: floor: missing (required when there are no walls)");
  EXPECT_EQ(LoadError(kRoom +
                      "materials2: {}\n"),
            "test.yaml:9:1: materials2: unknown key (did you mean 'materials'?)");
}

// ---- value and type errors -------------------------------------------------

TEST(LoadWorld, ValueErrors) {
  const std::string door = kRoom +
                           "doors:\n"
                           "  - wall: box\n"
                           "    offset: 2.0\n";
  EXPECT_EQ(LoadError(door + "    width: -0.9\n"),
            "test.yaml:12:12: doors[0].width: must be in (0, 100], got -0.9");
  EXPECT_EQ(LoadError(door + "    open_deg: 200\n"),
            "test.yaml:12:15: doors[0].open_deg: must be in [0, 180], got 200");
  EXPECT_EQ(LoadError(door + "    open_deg: -5\n"),
            "test.yaml:12:15: doors[0].open_deg: must be in [0, 180], got -5");
  EXPECT_EQ(LoadError(door + "    frame_width: -0.01\n"),
            "test.yaml:12:18: doors[0].frame_width: must be in [0, 10], got -0.01");
  EXPECT_EQ(LoadError(door + "    width: .nan\n"),
            "test.yaml:12:12: doors[0].width: must be a finite number, got '.nan'");
  EXPECT_EQ(LoadError(door + "    width: -.inf\n"),
            "test.yaml:12:12: doors[0].width: must be a finite number, got '-.inf'");
  EXPECT_EQ(LoadError(door + "    width: 1e400\n"),
            "test.yaml:12:12: doors[0].width: must be a finite number, got '1e400'");
  EXPECT_EQ(LoadError(door + "    width: 1e300 * 1e300\n"),
            "test.yaml:12:12: doors[0].width: must be a finite number, got inf from "
            "'1e300 * 1e300'");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [1e308, 0], [0, 1]]\n"),
            "test.yaml:3:23: walls[0].points[1][0]: must be in [-500, 500], got 1e+308");
  EXPECT_EQ(LoadError(kRoom + "lighting: {ambient: -0.1}\n"),
            "test.yaml:9:21: lighting.ambient: must be >= 0, got -0.1");
  EXPECT_EQ(LoadError(kRoom + "lighting: {bounces: 0}\n"),
            "test.yaml:9:21: lighting.bounces: must be an integer in [1, 16], got 0");
  EXPECT_EQ(LoadError(kRoom + "lighting: {bounces: 2.5}\n"),
            "test.yaml:9:21: lighting.bounces: must be an integer, got 2.5");
  EXPECT_EQ(LoadError(kRoom + "ceiling: {height: 0}\n"),
            "test.yaml:9:19: ceiling.height: must be in (0, 100], got 0");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 3]]\n"
                      "    thickness: 0\n"),
            "test.yaml:4:16: walls[0].thickness: must be in (0, 10], got 0");
  EXPECT_EQ(LoadError(kRoom + "name2: x\n"),
            "test.yaml:9:1: name2: unknown key (did you mean 'name'?)");
  EXPECT_EQ(LoadError(kRoom +
                      "desks:\n"
                      "  - center: [1, 1]\n"
                      "    height: 0.7\n"
                      "    top_thickness: 0.8\n"),
            "test.yaml:12:20: desks[0].top_thickness: must be < height (0.7), got 0.8");
  EXPECT_EQ(LoadError(kRoom +
                      "props:\n"
                      "  - mesh: " + SourcePath("worlds/meshes/cabinet.obj") + "\n"
                      "    scale: [1, 0, 1]\n"),
            "test.yaml:11:16: props[0].scale[1]: must be in (0, 100], got 0");
}

TEST(LoadWorld, TypeErrors) {
  const std::string door = kRoom +
                           "doors:\n"
                           "  - wall: box\n"
                           "    offset: 2.0\n";
  EXPECT_EQ(LoadError(door + "    width: abc\n"),
            "test.yaml:12:12: doors[0].width: must be a number or a parameter name, got 'abc' (no "
            "parameter of that name)");
  EXPECT_EQ(LoadError(door + "    width: [1]\n"),
            "test.yaml:12:12: doors[0].width: must be a number, got a list");
  EXPECT_EQ(LoadError(door + "    width:\n"),
            "test.yaml:12:5: doors[0].width: must be a number, got null");
  EXPECT_EQ(LoadError(door + "    hinge: middle\n"),
            "test.yaml:12:12: doors[0].hinge: must be one of: start, end; got 'middle'");
  EXPECT_EQ(LoadError(door + "    segment: 0.5\n"),
            "test.yaml:12:14: doors[0].segment: must be an integer, got 0.5");
  EXPECT_EQ(LoadError(door + "    segment: 1e10\n"),
            "test.yaml:12:14: doors[0].segment: must be an integer in [-1000000000, 1000000000], "
            "got 10000000000");
  EXPECT_EQ(LoadError(door + "    name: [a]\n"),
            "test.yaml:12:11: doors[0].name: must be a string, got a list");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 3, 1]]\n"),
            "test.yaml:3:30: walls[0].points[2]: must be a list of 2 numbers [x, y]");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 3]]\n"
                      "    closed: yes\n"),
            "test.yaml:4:13: walls[0].closed: must be true or false, got 'yes'");
  EXPECT_EQ(LoadError(kRoom + "doors: {wall: box}\n"),
            "test.yaml:9:8: doors: must be a list, got a map");
  EXPECT_EQ(LoadError(kRoom + "lighting: {lights: [{type: spot}]}\n"),
            "test.yaml:9:28: lighting.lights[0].type: must be one of: point, directional; got "
            "'spot'");
  EXPECT_EQ(LoadError(kRoom + "lighting: {lights: [{type: point, color: [1, 1]}]}\n"),
            "test.yaml:9:42: lighting.lights[0].color: must be a list of 3 numbers [r, g, b]");
  EXPECT_EQ(LoadError(kRoom + "lighting: {lights: [{type: directional, direction: [0, 0, 0]}]}\n"),
            "test.yaml:9:52: lighting.lights[0].direction: must not be the zero vector");
  EXPECT_EQ(LoadError("name: [t]\n"), "test.yaml:1:7: name: must be a string, got a list");
  EXPECT_EQ(LoadError("name: ''\n"), "test.yaml:1:7: name: must not be empty");
}

TEST(LoadWorld, ExpressionErrors) {
  const std::string head = "name: t\n"
                           "parameters:\n"
                           "  corridor_width: {value: 2.0}\n"
                           "walls:\n";
  EXPECT_EQ(LoadError(head + "  - points: [[0, 0], [4, 0], [4, corridr_width]]\n"),
            "test.yaml:5:34: walls[0].points[2][1]: unknown parameter 'corridr_width' (did you "
            "mean 'corridor_width'?)");
  EXPECT_EQ(LoadError(head + "  - points: [[0, 0], [4, 0], [4, \"(corridor_width\"]]\n"),
            "test.yaml:5:34: walls[0].points[2][1]: expected ')' at column 16");
  EXPECT_EQ(LoadError(head + "  - points: [[0, 0], [4, 0], [4, 3]]\n"
                             "    height: corridor_width / 0\n"),
            "test.yaml:6:13: walls[0].height: division by zero at column 16");
  EXPECT_EQ(LoadError(head + "  - points: [[0, 0], [4, 0], [4, 3]]\n"
                             "    height: hight + 1\n"),
            "test.yaml:6:13: walls[0].height: unknown parameter 'hight'");
}

// ---- references ------------------------------------------------------------

TEST(LoadWorld, ReferenceErrors) {
  const std::string door = kRoom +
                           "doors:\n"
                           "  - offset: 2.0\n";
  EXPECT_EQ(LoadError(door + "    wall: bx\n"),
            "test.yaml:11:11: doors[0].wall: unknown wall 'bx' (did you mean 'box'?)");
  EXPECT_EQ(LoadError(door + "    wall: 3\n"),
            "test.yaml:11:11: doors[0].wall: wall index 3 out of range [0, 0]");
  EXPECT_EQ(LoadError(door + "    wall: -1\n"),
            "test.yaml:11:11: doors[0].wall: wall index -1 out of range [0, 0]");
  EXPECT_EQ(LoadError(door + "    wall: \"0\"\n"),  // quoted: a name, not an index
            "test.yaml:11:11: doors[0].wall: unknown wall '0'");
  EXPECT_EQ(LoadError(door + "    wall: 0\n"
                             "    material: pant\n"),
            "test.yaml:12:15: doors[0].material: unknown material 'pant' (did you mean "
            "'paint'?)");
  EXPECT_EQ(LoadError(door + "    wall: 0\n"
                             "    frame_material: ''\n"),  // empty: default material
            "<loaded>");
  EXPECT_EQ(LoadError(door + "    wall: 0\n"
                             "    material:\n"),  // null: default material
            "<loaded>");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 3]]\n"
                      "    material: paint\n"),
            "test.yaml:4:15: walls[0].material: unknown material 'paint' (no materials are "
            "defined)");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - {name: a, points: [[0, 0], [4, 0], [4, 3]]}\n"
                      "  - {name: a, points: [[0, 0], [4, 0]]}\n"),
            "test.yaml:4:12: walls[1].name: duplicate wall name 'a' (first at walls[0])");
}

TEST(LoadWorld, MissingMeshAndTexture) {
  TempDir dir;
  const std::string world_path = dir.File("world.yaml");
  const std::string mesh_text = kRoom +
                                "props:\n"
                                "  - mesh: meshes/chair.obj\n";
  WriteFile(world_path, mesh_text);
  EXPECT_EQ(LoadWorld(world_path).error().message,
            world_path + ":10:11: props[0].mesh: file not found: " + dir.File("meshes/chair.obj"));
  std::filesystem::create_directories(dir.File("meshes"));
  WriteFile(dir.File("meshes/chair.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  Result<World> loaded = LoadWorld(world_path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->props[0].mesh_path, dir.File("meshes/chair.obj"));
  EXPECT_EQ(loaded->props[0].name, "props[0]");

  const std::string texture_text =
      "name: t\n"
      "materials:\n"
      "  poster: {kind: image, image: ../textures/poster.png}\n"
      "walls:\n"
      "  - points: [[0, 0], [4, 0], [4, 3]]\n"
      "start: {x: 3, y: 1}\n";
  WriteFile(world_path, texture_text);
  EXPECT_EQ(LoadWorld(world_path).error().message,
            world_path + ":3:32: materials.poster.image: file not found: " +
                std::filesystem::path(dir.path()).parent_path().string() + "/textures/poster.png");
  std::string directory_text = texture_text;
  directory_text.replace(directory_text.find("../textures/poster.png"), 22, "meshes");
  WriteFile(world_path, directory_text);
  EXPECT_EQ(LoadWorld(world_path).error().message,
            world_path + ":3:32: materials.poster.image: not a regular file: " +
                dir.File("meshes"));
}

TEST(LoadWorld, MaterialErrors) {
  const std::string head = "name: t\n"
                           "materials:\n";
  const std::string tail =
      "walls:\n"
      "  - points: [[0, 0], [4, 0], [4, 3]]\n"
      "start: {x: 3, y: 1}\n";
  EXPECT_EQ(LoadError(head + "  m: {kind: image}\n" + tail),
            "test.yaml:3:6: materials.m.image: missing (required for kind 'image')");
  EXPECT_EQ(LoadError(head + "  m: {kind: painted, image: a.png}\n" + tail),
            "test.yaml:3:29: materials.m.image: only allowed with kind 'image'");
  EXPECT_EQ(LoadError(head + "  m: {kind: marble}\n" + tail),
            "test.yaml:3:13: materials.m.kind: must be one of: painted, tiles, wood, carpet, "
            "outdoor, image; got 'marble'");
  EXPECT_EQ(LoadError(head + "  m: {contrast: 1.5}\n" + tail),
            "test.yaml:3:17: materials.m.contrast: must be in [0, 1], got 1.5");
  EXPECT_EQ(LoadError(head + "  m: {scale: 0}\n" + tail),
            "test.yaml:3:14: materials.m.scale: must be > 0, got 0");
  EXPECT_EQ(LoadError(head + "  m: {color: [0.5, 1.2, 0.5]}\n" + tail),
            "test.yaml:3:20: materials.m.color[1]: must be in [0, 1], got 1.2");
  EXPECT_EQ(LoadError(head + "  m: {color2: [0.5, 0.5]}\n" + tail),
            "test.yaml:3:15: materials.m.color2: must be a list of 3 numbers [r, g, b]");
  EXPECT_EQ(LoadError(head + "  m: {kind: tiles, scael: 0.5}\n" + tail),
            "test.yaml:3:20: materials.m.scael: unknown key (did you mean 'scale'?)");
}

// ---- impossible geometry ---------------------------------------------------

TEST(LoadWorld, WallGeometryErrors) {
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 0]]\n"),
            "test.yaml:3:30: walls[0].points[2]: zero-length segment (same as points[1])");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0], [4, 3], [0, 0]]\n"
                      "    closed: true\n"),
            "test.yaml:3:38: walls[0].points[3]: zero-length segment (same as points[0])");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0]]\n"),
            "test.yaml:3:13: walls[0].points: must have at least 2 points, got 1");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0]]\n"
                      "    closed: true\n"),
            "test.yaml:3:13: walls[0].points: a closed wall needs at least 3 points, got 2");
  EXPECT_EQ(LoadError("name: t\n"
                      "walls:\n"
                      "  - points: [[0, 0], [4, 0]]\n"
                      "start: {x: 1, y: 1}\n"),
            "test.yaml:3:3: floor.polygon: the default (bounding box of all wall points) "
            "encloses no area; give floor.polygon");
  EXPECT_EQ(LoadError(kRoom + "floor: {polygon: [[0, 0], [4, 0]]}\n"),
            "test.yaml:9:18: floor.polygon: must have at least 3 points, got 2");
  EXPECT_EQ(LoadError(kRoom + "floor: {polygon: [[0, 0], [4, 0], [8, 0]]}\n"),
            "test.yaml:9:18: floor.polygon: encloses no area");
  EXPECT_EQ(LoadError(kRoom + "poses: {far: {x: 5, y: 1}}\n"),
            "test.yaml:9:14: poses.far: (5.0, 1.0) is outside the floor polygon");
  EXPECT_EQ(LoadError(kRoom + "poses: {start: {x: 1, y: 1}}\n"),
            "test.yaml:9:9: poses.start: the name 'start' is reserved for the top-level start "
            "pose");
}

TEST(LoadWorld, OpeningGeometryErrors) {
  // Segment 0 of "box" runs from (0, 0) to (4, 0); its height is 2.5 m.
  const std::string doors = kRoom + "doors:\n";
  EXPECT_EQ(LoadError(doors + "  - {wall: box, segment: 4, offset: 1}\n"),
            "test.yaml:10:26: doors[0].segment: must be in [0, 3] for walls[0] (4 segments), got 4");
  EXPECT_EQ(LoadError(doors + "  - {wall: box, segment: -1, offset: 1}\n"),
            "test.yaml:10:26: doors[0].segment: must be in [0, 3] for walls[0] (4 segments), got -1");
  EXPECT_EQ(LoadError(doors + "  - {wall: box, offset: 3.6, width: 0.8}\n"),
            "test.yaml:10:5: doors[0]: opening [3.15, 4.05] m does not fit in walls[0] segment 0 "
            "of length 4.0 m");
  EXPECT_EQ(LoadError(doors + "  - {wall: box, offset: 0.45, width: 0.9, frame_width: 0}\n"),
            "<loaded>");  // exactly fits
  EXPECT_EQ(LoadError(doors + "  - {wall: box, segment: 1, offset: 2.6, width: 0.8}\n"),
            "test.yaml:10:5: doors[0]: opening [2.15, 3.05] m does not fit in walls[0] segment 1 "
            "of length 3.0 m");
  EXPECT_EQ(LoadError(doors + "  - {wall: box, offset: 1.0, height: 2.5}\n"),
            "test.yaml:10:38: doors[0].height: door top 2.55 m (height + frame_width) exceeds "
            "walls[0] height 2.5 m");
  EXPECT_EQ(LoadError(doors +
                      "  - {wall: box, offset: 1.0}\n"
                      "windows:\n"
                      "  - {wall: box, offset: 1.8}\n"),
            "test.yaml:12:5: windows[0]: overlaps doors[0] in walls[0] segment 0");
  EXPECT_EQ(LoadError(doors +
                      "  - {wall: box, offset: 1.0}\n"
                      "  - {wall: box, offset: 1.8}\n"),
            "test.yaml:11:5: doors[1]: overlaps doors[0] in walls[0] segment 0");
  EXPECT_EQ(LoadError(doors +
                      "  - {wall: box, offset: 1.0}\n"
                      "  - {wall: box, offset: 2.0, segment: 2}\n"),
            "<loaded>");  // other segment
  EXPECT_EQ(LoadError(doors +
                      "  - {wall: box, offset: 1.0, width: 0.9, frame_width: 0.05}\n"
                      "  - {wall: box, offset: 2.0, width: 0.9, frame_width: 0.05}\n"),
            "<loaded>");  // frames touch at 1.5 m
  const std::string windows = kRoom + "windows:\n";
  EXPECT_EQ(LoadError(windows + "  - {wall: box, offset: 2.0, sill: 1.0, height: 1.5}\n"),
            "test.yaml:10:49: windows[0].height: window top 2.55 m (sill + height + "
            "frame_width) exceeds walls[0] height 2.5 m");
  EXPECT_EQ(LoadError(windows + "  - {wall: box, offset: 2.0, sill: 0.0}\n"),
            "test.yaml:10:36: windows[0].sill: must be >= frame_width (0.05), got 0");
  EXPECT_EQ(LoadError(windows + "  - {wall: box, offset: 2.0, backdrop_distance: 0}\n"),
            "test.yaml:10:49: windows[0].backdrop_distance: must be in (0, 100], got 0");
}

// ---- hostile input ---------------------------------------------------------

TEST(LoadWorld, HostileInputs) {
  EXPECT_EQ(LoadError(""), "test.yaml:1:1: empty document (expected a map with at least 'name' "
                           "and 'start')");
  EXPECT_EQ(LoadError("# only a comment\n"),
            "test.yaml:1:1: empty document (expected a map with at least 'name' and 'start')");
  EXPECT_EQ(LoadError("hello"),
            "test.yaml:1:1: the document must be a map of world keys, got 'hello'");
  EXPECT_EQ(LoadError("- 1\n- 2\n"),
            "test.yaml:1:1: the document must be a map of world keys, got a list");
  EXPECT_EQ(LoadError(std::string(100000, '[') + std::string(100000, ']')),
            "test.yaml:1:1: YAML syntax error: nested too deeply");
  EXPECT_EQ(LoadError("name: " + std::string(100000, '[') + std::string(100000, ']'))
                .substr(0, 12),
            "test.yaml:1:");
  // Binary junk: any error, no crash.
  std::string junk;
  for (int i = 0; i < 4096; ++i) junk += static_cast<char>((i * 7919 + 13) % 256);
  EXPECT_NE(LoadError(junk), "<loaded>");
  EXPECT_NE(LoadError(std::string("name: t\0\xff\xfe", 10)), "<loaded>");
  // Self-referencing alias.
  EXPECT_EQ(LoadError("&a [*a]"), "test.yaml:1:1: the document must be a map of world keys, got a list");
  EXPECT_EQ(LoadError("name: &n t\nwalls: &w [*w]\n"),
            "test.yaml:2:8: walls[0]: must be a map, got a list");
  // A complex key.
  EXPECT_EQ(LoadError("? [a, b]\n: 1\n"),
            "test.yaml:1:3: keys must be plain strings, got a list as a key");
  // Many items.
  std::string many = "name: t\nwalls:\n";
  for (int i = 0; i < 10001; ++i) many += "  - {points: [[0, 0], [1, 0]]}\n";
  EXPECT_EQ(LoadError(many), "test.yaml:3:3: walls: too many items (10001, limit 10000)");
}

TEST(LoadWorld, TotalPointBudget) {
  std::string points = "[";
  // Points 0.01 m apart stay inside the world extent (DESIGN §8.3).
  for (int i = 0; i < 9000; ++i) {
    points += std::string(i ? ", " : "") + "[" + std::to_string(i / 100) + "." +
              std::to_string(i % 100 / 10) + std::to_string(i % 10) + ", 0]";
  }
  points += "]";
  std::string yaml = "name: t\nwalls:\n  - {name: w0, points: &p " + points + "}\n";
  for (int i = 1; i < 12; ++i) yaml += "  - {name: w" + std::to_string(i) + ", points: *p}\n";
  EXPECT_EQ(LoadError(yaml),
            "test.yaml:3:24: walls[11].points: too many points in the world (limit 100000)");
}

}  // namespace
}  // namespace monofrontier::worlds
