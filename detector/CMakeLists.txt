# The CRF frontier detector (DESIGN §2). No OpenGL, renderer, oracle or
# scenario dependency: images, odometry, intrinsics and mount only.
# Ceres (libceres-dev): the CRF trainer's GradientProblemSolver.
find_package(Ceres REQUIRED)
file(GLOB DETECTOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(DETECTOR_SOURCES)
  add_library(monofrontier_detector ${DETECTOR_SOURCES})
  add_library(monofrontier::detector ALIAS monofrontier_detector)
  target_link_libraries(monofrontier_detector
    PUBLIC monofrontier::core Eigen3::Eigen opencv_core
    PRIVATE opencv_imgproc opencv_video opencv_optflow opencv_ximgproc yaml-cpp Ceres::ceres)
endif()
