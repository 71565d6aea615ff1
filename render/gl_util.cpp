#include "render/gl_util.h"

#include <vector>

namespace microsim::gl {

void check(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw GlError(std::string("GL error 0x") + std::to_string(e) + " at " + where);
}

namespace {
// The driver's log for a shader or program object.
template <void (*GetIv)(GLuint, GLenum, GLint*), void (*GetLog)(GLuint, GLsizei, GLsizei*, GLchar*)>
std::string infoLog(GLuint object) {
  GLint len = 0;
  GetIv(object, GL_INFO_LOG_LENGTH, &len);
  std::vector<char> log(size_t(len) + 1);
  GetLog(object, len, nullptr, log.data());
  return log.data();
}

GLuint compile(GLenum type, const shaders::Stage& stage, const char* name) {
  const std::string text = shaders::assemble(stage);
  const char* src = text.c_str();
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    const std::string log = shaders::nameLines(infoLog<glGetShaderiv, glGetShaderInfoLog>(s), stage);
    glDeleteShader(s);
    throw GlError(std::string(name) + (type == GL_VERTEX_SHADER ? " vertex" : " fragment") + " shader: " + log);
  }
  return s;
}
}  // namespace

GLuint program(const shaders::Recipe& r) {
  const GLuint v = compile(GL_VERTEX_SHADER, r.vertex, r.name);
  const GLuint f = compile(GL_FRAGMENT_SHADER, r.fragment, r.name);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    const std::string log = infoLog<glGetProgramiv, glGetProgramInfoLog>(p);
    glDeleteProgram(p);
    throw GlError(std::string(r.name) + " program link: " + log);
  }
  return p;
}

Texture createTexture(GLenum target) {
  GLuint t = 0;
  glCreateTextures(target, 1, &t);
  return Texture(t);
}

Texture texture3d(GLenum internal_format, GLenum filter, int width, int height, int depth) {
  Texture t = createTexture(GL_TEXTURE_3D);
  glTextureStorage3D(t.get(), 1, internal_format, width, height, depth);
  glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GLint(filter));
  glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GLint(filter));
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) glTextureParameteri(t.get(), w, GL_CLAMP_TO_EDGE);
  return t;
}

Texture texture3dMipmapped(GLenum internal_format, GLenum min_filter, GLenum mag_filter, int levels, int width,
                           int height, int depth) {
  Texture t = createTexture(GL_TEXTURE_3D);
  glTextureStorage3D(t.get(), levels, internal_format, width, height, depth);
  glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GLint(min_filter));
  glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GLint(mag_filter));
  glTextureParameteri(t.get(), GL_TEXTURE_MAX_LEVEL, levels - 1);
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) glTextureParameteri(t.get(), w, GL_CLAMP_TO_EDGE);
  return t;
}

Buffer createBuffer() {
  GLuint b = 0;
  glCreateBuffers(1, &b);
  return Buffer(b);
}

}  // namespace microsim::gl
