#pragma once

// A scenario: one simulated run. It names a world (with parameter overrides
// and seeded jitter), the camera, its mount on the robot, the sensor
// profile, the odometry noise, the frame rate, a seed and a trajectory.
// Format reference: scenarios/README.md.
//
// LoadScenario() parses and validates the YAML (structure, types, unknown
// keys, value ranges); ResolveScenario() opens the world, draws the jitter,
// selects the target edge, computes the trajectory, samples it at fps and
// collision-checks it. Every user error reads
//   "<file>:<line>:<column>: <field path>: <what is wrong and expected>"
// (the world loader's style, worlds/yaml_fields.h).
//
// Frames and units: DESIGN §3. Metres, seconds, radians in the structs;
// YAML fields named *_deg are degrees and are converted on load.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/status.h"
#include "scenarios/odometry.h"
#include "scenarios/trajectory.h"
#include "worlds/vertical_edges.h"
#include "worlds/world.h"

namespace YAML {
class Node;
}  // namespace YAML

namespace monofrontier::scenarios {

// The paper's table row a scenario belongs to (DESIGN §5 "Cells"): the kind
// of frontier its target edge stands for; kNone for non-frontier scenes
// (closed doors, windows, ...).
enum class FrontierType { kCorridor, kDoor, kDesk, kNone };
const char* FrontierTypeName(FrontierType type);  // "corridor", "door", "desk", "none"
const std::vector<std::string>& FrontierTypeNames();

// Sensor profile names a scenario may use. Kept in step with
// renderer::SensorProfileNames() (the scenarios library does not link the
// renderer).
// {"ideal", "kinect_v1", "kinect_v1_motion_blur", "low_light"}; equality is
// tested in tests/sensor_profiles_test.cc.
const std::vector<std::string>& KnownSensorProfiles();

// Which candidate edge (worlds::CandidateVerticalEdges(world, mount.height))
// an approach targets. Either `edge` (an id), or filters: `kind` and/or
// `owner`, then `near` picks the candidate nearest to a point. Without
// `near`, the filters must leave exactly one candidate.
struct EdgeSelector {
  int edge = -1;                   // candidate id; -1: select by the filters
  std::string kind;                // "" = any kind ("wall_end", "door_jamb", ...)
  std::string owner;               // "" = any; "walls[2]" or the element's name
  std::optional<Eigen::Vector2d> near;  // metres, world plan point
};

// The approach primitive (DESIGN §5; geometry in scenarios/trajectory.h).
struct ApproachSpec {
  EdgeSelector target;
  double angle = 0.0;             // radians (YAML angle_deg), in [-80, 80] deg,
                                  // default 0: between heading and the face,
                                  // > 0 closes in on the face plane
  double distance = 2.0;          // metres, initial camera-to-edge distance on
                                  // the floor, > 0, default 2
  double speed = 0.3;             // m/s, cruise speed, > 0, default 0.3
  double accel = 0.5;             // m/s^2, acceleration limit, > 0, default 0.5
  double stop_distance = 0.6;     // metres, stop when the camera is this close
                                  // to the edge, >= 0 and < distance, default 0.6
  double lateral_offset = 0.7;    // metres, the aim point's distance from the
                                  // face plane on the free side, >= 0 and
                                  // < distance, default 0.7
  std::optional<double> along;    // radians (YAML along_deg), world direction
                                  // of the face to drive along (the face whose
                                  // direction is nearest, within 45 deg);
                                  // unset: the first face that works
};

// One waypoint segment. Every segment starts and ends at rest.
struct WaypointSegment {
  enum class Kind { kStraight, kArc, kTurn, kWait };
  Kind kind = Kind::kWait;
  double distance = 0.0;   // straight: metres, < 0 drives backwards
  double radius = 0.0;     // arc: metres, > 0
  double angle = 0.0;      // arc, turn: radians (YAML degrees), > 0 = left
  double duration = 0.0;   // wait: seconds, >= 0
  double speed = 0.3;      // straight, arc: m/s, > 0, default 0.3
  double accel = 0.5;      // straight, arc: m/s^2, > 0, default 0.5
  double rate = 30.0 * M_PI / 180.0;           // turn: rad/s (YAML rate_deg), > 0,
                                               // default 30 deg/s
  double angular_accel = 60.0 * M_PI / 180.0;  // turn: rad/s^2 (YAML accel_deg),
                                               // > 0, default 60 deg/s^2
};

struct WaypointSpec {
  // Start pose: a named world pose ("start" = the world's start pose, or a
  // key of its `poses`), or, when start_pose is empty, `start`.
  std::string start_pose = "start";
  Pose2 start;
  std::vector<WaypointSegment> segments;  // >= 1
};

struct TrajectorySpec {
  enum class Kind { kApproach, kWaypoints };
  Kind kind = Kind::kApproach;
  ApproachSpec approach;    // kind == kApproach
  WaypointSpec waypoints;   // kind == kWaypoints
};

// A jitter range of one world parameter.
struct JitterRange {
  bool declared = false;  // true: the parameter's declared [min, max]
  double lo = 0.0;        // else [lo, hi], inside the declared range
  double hi = 0.0;
};

struct Scenario {
  std::string name;          // required, non-empty
  std::string source_path;   // the file it came from ("" if built in code)
  std::string world;         // world file; relative paths are relative to the
                             // scenario file (stored joined with its directory)
  std::map<std::string, double> set;           // parameter overrides
  bool jitter_all = false;   // `jitter: true`: every parameter not in `set`
                             // over its declared range
  std::map<std::string, JitterRange> jitter;   // per-parameter jitter
  FrontierType frontier_type = FrontierType::kNone;  // default none
  uint64_t seed = 0;         // >= 0 (YAML up to 1e9), default 0
  double fps = 30.0;         // frames per second, (0, 1000], default 30
  CameraIntrinsics camera;   // default Kinect v1 RGB (DESIGN §3)
  CameraMount mount;         // default TurtleBot 1 (height 0.30, radius 0.18)
  double robot_height = 0.45;  // metres, obstacles up to here block, > 0
  std::string sensor = "ideal";  // a KnownSensorProfiles() name, default ideal
  OdometryNoise odometry;    // default: OdometryNoise's defaults; all zero =
                             // `odometry: perfect`
  TrajectorySpec trajectory;

