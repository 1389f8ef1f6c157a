# Scenarios and suites (YAML), trajectories, odometry model. No OpenGL.
file(GLOB SCENARIOS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(SCENARIOS_SOURCES)
  add_library(monofrontier_scenarios ${SCENARIOS_SOURCES})
  add_library(monofrontier::scenarios ALIAS monofrontier_scenarios)
  target_link_libraries(monofrontier_scenarios
    PUBLIC monofrontier::core monofrontier::worlds Eigen3::Eigen
    PRIVATE yaml-cpp)
endif()
