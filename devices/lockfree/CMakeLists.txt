# lockfree: the two wait-free hand-overs between threads, header-only and depending on
# nothing, so that a device's thread (devices/) feeds the haptic thread (rt/) through
# the same primitives the haptic thread feeds the render and recorder threads with:
# spsc_ring.h (a bounded single-producer single-consumer ring) and latest_value.h (the
# newest value, a triple buffer).
add_library(lockfree INTERFACE)
target_include_directories(lockfree INTERFACE ${PROJECT_SOURCE_DIR})
