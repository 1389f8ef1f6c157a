add_library(monofrontier_core
  camera.cc
  files.cc
  progress.cc
)
add_library(monofrontier::core ALIAS monofrontier_core)
target_link_libraries(monofrontier_core
  PUBLIC Eigen3::Eigen
  PRIVATE ${OpenCV_LIBS})
target_compile_definitions(monofrontier_core PUBLIC
  MONOFRONTIER_VERSION="${PROJECT_VERSION}")
