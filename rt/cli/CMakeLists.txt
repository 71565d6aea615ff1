# cli: the microsim command line, one file per subcommand.
# Under the sanitizers this code (not hot: arguments, output, test bodies) compiles at
# -Og, which takes half -O1's time there; the libraries it drives stay at -O1.
if(NOT MICROSIM_SANITIZE STREQUAL "")
  add_compile_options(-Og)
endif()
add_library(cli STATIC
  cli_common.cpp
  cmd_encode.cpp
  cmd_render.cpp
  cmd_sim.cpp
  cmd_4d.cpp
  cmd_devices.cpp
  cmd_check.cpp
  cmd_labels.cpp
  cmd_results.cpp
  cmd_replay.cpp
  cmd_probe_test.cpp
  mouse_pad.cpp
  metrics_json.cpp
  session_results.cpp
  progress.cpp
  timing_report.cpp
)
target_include_directories(cli PUBLIC ${PROJECT_SOURCE_DIR})
# Every subcommand compiles CLI11's and nlohmann::json's inline code again; built as
# two unity files they take a fifth of the compiler's time (so the cmd_*.cpp files keep
# their file-local names apart). The helpers stay files of their own, so that a program
# using one (the tests) links only what it needs.
set_target_properties(cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)
set_source_files_properties(cli_common.cpp metrics_json.cpp session_results.cpp progress.cpp timing_report.cpp mouse_pad.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(cli PUBLIC sim results probe_bench microsim_warnings PRIVATE nlohmann_json::nlohmann_json)

add_executable(microsim main.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(microsim PRIVATE cli)
# Where the README and the scripts have always found it.
set_target_properties(microsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/rt)
