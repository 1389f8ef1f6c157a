# Ground-truth frontier labels from the world geometry (DESIGN §4). No OpenGL.
file(GLOB ORACLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(ORACLE_SOURCES)
  add_library(monofrontier_oracle ${ORACLE_SOURCES})
  add_library(monofrontier::oracle ALIAS monofrontier_oracle)
  target_link_libraries(monofrontier_oracle
    PUBLIC monofrontier::core monofrontier::worlds Eigen3::Eigen opencv_core
    PRIVATE opencv_imgproc)
endif()
