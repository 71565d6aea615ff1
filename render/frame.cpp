#include "render/frame.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/type_ptr.hpp>

#include "render/shaders.h"

namespace microsim {

FrameTarget::FrameTarget(int w, int h) : width_(w), height_(h) {
  color_ = gl::createTexture(GL_TEXTURE_2D);
  glTextureStorage2D(color_.get(), 1, GL_RGBA32F, w, h);
  tmax_ = gl::createTexture(GL_TEXTURE_2D);
  glTextureStorage2D(tmax_.get(), 1, GL_R32F, w, h);
  depth_ = gl::createTexture(GL_TEXTURE_2D);
  glTextureStorage2D(depth_.get(), 1, GL_DEPTH_COMPONENT32F, w, h);
  GLuint f[2];
  glCreateFramebuffers(2, f);
  fbo_instruments_ = gl::Framebuffer(f[0]);
  fbo_volume_ = gl::Framebuffer(f[1]);
  glNamedFramebufferTexture(f[0], GL_COLOR_ATTACHMENT0, color_.get(), 0);
  glNamedFramebufferTexture(f[0], GL_COLOR_ATTACHMENT1, tmax_.get(), 0);
  glNamedFramebufferTexture(f[0], GL_DEPTH_ATTACHMENT, depth_.get(), 0);
  const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glNamedFramebufferDrawBuffers(f[0], 2, bufs);
  // The volume pass reads the distance texture, so it is not attached there.
  glNamedFramebufferTexture(f[1], GL_COLOR_ATTACHMENT0, color_.get(), 0);
  glNamedFramebufferDrawBuffer(f[1], GL_COLOR_ATTACHMENT0);
  for (GLuint fb : f)
    if (glCheckNamedFramebufferStatus(fb, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw GlError("frame target framebuffer incomplete");
  gl::check("FrameTarget");
}

void FrameTarget::beginInstruments() {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_instruments_.get());
  glViewport(0, 0, width_, height_);
  const float zero[4] = {0, 0, 0, 0};
  const float far_t[1] = {1e30f};
  const float one = 1.0f;
  glClearNamedFramebufferfv(fbo_instruments_.get(), GL_COLOR, 0, zero);
  glClearNamedFramebufferfv(fbo_instruments_.get(), GL_COLOR, 1, far_t);
  glClearNamedFramebufferfv(fbo_instruments_.get(), GL_DEPTH, 0, &one);
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
}

void FrameTarget::beginVolume() {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_volume_.get());
  glViewport(0, 0, width_, height_);
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // premultiplied "over", back to front
  // Back faces only: one fragment per pixel per convex proxy, eye inside or not.
  glEnable(GL_CULL_FACE);
  glCullFace(GL_FRONT);
}

Image FrameTarget::read() const {
  std::vector<float> px(size_t(width_) * size_t(height_) * 4);
  glGetTextureImage(color_.get(), 0, GL_RGBA, GL_FLOAT, GLsizei(px.size() * sizeof(float)), px.data());
  gl::check("FrameTarget::read");
  Image img(width_, height_);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const float* s = px.data() + (size_t(height_ - 1 - y) * size_t(width_) + size_t(x)) * 4;
      uint8_t* d = img.pixel(x, y);
      for (int c = 0; c < 3; ++c) d[c] = uint8_t(std::clamp(std::lround(double(s[c]) * 255.0), 0L, 255L));
      d[3] = 255;
    }
  return img;
}

InstrumentPass::InstrumentPass()
    : prog_(gl::program(shaders::kInstrumentVs, shaders::kInstrumentFs, "instrument")) {}

InstrumentPass::GpuMesh& InstrumentPass::meshFor(const Mesh* m) {
  auto it = meshes_.find(m);
  if (it != meshes_.end()) return it->second;
  GpuMesh g;
  g.vbo = gl::createBuffer();
  std::vector<glm::vec3> inter;
  inter.reserve(m->positions.size() * 2);
  for (size_t i = 0; i < m->positions.size(); ++i) {
    inter.push_back(m->positions[i]);
    inter.push_back(m->normals[i]);
  }
  glNamedBufferStorage(g.vbo.get(), GLsizeiptr(inter.size() * sizeof(glm::vec3)), inter.data(), 0);
  GLuint vao;
  glCreateVertexArrays(1, &vao);
  g.vao = gl::VertexArray(vao);
  glVertexArrayVertexBuffer(vao, 0, g.vbo.get(), 0, 2 * sizeof(glm::vec3));
  for (GLuint a : {0u, 1u}) {
    glEnableVertexArrayAttrib(vao, a);
    glVertexArrayAttribFormat(vao, a, 3, GL_FLOAT, GL_FALSE, a * GLuint(sizeof(glm::vec3)));
    glVertexArrayAttribBinding(vao, a, 0);
  }
  g.vertices = GLsizei(m->positions.size());
  return meshes_.emplace(m, std::move(g)).first->second;
}

