# The TUM RGB-D-style dataset layout: writer and reader. No OpenGL, no
# renderer: the detector reads datasets through this library.
file(GLOB DATASET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(DATASET_SOURCES)
  add_library(monofrontier_dataset ${DATASET_SOURCES})
  add_library(monofrontier::dataset ALIAS monofrontier_dataset)
  target_link_libraries(monofrontier_dataset
    PUBLIC monofrontier::core Eigen3::Eigen opencv_core
    PRIVATE yaml-cpp opencv_imgcodecs nlohmann_json::nlohmann_json)
endif()
