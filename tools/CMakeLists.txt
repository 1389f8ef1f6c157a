# The command implementations (RunXxx(options), callable from tests) and the
# thin dispatcher binary `monofrontier`.
add_library(monofrontier_commands
  commands.cc
  dataset_command.cc
  detect_command.cc
  realism_command.cc
  score_command.cc
)
# The Cycles script of bench realism, compiled in as a raw string literal
# (rewritten only when the script changes).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/cycles_reference.py)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cycles_reference.py MF_CYCLES_SCRIPT)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cycles_reference_script.inc.tmp
  "R\"MFPY(${MF_CYCLES_SCRIPT})MFPY\"\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/cycles_reference_script.inc.tmp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/tools/cycles_reference_script.inc COPYONLY)
add_library(monofrontier::commands ALIAS monofrontier_commands)
target_link_libraries(monofrontier_commands
  PUBLIC monofrontier::core monofrontier::worlds monofrontier::renderer monofrontier::dataset
         monofrontier::scenarios monofrontier::oracle monofrontier::detector
         monofrontier::scoring monofrontier::training monofrontier::baseline monofrontier::report
         monofrontier::harness
  PRIVATE ${OpenCV_LIBS} yaml-cpp assimp::assimp nlohmann_json::nlohmann_json)
target_include_directories(monofrontier_commands PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(monofrontier_commands PRIVATE
  MONOFRONTIER_YAML_CPP_VERSION="${yaml-cpp_VERSION}"
  MONOFRONTIER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(monofrontier monofrontier_main.cc)
target_link_libraries(monofrontier PRIVATE monofrontier::commands CLI11::CLI11)
