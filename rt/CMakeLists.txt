# rt: the real-time core. The periodic clock, scheduling, the haptic loop, the scene
# buffer and its rings, the black box, histograms and allocation counting. It links no
# GL, no CLI11 and no JSON, so that its tests (and the ThreadSanitizer build) are the
# core alone.
add_library(rt STATIC
  histogram.cpp
  periodic.cpp
  realtime.cpp
  cpu_plan.cpp
  thread_usage.cpp
  blackbox.cpp
  haptic_loop.cpp
  session_tick.cpp
  live_snapshot.cpp
  tick_metrics.cpp
  tool_display.cpp
  field_loop.cpp
)
target_include_directories(rt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rt PUBLIC scene devices microsim_warnings Threads::Threads)

# Counts heap allocations per thread (replaces global operator new): linked into the
# executable and the tests, not into the library.
add_library(alloc_count OBJECT alloc_count.cpp)
target_include_directories(alloc_count PUBLIC ${PROJECT_SOURCE_DIR})

add_subdirectory(audio)  # the instruments' sound: synthesis, the audio thread, WAV
add_subdirectory(record)  # session recordings (HDF5), the recorder thread, the replay probe
add_subdirectory(sim)  # the simulator's wiring: scenario, render loop, simulator
add_subdirectory(results)  # training results per trainee (SQLite)
add_subdirectory(bench)  # the integrator's bench: probe-test's steps, loop and report
add_subdirectory(cli)  # the command line: one file per subcommand, and main
