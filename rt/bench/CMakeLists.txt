# The integrator's bench (microsim probe-test): its steps, its 1 kHz loop, the emulated
# integrators' hands, the report and the calibrated config. No GL, no CLI11.
add_library(probe_bench STATIC
  bench_settings.cpp
  bench_loop.cpp
  bench_steps.cpp
  integrator.cpp
  probe_bench.cpp
)
target_include_directories(probe_bench PUBLIC ${PROJECT_SOURCE_DIR})
# No GL: the mouse's pad window is the command line's (rt/cli/mouse_pad.h).
target_link_libraries(probe_bench PUBLIC rt devices scene nlohmann_json::nlohmann_json microsim_warnings Threads::Threads)
