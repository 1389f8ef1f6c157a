# Off-screen OpenGL rendering (OSMesa or EGL surfaceless) of a world.
file(GLOB RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(monofrontier_renderer ${RENDERER_SOURCES})
add_library(monofrontier::renderer ALIAS monofrontier_renderer)
target_link_libraries(monofrontier_renderer
  PUBLIC monofrontier::core monofrontier::worlds opencv_core
  PRIVATE PkgConfig::OSMESA PkgConfig::EGL opencv_imgproc opencv_imgcodecs embree)
