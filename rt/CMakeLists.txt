add_library(rt STATIC
  cli_common.cpp
  cmd_encode.cpp
  cmd_render.cpp
  cmd_sim.cpp
  cmd_4d.cpp
  cmd_devices.cpp
  cmd_check.cpp
  progress.cpp
  histogram.cpp
  periodic.cpp
  realtime.cpp
  blackbox.cpp
  haptic_loop.cpp
  render_loop.cpp
  scenario.cpp
  simulator.cpp
  svg_plot.cpp
  render_setup.cpp
)
target_include_directories(rt PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(rt PRIVATE MICROSIM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
target_link_libraries(rt PUBLIC scene devices render microsim_warnings Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::HIDAPI PkgConfig::LIBUSB PkgConfig::GPIOD)

# Counts heap allocations per thread (replaces global operator new): linked into the
# executable and the tests, not into the library.
add_library(alloc_count OBJECT alloc_count.cpp)
target_include_directories(alloc_count PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(microsim main.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(microsim PRIVATE rt nlohmann_json::nlohmann_json)
