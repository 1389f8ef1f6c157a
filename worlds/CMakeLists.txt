# World model, YAML loader, mesh building, plan images and mesh export.
# No OpenGL here.
file(GLOB WORLDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(monofrontier_worlds ${WORLDS_SOURCES})
add_library(monofrontier::worlds ALIAS monofrontier_worlds)
target_link_libraries(monofrontier_worlds
  PUBLIC monofrontier::core Eigen3::Eigen opencv_core
  PRIVATE yaml-cpp assimp::assimp opencv_imgproc opencv_imgcodecs)
