add_library(rt STATIC
  cli_common.cpp
  cmd_encode.cpp
  cmd_render.cpp
  render_setup.cpp
)
target_include_directories(rt PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(rt PRIVATE MICROSIM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
target_link_libraries(rt PUBLIC scene devices render microsim_warnings Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)

add_executable(microsim main.cpp)
target_link_libraries(microsim PRIVATE rt nlohmann_json::nlohmann_json)
