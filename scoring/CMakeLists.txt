# Scoring against the oracle (DESIGN §5): matching, per-track and per-frame
# rates with Wilson intervals, the results.json aggregate, and the metrics of
# the sparse-map baseline. No OpenGL.
file(GLOB SCORING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(monofrontier_scoring ${SCORING_SOURCES})
add_library(monofrontier::scoring ALIAS monofrontier_scoring)
target_link_libraries(monofrontier_scoring
  PUBLIC monofrontier::core monofrontier::dataset monofrontier::oracle monofrontier::detector
         Eigen3::Eigen nlohmann_json::nlohmann_json)