  // Where each field was given: field path ("trajectory",
  // "trajectory.approach.speed", "set.corridor_width", ...) to
  // "<file>:<line>:<column>". Filled by the loader; messages about fields
  // without an entry name the closest recorded parent, else no position.
  std::map<std::string, std::string> positions;

  // Validates every value range (nested camera, mount, odometry, trajectory
  // included). Errors are "<position>: <field path>: <message>".
  Status Check() const;
  // "<position>: " of `field` (or of its nearest recorded parent), or "".
  std::string Where(const std::string& field) const;
};

// Loads a scenario file. A `resolved:` section (written by
// ResolvedScenarioYaml) is accepted and ignored.
Result<Scenario> LoadScenario(const std::string& path);
// Same, from text; `path` is used in messages and to resolve `world`.
Result<Scenario> LoadScenarioFromString(const std::string& yaml, const std::string& path);
// Same, from a parsed document (the suite expander builds these). Never
// throws; nodes are only read through const references.
Result<Scenario> LoadScenarioFromNode(const YAML::Node& root, const std::string& path);

// A scenario with everything computed.
struct ResolvedScenario {
  Scenario scenario;
  worlds::World world;            // loaded with parameters_used
  Trajectory trajectory;          // the continuous path (PoseAt for sub-frame times)
  std::vector<TimedPose> poses;   // ground-truth base poses at fps, frame 0 at t = 0
  std::optional<worlds::VerticalEdge> target;  // the approach's target edge
  double approach_angle_rad = 0.0;  // heading vs. the target's face (NaN without target)
  double initial_distance_m = 0.0;  // camera-to-edge on the floor at frame 0 (NaN
                                    // without target)
  std::map<std::string, double> parameters_used;  // every world parameter's value
  std::map<std::string, std::pair<double, double>> jitter_ranges;  // drawn from
  std::optional<ApproachFace> approach_face;  // the face driven along
  std::string stop_reason;  // "stop_distance", "closest_approach", "obstacle"
                            // (stopped short of a collision) or "" (waypoints)
};

// The most frames one run may have (DESIGN §8.3): about 55 minutes at 30 fps.
constexpr long long kDefaultMaxFramesPerRun = 100000;

// Loads the world with `set` and the jitter drawn from the seed, computes
// and collision-checks the trajectory. Deterministic: the same scenario
// gives the same result, bit for bit. Calls scenario.Check() first. A
// trajectory of more than `max_frames` frames (a speed of 1e-6 m/s) is an
// error found before any pose is sampled.
Result<ResolvedScenario> ResolveScenario(const Scenario& scenario,
                                         long long max_frames = kDefaultMaxFramesPerRun);

// The fully resolved scenario as YAML: every default filled in, `set`
// holding every parameter's value (jitter drawn), the target as an edge id
// and its face as along_deg, and a `resolved:` record (program version,
// source file, jitter ranges, target edge, start pose, frames). Loading it
// with LoadScenarioFromString and resolving gives the same poses (to 1e-9).
std::string ResolvedScenarioYaml(const ResolvedScenario& resolved,
                                 const std::string& program_version);

// A seed for one named random stream of a run ("jitter/corridor_width",
// "odometry", "sensor", "textures", ...): splitmix64 of the seed xor the
// FNV-1a hash of the name. Streams are independent of each other and of
// their order of use.
uint64_t DeriveSeed(uint64_t seed, const std::string& stream);

}  // namespace monofrontier::scenarios
