# The GLSL files, embedded in the binary at build time (render/shaders/embed.cmake) and
# each program checked by glslangValidator in the build (render/shaders/check_shaders.cpp).
set(MICROSIM_SHADERS
  render/shaders/bindings.h render/shaders/view_block.glsl
  render/shaders/instrument.vert render/shaders/instrument.frag
  render/shaders/volume.vert render/shaders/volume_prelude.glsl render/shaders/proxy_prelude.glsl
  render/shaders/octant.frag render/shaders/region.frag render/shaders/dense.frag render/shaders/naive.frag
  render/shaders/bounds.vert render/shaders/bounds.frag
  render/shaders/fullscreen.vert render/shaders/mask.frag render/shaders/resolve.frag
  render/shaders/compose.vert render/shaders/compose.frag)
set(SHADER_GEN ${CMAKE_BINARY_DIR}/generated)
list(TRANSFORM MICROSIM_SHADERS PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE shader_paths)
string(REPLACE ";" "," shader_list "${MICROSIM_SHADERS}")
add_custom_command(OUTPUT ${SHADER_GEN}/render/shader_files.h ${SHADER_GEN}/render/shader_files.cpp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT_DIR=${SHADER_GEN} "-DFILES=${shader_list}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/shaders/embed.cmake
  DEPENDS ${shader_paths} ${CMAKE_CURRENT_SOURCE_DIR}/shaders/embed.cmake
  COMMENT "embedding render/shaders/*.glsl" VERBATIM)
add_library(shader_source STATIC shader_source.cpp shader_programs.cpp ${SHADER_GEN}/render/shader_files.cpp)
target_include_directories(shader_source PUBLIC ${PROJECT_SOURCE_DIR} ${SHADER_GEN})
target_link_libraries(shader_source PUBLIC microsim_warnings)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)  # Debian: glslang-tools
add_executable(check_shaders shaders/check_shaders.cpp)
target_link_libraries(check_shaders PRIVATE shader_source)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/shaders_checked.stamp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/shader_check
  COMMAND check_shaders ${GLSLANG_VALIDATOR} ${CMAKE_CURRENT_BINARY_DIR}/shader_check
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/shaders_checked.stamp
  DEPENDS check_shaders
  COMMENT "glslangValidator over every shader program")
add_custom_target(shaders_checked ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/shaders_checked.stamp)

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
  view_block.cpp
  screen_region.cpp
  brick_atlas.cpp
  cell_table.cpp
  box_merge.cpp
  dense_volume.cpp
  ray_bounds.cpp
  level_of_detail.cpp
  octant_renderer.cpp
  volume_backend.cpp
  view_frusta.cpp
  proxy_cube.cpp
  dense_backend.cpp
  atlas_backend.cpp
  paged_atlas_backend.cpp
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
  PUBLIC scene shader_source microsim_warnings OpenGL::OpenGL OpenGL::EGL glfw Threads::Threads
  PRIVATE PNG::PNG nlohmann_json::nlohmann_json imgui_backends)
target_link_libraries(render PUBLIC PkgConfig::IMGUI)
add_dependencies(render shaders_checked)  # a shader that does not compile stops the build before anything links it
