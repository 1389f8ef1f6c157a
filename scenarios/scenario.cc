#include "scenarios/scenario.h"

#include <exception>

#include "core/files.h"
#include "scenarios/scenario_internal.h"

namespace monofrontier::scenarios {
namespace {

constexpr size_t kMaxFileBytes = 1u << 20;  // 1 MiB of scenario YAML

}  // namespace

// ---------------------------------------------------------------------------
// Public API

const char* FrontierTypeName(FrontierType type) {
  switch (type) {
    case FrontierType::kCorridor: return "corridor";
    case FrontierType::kDoor: return "door";
    case FrontierType::kDesk: return "desk";
    case FrontierType::kNone: return "none";
  }
  return "none";
}

const std::vector<std::string>& FrontierTypeNames() {
  static const std::vector<std::string> kNames = {"corridor", "door", "desk", "none"};
  return kNames;
}

const std::vector<std::string>& KnownSensorProfiles() {
  // Kept equal to renderer::SensorProfileNames() (tested in sensor_profiles_test.cc;
  // this library does not link the renderer).
  static const std::vector<std::string> kNames = {"ideal", "kinect_v1", "kinect_v1_motion_blur",
                                                  "low_light"};
  return kNames;
}

std::string Scenario::Where(const std::string& field) const {
  std::string f = field;
  while (!f.empty()) {
    const auto it = positions.find(f);
    if (it != positions.end()) return it->second + ": ";
    const size_t cut = f.find_last_of(".[");
    if (cut == std::string::npos) break;
    f = f.substr(0, cut);
  }
  return source_path.empty() ? "" : source_path + ": ";
}


Result<Scenario> LoadScenarioFromNode(const YAML::Node& root, const std::string& path) {
  try {
    Result<Scenario> scenario = internal::ParseScenario(root, path);
    if (!scenario.ok()) return scenario;
    MF_RETURN_IF_ERROR(scenario->Check());
    return scenario;
  } catch (const std::exception& e) {
    // The readers never convert through throwing yaml-cpp calls; a last
    // line of defence so a malformed file can never crash the caller.
    return Error{path + ": cannot read the scenario: " + e.what()};
  }
}

Result<Scenario> LoadScenarioFromString(const std::string& yaml, const std::string& path) {
  MF_ASSIGN_OR_RETURN(
      YAML::Node root,
      worlds::yaml_fields::ParseSingleDocument(
          yaml, path, kMaxFileBytes,
          "empty document (expected a map with at least 'name', 'world' and 'trajectory')",
          "more than one YAML document (a scenario file holds exactly one)"));
  return LoadScenarioFromNode(root, path);
}

Result<Scenario> LoadScenario(const std::string& path) {
  MF_ASSIGN_OR_RETURN(std::string text, ReadFile(path, kMaxFileBytes));
  return LoadScenarioFromString(text, path);
}

uint64_t DeriveSeed(uint64_t seed, const std::string& stream) {
  uint64_t hash = 1469598103934665603ull;  // FNV-1a
  for (const char c : stream) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  uint64_t z = (seed ^ hash) + 0x9e3779b97f4a7c15ull;  // splitmix64
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
}  // namespace monofrontier::scenarios
