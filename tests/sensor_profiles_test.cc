// The scenario loader's list of sensor profiles (scenarios/ does not link
// the renderer) must be exactly the renderer's.
#include <gtest/gtest.h>

#include "renderer/sensor_model.h"
#include "scenarios/scenario.h"

namespace monofrontier {
namespace {

TEST(SensorProfiles, ScenarioListMatchesRenderer) {
  EXPECT_EQ(scenarios::KnownSensorProfiles(), renderer::SensorProfileNames());
  for (const std::string& name : scenarios::KnownSensorProfiles()) {
    EXPECT_TRUE(renderer::SensorProfileByName(name).ok()) << name;
  }
}

}  // namespace
}  // namespace monofrontier
