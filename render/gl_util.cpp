#include "render/gl_util.h"

#include <vector>

namespace microsim::gl {

void check(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw GlError(std::string("GL error 0x") + std::to_string(e) + " at " + where);
}

namespace {
GLuint compile(GLenum type, const char* src, const char* name) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(size_t(len) + 1);
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw GlError(std::string(name) + (type == GL_VERTEX_SHADER ? " vertex" : " fragment") + " shader: " + log.data());
  }
  return s;
}
}  // namespace

GLuint program(const char* vs, const char* fs, const char* name) {
  const GLuint v = compile(GL_VERTEX_SHADER, vs, name);
  const GLuint f = compile(GL_FRAGMENT_SHADER, fs, name);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(size_t(len) + 1);
    glGetProgramInfoLog(p, len, nullptr, log.data());
    glDeleteProgram(p);
    throw GlError(std::string(name) + " program link: " + log.data());
  }
  return p;
}

Texture createTexture(GLenum target) {
  GLuint t = 0;
  glCreateTextures(target, 1, &t);
  return Texture(t);
}

Buffer createBuffer() {
  GLuint b = 0;
  glCreateBuffers(1, &b);
  return Buffer(b);
}

}  // namespace microsim::gl
