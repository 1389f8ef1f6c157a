# An out-of-tree program using the installed C++ package (README "Use it
# from C++"): find_package(monofrontier) and the detector alone. Configured,
# built and run by tests/package_consumer/run.cmake (ctest
# package_consumer_detector), which also checks that nothing of OpenGL is
# linked (DESIGN §1.1).
cmake_minimum_required(VERSION 3.22)
project(monofrontier_package_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(monofrontier 0.1 REQUIRED)
add_executable(detector_consumer detector_consumer.cc)
target_link_libraries(detector_consumer PRIVATE monofrontier::detector)
