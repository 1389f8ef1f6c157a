# ctest package_consumer_detector: installs the build tree into
# WORK/install with `cmake --install`, configures and builds
# tests/package_consumer against it (find_package(monofrontier), linking
# monofrontier::detector alone), fails when the link line or the program's
# NEEDED entries name an OpenGL library (OSMesa, EGL, GL, GLX, glapi, gbm)
# or when it loads one that libopencv_core does not load by itself, and
# runs the program. Arguments: -DBUILD_DIR -DSOURCE_DIR -DWORK -DMODEL.
foreach(var BUILD_DIR SOURCE_DIR WORK MODEL)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}${err}" PARENT_SCOPE)
endfunction()

set(gl_pattern "(OSMesa|libEGL|libGL|libOpenGL|glapi|libgbm|-lGL|-lEGL|-lOSMesa)")

# The GL libraries (names) that `ldd` lists for `file`.
function(gl_libraries file out_var)
  run(ldd ${file})
  string(REGEX MATCHALL "[^\n\t ]*(OSMesa|libEGL|libGL|libOpenGL|glapi|libgbm)[^ ]*" libs
         "${run_output}")
  list(REMOVE_DUPLICATES libs)
  set(${out_var} "${libs}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK})
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK}/install)
foreach(f lib/cmake/monofrontier/monofrontierConfig.cmake
          lib/cmake/monofrontier/monofrontierConfigVersion.cmake
          include/monofrontier/detector/detector.h include/monofrontier/core/status.h
          lib/libmonofrontier_detector.a)
  if(NOT EXISTS ${WORK}/install/${f})
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()

run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package_consumer -B ${WORK}/build -G Ninja
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${WORK}/install)
run(${CMAKE_COMMAND} --build ${WORK}/build --verbose)
string(REGEX MATCH "[^\n]*-o detector_consumer [^\n]*" link_line "${run_output}")
if(link_line STREQUAL "")
  message(FATAL_ERROR "no link line for detector_consumer in:\n${run_output}")
endif()
if(NOT link_line MATCHES "libmonofrontier_detector\\.a")
  message(FATAL_ERROR "the link line does not link the installed detector:\n${link_line}")
endif()
if(link_line MATCHES "${gl_pattern}")
  message(FATAL_ERROR "the detector's users link OpenGL (${CMAKE_MATCH_1}):\n${link_line}")
endif()
run(readelf -d ${WORK}/build/detector_consumer)
string(REGEX MATCHALL "NEEDED[^\n]*" needed "${run_output}")
if(needed MATCHES "${gl_pattern}")
  message(FATAL_ERROR "detector_consumer needs OpenGL (${CMAKE_MATCH_1}):\n${needed}")
endif()
# Debian's libopencv_core itself needs libGLX (OpenCV's OpenGL interop), so
# the program may load what OpenCV loads, and nothing more: no OSMesa, no
# EGL, no libGL.
string(REGEX MATCH "[^ ]*libopencv_core\\.so[^ ]*" opencv_core "${link_line}")
if(opencv_core STREQUAL "")
  message(FATAL_ERROR "no libopencv_core on the link line:\n${link_line}")
endif()
gl_libraries(${opencv_core} opencv_gl)
gl_libraries(${WORK}/build/detector_consumer consumer_gl)
set(extra ${consumer_gl})
if(opencv_gl)
  list(REMOVE_ITEM extra ${opencv_gl})
endif()
if(extra)
  message(FATAL_ERROR "detector_consumer loads OpenGL libraries OpenCV does not: ${extra}")
endif()
message(STATUS "GL libraries loaded (all OpenCV's own): ${consumer_gl}")

run(${WORK}/build/detector_consumer ${MODEL})
message(STATUS "${run_output}")
set(expected "options error: detector.frontier_threshold: must be in (0, 1), got 0\n")
string(FIND "${run_output}" "${expected}" at)
if(NOT at EQUAL 0 OR NOT run_output MATCHES "processed 8 frames, [0-9]+ tracks reported")
  message(FATAL_ERROR "unexpected output of detector_consumer:\n${run_output}")
endif()
