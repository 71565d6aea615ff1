# record: session recordings. The HDF5 file (session_file), the recorder thread that
# drains the haptic thread's ring into it, and the probe that plays a recording back.
# Nothing here runs on the haptic thread except the ring push (rt/haptic_loop).
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(record STATIC
  session_file.cpp
  session_read_isolated.cpp
  recorder.cpp
  replay_probe.cpp
)
target_include_directories(record PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(record SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(record PUBLIC rt microsim_warnings PRIVATE ${HDF5_C_LIBRARIES} ZLIB::ZLIB)
