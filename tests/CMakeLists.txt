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

# The example external detector (examples/lsd_frontier.py, Debian's python3
# with python3-numpy and python3-opencv) scored on the ci suite through
# `suite --external`, held to its bounds (exit status 3 otherwise), with the
# JUnit file a CI job would publish (DESIGN §5.9).
find_program(MF_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME example_external_detector_ci
  COMMAND monofrontier suite ${CMAKE_SOURCE_DIR}/scenarios/ci.yaml --methods ""
    --external "lsd_floor='${MF_DEBIAN_PYTHON3}' '${CMAKE_SOURCE_DIR}/examples/lsd_frontier.py' --dataset {dataset} --out {out}"
    --bounds ${CMAKE_SOURCE_DIR}/examples/lsd_frontier_bounds.yaml
    --junit ${CMAKE_BINARY_DIR}/example_ci/junit.xml
    --out ${CMAKE_BINARY_DIR}/example_ci --jobs 2 --quiet --no-reports --overlays 0)

# The installed C++ package (cmake/install.cmake): `cmake --install` into
# the build folder, an out-of-tree consumer built with
# find_package(monofrontier) linking monofrontier::detector alone, checked
# to link and load no OpenGL library of its own, and run (DESIGN §1.1). Not
# under the sanitizers: the installed libraries would be instrumented and
# the consumer not.
if(NOT MONOFRONTIER_SANITIZE)
  add_test(NAME package_consumer_detector
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
      -DWORK=${CMAKE_BINARY_DIR}/package_consumer
      -DMODEL=${CMAKE_SOURCE_DIR}/detector/models/default.yaml
      -P ${CMAKE_SOURCE_DIR}/tests/package_consumer/run.cmake)
endif()
