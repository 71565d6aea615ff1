add_library(render STATIC
  png_io.cpp
)
target_include_directories(render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(render PUBLIC scene microsim_warnings PRIVATE PNG::PNG)
