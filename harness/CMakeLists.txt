# The harness (DESIGN §1, §5): scenarios driven through the renderer, the oracle
# and the detectors, scored (scoring/) and reported (report/). Suites run in
# parallel workers with one GL context each, or sharded across machines.
file(GLOB HARNESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(monofrontier_harness ${HARNESS_SOURCES})
add_library(monofrontier::harness ALIAS monofrontier_harness)
target_link_libraries(monofrontier_harness
  PUBLIC monofrontier::core monofrontier::worlds monofrontier::renderer monofrontier::scenarios
         monofrontier::oracle monofrontier::dataset monofrontier::detector monofrontier::scoring
         monofrontier::report monofrontier::baseline monofrontier::training nlohmann_json::nlohmann_json
  PRIVATE ${OpenCV_LIBS})
target_compile_definitions(monofrontier_harness PRIVATE
  MONOFRONTIER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