void InstrumentPass::draw(const Camera& cam, const std::vector<Instrument>& instruments, FrameTarget& target) {
  target.beginInstruments();
  if (instruments.empty()) return;
  const GLuint p = prog_.get();
  glUseProgram(p);
  const glm::mat4 vp = glm::mat4(cam.proj() * cam.view());
  glUniformMatrix4fv(prog_.uniform("u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
  glUniform3fv(prog_.uniform("u_eye"), 1, glm::value_ptr(glm::vec3(cam.eye)));
  glUniform3fv(prog_.uniform("u_forward"), 1, glm::value_ptr(glm::vec3(cam.forward())));
  glUniform1i(prog_.uniform("u_perspective"), cam.projection == Projection::kPerspective);
  for (const Instrument& in : instruments) {
    if (!in.mesh) continue;
    GpuMesh& g = meshFor(in.mesh);
    glUniformMatrix4fv(prog_.uniform("u_model"), 1, GL_FALSE, glm::value_ptr(glm::mat4(in.model)));
    glUniform3fv(prog_.uniform("u_color"), 1, glm::value_ptr(in.color));
    glBindVertexArray(g.vao.get());
    glDrawArrays(GL_TRIANGLES, 0, g.vertices);
  }
  gl::check("InstrumentPass::draw");
}

LutTexture::LutTexture() {
  tex_ = gl::createTexture(GL_TEXTURE_2D);
  glTextureStorage2D(tex_.get(), 1, GL_RGBA32F, TransferFunction::kIntensities, TransferFunction::kLabels);
}

void LutTexture::upload(const TransferFunction& tf) {
  glTextureSubImage2D(tex_.get(), 0, 0, 0, TransferFunction::kIntensities, TransferFunction::kLabels, GL_RGBA, GL_FLOAT,
                      tf.table().data());
  gl::check("LutTexture::upload");
}

void setVolumeUniforms(GLuint p, const Camera& cam, const TransferFunction& tf, double step, glm::dvec3 spacing,
                       const LutTexture& lut, const FrameTarget& target) {
  auto u = [p](const char* n) { return glGetUniformLocation(p, n); };
  const glm::dvec3 f = cam.forward();
  const glm::dvec3 r = glm::normalize(glm::cross(f, cam.up));
  const glm::dvec3 up = glm::cross(r, f);
  const glm::mat4 vp = glm::mat4(cam.proj() * cam.view());
  glUniformMatrix4fv(u("u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
  glUniform2f(u("u_viewport"), float(target.width()), float(target.height()));
  glUniform3fv(u("u_eye"), 1, glm::value_ptr(glm::vec3(cam.eye)));
  glUniform3fv(u("u_right"), 1, glm::value_ptr(glm::vec3(r)));
  glUniform3fv(u("u_up"), 1, glm::value_ptr(glm::vec3(up)));
  glUniform3fv(u("u_forward"), 1, glm::value_ptr(glm::vec3(f)));
  glUniform1i(u("u_perspective"), cam.projection == Projection::kPerspective);
  glUniform1f(u("u_tan_half_fov"), float(std::tan(glm::radians(cam.fov_deg) * 0.5)));
  glUniform1f(u("u_aspect"), float(cam.width) / float(cam.height));
  glUniform1f(u("u_ortho_half_h"), float(cam.ortho_height_mm * 0.5));
  glUniform1f(u("u_near"), float(cam.nearPlane()));
  glUniform1f(u("u_step"), float(step));
  glUniform1f(u("u_exponent"), float(step / tf.referenceStepMm()));
  glUniform3fv(u("u_spacing"), 1, glm::value_ptr(glm::vec3(spacing)));
  glBindTextureUnit(0, lut.get());
  glUniform1i(u("u_lut"), 0);
  glBindTextureUnit(1, target.distanceTexture());
  glUniform1i(u("u_tmax"), 1);
}

const std::vector<glm::vec3>& unitCube() {
  static const std::vector<glm::vec3> v = [] {
    std::vector<glm::vec3> out;
    // Each face as two triangles, counter-clockwise seen from outside (the lists below
    // run clockwise from outside, hence the reversed emission).
    const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    auto corner = [](int i) { return glm::vec3(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)); };
    for (const auto& f : faces) {
      out.push_back(corner(f[0]));
      out.push_back(corner(f[2]));
      out.push_back(corner(f[1]));
      out.push_back(corner(f[0]));
      out.push_back(corner(f[3]));
      out.push_back(corner(f[2]));
    }
    return out;
  }();
  return v;
}

}  // namespace microsim
