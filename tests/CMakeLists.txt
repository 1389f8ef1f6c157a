find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests without OpenGL.
file(GLOB UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(FILTER UNIT_TEST_SOURCES EXCLUDE REGEX "_gl_test\\.cc$")
add_executable(monofrontier_tests test_main.cc ${UNIT_TEST_SOURCES})
target_link_libraries(monofrontier_tests PRIVATE
  monofrontier::core monofrontier::worlds monofrontier::scenarios monofrontier::oracle
  monofrontier::dataset monofrontier::detector monofrontier::scoring monofrontier::training monofrontier::baseline
  monofrontier::report monofrontier::harness monofrontier::commands
  GTest::gtest GTest::gmock ${OpenCV_LIBS} yaml-cpp assimp::assimp)
target_compile_definitions(monofrontier_tests PRIVATE
  MF_SOURCE_DIR="${CMAKE_SOURCE_DIR}" MF_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(monofrontier_tests DISCOVERY_TIMEOUT 60)

# Tests that make a GL context (*_gl_test.cc), kept apart (DESIGN §8.7).
file(GLOB GL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_gl_test.cc)
if(GL_TEST_SOURCES)
  add_executable(monofrontier_gl_tests test_main.cc ${GL_TEST_SOURCES})
  target_link_libraries(monofrontier_gl_tests PRIVATE
    monofrontier::core monofrontier::worlds monofrontier::renderer monofrontier::scenarios
    monofrontier::oracle monofrontier::dataset monofrontier::detector monofrontier::scoring monofrontier::training
    monofrontier::baseline monofrontier::report monofrontier::harness
    monofrontier::commands GTest::gtest GTest::gmock ${OpenCV_LIBS})
  target_compile_definitions(monofrontier_gl_tests PRIVATE
    MF_SOURCE_DIR="${CMAKE_SOURCE_DIR}" MF_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(monofrontier_gl_tests DISCOVERY_TIMEOUT 60)
endif()
