add_library(render STATIC
  png_io.cpp
  transfer_function.cpp
  camera.cpp
  lighting.cpp
  preintegration.cpp
  instruments.cpp
  display_order.cpp
  reference_renderer.cpp
  gl_context.cpp
  window_placement.cpp
  gl_util.cpp
  frame.cpp
  screen_region.cpp
  brick_atlas.cpp
  cell_table.cpp
  dense_volume.cpp
  ray_bounds.cpp
  level_of_detail.cpp
  octant_renderer.cpp
  frame_governor.cpp
  fluid_volume.cpp
  dllo_player.cpp
  screen_compose.cpp
  ui_layer.cpp
)

# The two Dear ImGui backends, compiled from libimgui-dev's sources as they are (their
# own warnings are not ours to fix, so no -Werror here). The OpenGL 3 one calls GL
# through our prototypes (render/imgui_gl.h) rather than its bundled loader.
add_library(imgui_backends STATIC
  ${MICROSIM_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
  ${MICROSIM_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
target_include_directories(imgui_backends SYSTEM PUBLIC /usr/include/imgui/backends)
target_link_libraries(imgui_backends PUBLIC PkgConfig::IMGUI glfw OpenGL::OpenGL)
set_source_files_properties(${MICROSIM_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp PROPERTIES
  COMPILE_DEFINITIONS IMGUI_IMPL_OPENGL_LOADER_CUSTOM
  COMPILE_OPTIONS "-include;${CMAKE_CURRENT_SOURCE_DIR}/imgui_gl.h")
target_include_directories(render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(render
  PUBLIC scene microsim_warnings OpenGL::OpenGL OpenGL::EGL glfw Threads::Threads
  PRIVATE PNG::PNG nlohmann_json::nlohmann_json imgui_backends)
target_link_libraries(render PUBLIC PkgConfig::IMGUI)
