# The sparse-map baseline of the paper's Section 4 (DESIGN §5.5): PTAM-like
# sparse monocular mapping on the given odometry, a 2-D occupancy grid from
# the map points and Yamauchi frontiers. Like detector/, it runs on real
# footage: images, odometry, intrinsics and mount only; no OpenGL, renderer,
# oracle, scenarios, worlds, dataset or tools (tests/architecture_test.cc:
# Architecture.BaselineIncludesNoSimulationCode, BaselineLinksNoSimulationLibrary).
file(GLOB BASELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(monofrontier_baseline ${BASELINE_SOURCES})
add_library(monofrontier::baseline ALIAS monofrontier_baseline)
target_link_libraries(monofrontier_baseline
  PUBLIC monofrontier::core Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_video opencv_features2d)
