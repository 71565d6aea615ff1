add_library(devices STATIC
  probe.cpp
)
target_include_directories(devices PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(devices PUBLIC microsim_warnings)
