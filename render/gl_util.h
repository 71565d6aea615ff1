#pragma once
// Small RAII and checking helpers over GL 4.5 (direct state access). Render thread.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <string>
#include <utility>

#include "render/gl_context.h"

#include "render/shader_source.h"

namespace microsim::gl {

// Waits until every GL command issued so far has finished (frame timing, cut-to-photon).
inline void finish() { glFinish(); }

// Throws GlError naming `where` when glGetError reports anything.
void check(const char* where);
// Assembles (render/shader_source.h), compiles and links the recipe's two stages; throws
// GlError with the driver's log, each line reference named as its .glsl file and line.
GLuint program(const shaders::Recipe& r);

// Owns one GL object name; deleter chosen by the type.
template <void (*Delete)(GLsizei, const GLuint*)>
class Name {
 public:
  Name() = default;
  explicit Name(GLuint n) : n_(n) {}
  ~Name() { reset(); }
  Name(Name&& o) noexcept : n_(std::exchange(o.n_, 0)) {}
  Name& operator=(Name&& o) noexcept {
    reset();
    n_ = std::exchange(o.n_, 0);
    return *this;
  }
  GLuint get() const noexcept { return n_; }
  void reset() noexcept {
    if (n_) Delete(1, &n_);
    n_ = 0;
  }

 private:
  GLuint n_ = 0;
};
using Texture = Name<glDeleteTextures>;
using Buffer = Name<glDeleteBuffers>;
using Framebuffer = Name<glDeleteFramebuffers>;
using VertexArray = Name<glDeleteVertexArrays>;

class Program {
 public:
  Program() = default;
  explicit Program(GLuint p) : p_(p) {}
  ~Program() { if (p_) glDeleteProgram(p_); }
  Program(Program&& o) noexcept : p_(std::exchange(o.p_, 0)) {}
  Program& operator=(Program&& o) noexcept {
    if (p_) glDeleteProgram(p_);
    p_ = std::exchange(o.p_, 0);
    return *this;
  }
  GLuint get() const noexcept { return p_; }
  GLint uniform(const char* name) const { return glGetUniformLocation(p_, name); }

 private:
  GLuint p_ = 0;
};

Texture createTexture(GLenum target);
// A single-level 3D texture of `size` texels, filtered by `filter` both ways, clamped to
// its edges on every axis.
Texture texture3d(GLenum internal_format, GLenum filter, int width, int height, int depth);
// The same with `levels` mip levels; `min_filter` picks between and within them.
Texture texture3dMipmapped(GLenum internal_format, GLenum min_filter, GLenum mag_filter, int levels, int width,
                           int height, int depth);
Buffer createBuffer();

}  // namespace microsim::gl
