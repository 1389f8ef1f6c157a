# Reports from a harness output directory (results.json, runs/*/run.json):
# the paper's tables as Markdown and plain text, and one self-contained HTML
# report with plots and per-run pages; and the run folder's pictures the
# harness draws while it scores (run_pictures.h). No OpenGL, no harness.
file(GLOB REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(monofrontier_report ${REPORT_SOURCES})
add_library(monofrontier::report ALIAS monofrontier_report)
target_link_libraries(monofrontier_report
  PUBLIC monofrontier::core monofrontier::scoring monofrontier::dataset monofrontier::detector
         monofrontier::oracle monofrontier::worlds nlohmann_json::nlohmann_json
  PRIVATE opencv_core opencv_imgcodecs opencv_imgproc)
