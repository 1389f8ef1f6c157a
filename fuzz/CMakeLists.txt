# libFuzzer targets (fuzz/README.md); configured only with
# -DMONOFRONTIER_FUZZ=ON and clang (`make fuzz`). Every library is then built
# with -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists).
set(MF_FUZZ_TARGETS world expression scenario suite crf_model dataset tracks)
set(MF_FUZZ_LIBS_world monofrontier::worlds)
set(MF_FUZZ_LIBS_expression monofrontier::worlds)
set(MF_FUZZ_LIBS_scenario monofrontier::scenarios)
set(MF_FUZZ_LIBS_suite monofrontier::scenarios)
set(MF_FUZZ_LIBS_crf_model monofrontier::detector)
set(MF_FUZZ_LIBS_dataset monofrontier::dataset)
set(MF_FUZZ_LIBS_tracks monofrontier::scoring)
add_custom_target(fuzzers)
foreach(name ${MF_FUZZ_TARGETS})
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_link_libraries(${name}_fuzz PRIVATE ${MF_FUZZ_LIBS_${name}})
  target_compile_definitions(${name}_fuzz PRIVATE MF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${name}_fuzz)
endforeach()
