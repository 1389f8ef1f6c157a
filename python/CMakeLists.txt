# The Python module `monofrontier` (pybind11; README "Python"), on top of
# the harness (DESIGN §1.3): Debian's /usr/bin/python3 with python3-numpy.
# `make python` builds it into <build>/python/; PYTHONPATH=<build>/python.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3 (with python3-numpy)")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG REQUIRED)

file(GLOB PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# NO_EXTRAS: no LTO or stripping (the bindings only forward to the libraries).
pybind11_add_module(monofrontier_python MODULE NO_EXTRAS ${PYTHON_SOURCES})
set_target_properties(monofrontier_python PROPERTIES
  OUTPUT_NAME monofrontier
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(monofrontier_python PRIVATE
  monofrontier::core monofrontier::worlds monofrontier::renderer monofrontier::scenarios
  monofrontier::oracle monofrontier::dataset monofrontier::detector monofrontier::scoring
  monofrontier::harness opencv_core opencv_imgproc nlohmann_json::nlohmann_json)

set(MF_PYTHON_ENV
  PYTHONPATH=${CMAKE_BINARY_DIR}/python
  MF_SOURCE_DIR=${CMAKE_SOURCE_DIR}
  MF_BINARY_DIR=${CMAKE_BINARY_DIR}
  MPLBACKEND=Agg)
if(MONOFRONTIER_BUILD_TESTS AND NOT MONOFRONTIER_SANITIZE)
  # pytest (python3-pytest) over python/tests/: every function of the module,
  # error texts word for word. Not under the sanitizers: an instrumented
  # module does not load into an uninstrumented interpreter.
  add_test(NAME python_module_pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module_pytest PROPERTIES ENVIRONMENT "${MF_PYTHON_ENV}")
  # The example: a scenario streamed into arrays, P(frontier) plotted.
  add_test(NAME python_example_stream_scenario
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/examples/stream_scenario.py
      ${CMAKE_SOURCE_DIR}/scenarios/corridor_30deg_2m.yaml
      --frames 30 --out ${CMAKE_BINARY_DIR}/python_example/p_frontier.png)
  set_tests_properties(python_example_stream_scenario PROPERTIES ENVIRONMENT "${MF_PYTHON_ENV}")
endif()
