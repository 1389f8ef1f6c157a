add_library(monofrontier_core
  camera.cc
  edge_kind.cc
  files.cc
  parallel.cc
  process.cc
  progress.cc
  status.cc
  text.cc
  yaml_fields.cc
)
add_library(monofrontier::core ALIAS monofrontier_core)
find_package(Threads REQUIRED)
target_link_libraries(monofrontier_core
  PUBLIC Eigen3::Eigen yaml-cpp
  PRIVATE ${OpenCV_LIBS} Threads::Threads)
target_compile_definitions(monofrontier_core PUBLIC
  MONOFRONTIER_VERSION="${PROJECT_VERSION}")
