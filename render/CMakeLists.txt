add_library(render STATIC
  png_io.cpp
  transfer_function.cpp
  camera.cpp
  lighting.cpp
  instruments.cpp
  display_order.cpp
  reference_renderer.cpp
  gl_context.cpp
  gl_util.cpp
  frame.cpp
  screen_region.cpp
  brick_atlas.cpp
  cell_table.cpp
  octant_renderer.cpp
  dllo_player.cpp
)
target_include_directories(render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(render
  PUBLIC scene microsim_warnings OpenGL::OpenGL OpenGL::EGL glfw Threads::Threads
  PRIVATE PNG::PNG nlohmann_json::nlohmann_json)
