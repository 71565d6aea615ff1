#pragma once
// Forced into Dear ImGui's OpenGL 3 backend (render/CMakeLists.txt) with
// IMGUI_IMPL_OPENGL_LOADER_CUSTOM: it calls GL through the same prototypes (libOpenGL,
// GLVND) as the rest of render/, instead of its bundled gl3w loader, whose table in
// Debian's 1.86 is one entry short of the names it loads (an out-of-bounds write that
// UBSan reports on the first window).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
