# Scoring of detector output against the oracle (DESIGN §5): matching now,
# per-track rates and tables with issue 5. No OpenGL.
add_library(monofrontier_scoring matching.cc)
add_library(monofrontier::scoring ALIAS monofrontier_scoring)
target_link_libraries(monofrontier_scoring
  PUBLIC monofrontier::core monofrontier::dataset Eigen3::Eigen)
