# sim: the running simulator's wiring over the real-time core. Scenarios, the views
# they ask for, the 30 Hz render loop and runSimulation(). GL stays behind render/'s
# headers.
add_library(sim STATIC
  config_dir.cpp
  scenario.cpp
  view_setup.cpp
  render_loop.cpp
  simulator.cpp
  session.cpp
  session_devices.cpp
  session_meta.cpp
  blackbox_dump.cpp
  replay.cpp
  replay_player.cpp
  controls.cpp
  screens.cpp
  session_ui.cpp
)
target_include_directories(sim PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(sim PRIVATE MICROSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(sim PUBLIC rt audio record render devices scene microsim_warnings nlohmann_json::nlohmann_json)
