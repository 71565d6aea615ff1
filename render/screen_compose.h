#pragma once
// Putting rendered views on a window: the microscope's two eyes as a stereoscope,
// red-cyan glasses, a quad-buffered stereo display or one eye, and a view copied into
// an 8-bit texture that a Dear ImGui panel can show (the supervisor console). Render
// thread, with the window's GL context current; setup allocates GL objects, draws do not.
#include <glm/glm.hpp>

#include "render/gl_util.h"

namespace microsim {

enum class StereoMode {
  kSideBySide,  // left eye in the left half, right eye in the right half (a stereoscope)
  kAnaglyph,    // half-colour red-cyan: red from the left eye's luminance, green and blue from the right eye
  kQuad,        // each eye into its own back buffer (GL_BACK_LEFT, GL_BACK_RIGHT)
  kMono,        // the left eye alone
};

// A rectangle of a window, from its top left [pixels].
struct WindowRect {
  glm::ivec2 at{0}, size{0};
};

class EyeCompositor {
 public:
  EyeCompositor();  // compiles its program in the current context
  // Draws the eyes' colour textures (RGBA, premultiplied over black) into `area` of the
  // bound draw framebuffer (the window's back buffer after clearWindow), `window` pixels
  // in all, scaled to fit (linear filtering).
  // In kMono and kQuad-less windows `right` may be 0. Opaque output (alpha 1).
  void draw(StereoMode mode, GLuint left, GLuint right, const WindowRect& area, glm::ivec2 window, bool quad_window);
  // Binds the window's back buffer and clears all of it (both in a stereo window) to the
  // console's dark grey.
  static void clearWindow(glm::ivec2 window, bool quad_window);

 private:
  void quad(GLuint left, GLuint right, int mode, const WindowRect& r, glm::ivec2 window);
  gl::Program prog_;
  gl::VertexArray vao_;
  GLint u_mode_ = -1;
};

// An RGBA8 copy of a view (alpha 1), sampled by another, shared context's panel.
class DisplayTexture {
 public:
  DisplayTexture(int width, int height);
  // The source's whole extent, scaled; rows stay in GL's order (bottom first), so a
  // panel shows it with uv (0,1) at its top left.
  void copyFrom(GLuint source_texture);
  GLuint texture() const noexcept { return tex_.get(); }
  glm::ivec2 size() const noexcept { return size_; }

 private:
  glm::ivec2 size_;
  gl::Texture tex_;
  gl::Framebuffer fbo_;
  EyeCompositor copy_;
};

}  // namespace microsim
