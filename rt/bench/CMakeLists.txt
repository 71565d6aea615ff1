# The integrator's bench (microsim probe-test): its steps, its 1 kHz loop, the emulated
# integrators' hands, the report and the calibrated config.
add_library(probe_bench STATIC
  bench_settings.cpp
  bench_loop.cpp
  bench_steps.cpp
  integrator.cpp
  probe_bench.cpp
  mouse_pad.cpp
)
target_include_directories(probe_bench PUBLIC ${PROJECT_SOURCE_DIR})
# render: the mouse's pad window (GlContext, no GL of its own)
target_link_libraries(probe_bench PUBLIC rt devices scene render nlohmann_json::nlohmann_json microsim_warnings Threads::Threads)
