# The installable C++ package (README "Use it from C++"): `cmake --install`
# puts every library under lib/, its headers under include/monofrontier/
# (so the project-rooted includes, "detector/detector.h", work unchanged
# with that folder on the include path), the `monofrontier` binary under
# bin/, and lib/cmake/monofrontier/monofrontierConfig.cmake with the
# namespaced targets monofrontier::<folder> (DESIGN §1.3, §8.1). The
# libraries are static: a target's private dependencies are recorded as
# link-only, and the config file finds them again for the consumer.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(MONOFRONTIER_LIBRARY_FOLDERS
  core worlds renderer scenarios oracle dataset detector scoring training baseline report
  harness commands)
set(MONOFRONTIER_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/monofrontier)
set(MONOFRONTIER_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/monofrontier)

foreach(folder ${MONOFRONTIER_LIBRARY_FOLDERS})
  set(target monofrontier_${folder})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${MONOFRONTIER_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${folder})
  # Position-independent: the Python module (python/), a shared object,
  # links these static libraries (all but the commands).
  if(NOT folder STREQUAL "commands")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${folder}/*.h)
  install(FILES ${headers} DESTINATION ${MONOFRONTIER_INSTALL_INCLUDEDIR}/${folder})
  install(TARGETS ${target} EXPORT monofrontierTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endforeach()
install(TARGETS monofrontier RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

install(EXPORT monofrontierTargets NAMESPACE monofrontier::
  DESTINATION ${MONOFRONTIER_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/monofrontierConfig.cmake.in
  ${CMAKE_BINARY_DIR}/monofrontierConfig.cmake
  INSTALL_DESTINATION ${MONOFRONTIER_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/monofrontierConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/monofrontierConfig.cmake
              ${CMAKE_BINARY_DIR}/monofrontierConfigVersion.cmake
  DESTINATION ${MONOFRONTIER_INSTALL_CMAKEDIR})
