#include "render/frame.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/type_ptr.hpp>

#include "render/shader_programs.h"
#include "render/shaders/bindings.h"

namespace microsim {

namespace {

gl::Texture texture2d(GLenum format, int w, int h) {
  gl::Texture t = gl::createTexture(GL_TEXTURE_2D);
  glTextureStorage2D(t.get(), 1, format, w, h);
  return t;
}
}  // namespace

FrameTarget::FrameTarget(int w, int h)
    : width_(w),
      height_(h),
      mask_prog_(gl::program(shaders::maskRecipe())),
      resolve_prog_(gl::program(shaders::resolveRecipe())) {
  inst_color_ = texture2d(GL_RGBA32F, w, h);
  tmax_ = texture2d(GL_R32F, w, h);
  inst_depth_ = texture2d(GL_DEPTH_COMPONENT32F, w, h);
  vol_color_ = texture2d(GL_RGBA32F, w, h);
  vol_depth_ = texture2d(GL_DEPTH_COMPONENT32F, w, h);
  result_ = texture2d(GL_RGBA32F, w, h);
  GLuint f[4];
  glCreateFramebuffers(4, f);
  fbo_inst_ = gl::Framebuffer(f[0]);
  fbo_vol_ = gl::Framebuffer(f[1]);
  fbo_mask_ = gl::Framebuffer(f[2]);
  fbo_result_ = gl::Framebuffer(f[3]);
  glNamedFramebufferTexture(f[0], GL_COLOR_ATTACHMENT0, inst_color_.get(), 0);
  glNamedFramebufferTexture(f[0], GL_COLOR_ATTACHMENT1, tmax_.get(), 0);
  glNamedFramebufferTexture(f[0], GL_DEPTH_ATTACHMENT, inst_depth_.get(), 0);
  const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glNamedFramebufferDrawBuffers(f[0], 2, bufs);
  // The volume pass reads the distance texture, the mask pass the volume colour: each
  // framebuffer holds only what its pass writes.
  glNamedFramebufferTexture(f[1], GL_COLOR_ATTACHMENT0, vol_color_.get(), 0);
  glNamedFramebufferTexture(f[1], GL_DEPTH_ATTACHMENT, vol_depth_.get(), 0);
  glNamedFramebufferDrawBuffer(f[1], GL_COLOR_ATTACHMENT0);
  glNamedFramebufferTexture(f[2], GL_DEPTH_ATTACHMENT, vol_depth_.get(), 0);
  glNamedFramebufferDrawBuffer(f[2], GL_NONE);
  glNamedFramebufferReadBuffer(f[2], GL_NONE);
  glNamedFramebufferTexture(f[3], GL_COLOR_ATTACHMENT0, result_.get(), 0);
  glNamedFramebufferDrawBuffer(f[3], GL_COLOR_ATTACHMENT0);
  for (GLuint fb : f)
    if (glCheckNamedFramebufferStatus(fb, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw GlError("frame target framebuffer incomplete");
  GLuint vao;
  glCreateVertexArrays(1, &vao);
  empty_vao_ = gl::VertexArray(vao);
  gl::check("FrameTarget");
}

void FrameTarget::setRegions(std::span<const ScreenRect> rects) noexcept {
  n_regions_ = 0;
  bounds_ = ScreenRect{};
  for (const ScreenRect& r : rects) {
    if (n_regions_ == Damage::kMax || r.empty()) continue;
    regions_[n_regions_++] = r;
    bounds_ = unite(bounds_, r);
  }
}

void FrameTarget::scissorTo(const ScreenRect& r) const noexcept {
  glEnable(GL_SCISSOR_TEST);
  glScissor(r.x0, r.y0, std::max(0, r.x1 - r.x0), std::max(0, r.y1 - r.y0));
}

void FrameTarget::applyScissor() const noexcept {
  if (n_regions_ > 0)
    scissorTo(bounds_);
  else
    glDisable(GL_SCISSOR_TEST);
}

void FrameTarget::beginInstruments() {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_inst_.get());
  glViewport(0, 0, width_, height_);
  const float zero[4] = {0, 0, 0, 0};
  const float far_t[1] = {1e30f};
  const float one = 1.0f;
  glDepthMask(GL_TRUE);  // clears obey the depth write mask
  const auto clear = [&] {
    glClearNamedFramebufferfv(fbo_inst_.get(), GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(fbo_inst_.get(), GL_COLOR, 1, far_t);
    glClearNamedFramebufferfv(fbo_inst_.get(), GL_DEPTH, 0, &one);
  };
  if (n_regions_ == 0) {
    glDisable(GL_SCISSOR_TEST);
    clear();
  }
  for (int i = 0; i < n_regions_; ++i) {
    scissorTo(regions_[i]);
    clear();
  }
  // Instruments lie inside the rectangles by construction: the bounding box suffices.
  applyScissor();
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
}

namespace {
void volumeState() {
  glBlendEquation(GL_FUNC_ADD);
  glEnable(GL_DEPTH_TEST);  // against the saturation mask only
  glDepthFunc(GL_LESS);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  // Premultiplied "under": octants arrive front to back.
  glBlendFuncSeparate(GL_ONE_MINUS_DST_ALPHA, GL_ONE, GL_ONE_MINUS_DST_ALPHA, GL_ONE);
  // Back faces only: one fragment per pixel per convex proxy, eye inside or not.
  glEnable(GL_CULL_FACE);
  glCullFace(GL_FRONT);
}
}  // namespace

void FrameTarget::beginVolume() {
  const float zero[4] = {0, 0, 0, 0};
  const float one = 1.0f, none = 0.0f;
  glDepthMask(GL_TRUE);  // clears obey the depth write mask
  if (n_regions_ == 0) {
    glDisable(GL_SCISSOR_TEST);
    glClearNamedFramebufferfv(fbo_vol_.get(), GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(fbo_vol_.get(), GL_DEPTH, 0, &one);
  } else {
    // Depth 0 (masked, as a saturated pixel is) over the bounding box, then open the
    // rectangles: pixels between them keep last frame's colour untouched.
    scissorTo(bounds_);
    glClearNamedFramebufferfv(fbo_vol_.get(), GL_DEPTH, 0, &none);
    for (int i = 0; i < n_regions_; ++i) {
      scissorTo(regions_[i]);
      glClearNamedFramebufferfv(fbo_vol_.get(), GL_COLOR, 0, zero);
      glClearNamedFramebufferfv(fbo_vol_.get(), GL_DEPTH, 0, &one);
    }
    applyScissor();
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_vol_.get());
  glViewport(0, 0, width_, height_);
  volumeState();
}

void FrameTarget::beginRayBounds() {
  if (!fbo_bounds_.get()) {
    bounds_tex_ = texture2d(GL_RG32F, width_, height_);
    GLuint f;
    glCreateFramebuffers(1, &f);
    fbo_bounds_ = gl::Framebuffer(f);
    glNamedFramebufferTexture(f, GL_COLOR_ATTACHMENT0, bounds_tex_.get(), 0);
    glNamedFramebufferDrawBuffer(f, GL_COLOR_ATTACHMENT0);
    if (glCheckNamedFramebufferStatus(f, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw GlError("ray bounds framebuffer incomplete");
  }
  const float none[4] = {kNoBound, kNoBound, 0, 0};
  applyScissor();
  glClearNamedFramebufferfv(fbo_bounds_.get(), GL_COLOR, 0, none);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_bounds_.get());
  glViewport(0, 0, width_, height_);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendEquation(GL_MIN);
}

void FrameTarget::maskSaturated() {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_mask_.get());
  applyScissor();
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDepthMask(GL_TRUE);
  glUseProgram(mask_prog_.get());
  glBindTextureUnit(MS_UNIT_FRAME_VOLUME, vol_color_.get());
  glBindVertexArray(empty_vao_.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_vol_.get());
  volumeState();
}

void FrameTarget::resolve() {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_result_.get());
  glViewport(0, 0, width_, height_);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glUseProgram(resolve_prog_.get());
  glBindTextureUnit(MS_UNIT_FRAME_VOLUME, vol_color_.get());
  glBindTextureUnit(MS_UNIT_FRAME_INSTRUMENTS, inst_color_.get());
  glBindVertexArray(empty_vao_.get());
  applyScissor();  // outside the rectangles the inputs are last frame's: so is the result
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_SCISSOR_TEST);  // blits and other targets see the whole frame
  gl::check("FrameTarget::resolve");
}

Image FrameTarget::read() {
  resolve();
  std::vector<float> px(size_t(width_) * size_t(height_) * 4);
  glGetTextureImage(result_.get(), 0, GL_RGBA, GL_FLOAT, GLsizei(px.size() * sizeof(float)), px.data());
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
    : prog_(gl::program(shaders::instrumentRecipe())),
      u_model_(prog_.uniform("u_model")),
      u_color_(prog_.uniform("u_color")) {}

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
  glUseProgram(prog_.get());
  view_.write(viewBlockOf(cam, 1.0, glm::dvec3(1.0), target.width(), target.height(), Lighting{}));
  for (const Instrument& in : instruments) {
    if (!in.mesh) continue;
    GpuMesh& g = meshFor(in.mesh);
    glUniformMatrix4fv(u_model_, 1, GL_FALSE, glm::value_ptr(glm::mat4(in.model)));
    glUniform3fv(u_color_, 1, glm::value_ptr(in.color));
    glBindVertexArray(g.vao.get());
    glDrawArrays(GL_TRIANGLES, 0, g.vertices);
  }
  gl::check("InstrumentPass::draw");
}

LutTexture::LutTexture(bool labels) : rows_(labels ? TransferFunction::kLabels : 1) {
  tex_ = gl::createTexture(GL_TEXTURE_2D);
  glTextureStorage2D(tex_.get(), 1, GL_RGBA32F, TransferFunction::kIntensities, rows_);
  materials_ = gl::createTexture(GL_TEXTURE_2D);
  glTextureStorage2D(materials_.get(), 1, GL_RGBA32F, TransferFunction::kLabels, 1);
}

void LutTexture::upload(const TransferFunction& tf, double step_mm) {
  if (version_ == tf.version() && step_mm == step_mm_) return;
  const TransferFunction c = tf.correctedFor(step_mm);
  // Rows are labels, so the first rows_ of the table are the ones held.
  glTextureSubImage2D(tex_.get(), 0, 0, 0, TransferFunction::kIntensities, rows_, GL_RGBA, GL_FLOAT, c.table().data());
  std::vector<glm::vec4> m(TransferFunction::kLabels);
  for (int l = 0; l < TransferFunction::kLabels; ++l) {
    const Material& x = tf.material(uint8_t(l));
    m[size_t(l)] = glm::vec4(x.ambient, x.diffuse, x.specular, x.shininess);
  }
  glTextureSubImage2D(materials_.get(), 0, 0, 0, TransferFunction::kLabels, 1, GL_RGBA, GL_FLOAT, m.data());
  version_ = tf.version();
  step_mm_ = step_mm;
  gl::check("LutTexture::upload");
}

void PreintTexture::upload(const TransferFunction& tf, double step_mm, bool labels, int levels) {
  levels = std::max(levels, 1);
  const bool same = table_.get() && version_ == tf.version() && step_mm == step_mm_ && labels == labels_;
  if (same && levels <= levels_) return;
  if (!same) levels = std::max(levels, levels_);  // keep the levels a view asked for before
  std::vector<std::unique_ptr<PreintegrationTable>> built;
  built.resize(size_t(levels));
  for (int l = 0; l < levels; ++l) {
    const PreintegrationTable* previous = size_t(l) < last_.size() ? last_[size_t(l)].get() : nullptr;
    built[size_t(l)] = std::make_unique<PreintegrationTable>(tf, step_mm * double(1 << l), labels, previous);
  }
  const int rows = built[0]->rows();
  constexpr int n = PreintegrationTable::kSize;
  if (rows * levels > capacity_) {
    capacity_ = rows * levels;
    table_ = gl::createTexture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(table_.get(), 1, GL_RGBA32F, n, n, capacity_);
    glTextureParameteri(table_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(table_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(table_.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(table_.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    depth_ = gl::createTexture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(depth_.get(), 1, GL_R32F, n, n, capacity_);
    glTextureParameteri(depth_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(depth_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(depth_.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(depth_.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  if (!rows_tex_.get()) {
    rows_tex_ = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(rows_tex_.get(), 1, GL_R8UI, 256, 1);
    // An integer texture is incomplete (reads 0) under a filter that blends.
    glTextureParameteri(rows_tex_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(rows_tex_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (int l = 0; l < levels; ++l) {
    const PreintegrationTable& t = *built[size_t(l)];
    glTextureSubImage3D(table_.get(), 0, 0, 0, l * rows, n, n, rows, GL_RGBA, GL_FLOAT, t.data().data());
    glTextureSubImage3D(depth_.get(), 0, 0, 0, l * rows, n, n, rows, GL_RED, GL_FLOAT, t.depths().data());
  }
  glTextureSubImage2D(rows_tex_.get(), 0, 0, 0, 256, 1, GL_RED_INTEGER, GL_UNSIGNED_BYTE, built[0]->rowTable().data());
  rows_ = rows;
  levels_ = levels;
  last_ = std::move(built);
  version_ = tf.version();
  step_mm_ = step_mm;
  labels_ = labels;
  gl::check("PreintTexture::upload");
}

void PreintTexture::bind() const {
  glBindTextureUnit(MS_UNIT_PREINT, table_.get());
  glBindTextureUnit(MS_UNIT_PREINT_ROWS, rows_tex_.get());
  glBindTextureUnit(MS_UNIT_PREINT_DEPTH, depth_.get());
}

void setVolumeUniforms(ViewBlock& view, const Camera& cam, const TransferFunction& tf, double step, glm::dvec3 spacing,
                       LutTexture& lut, const FrameTarget& target, const Lighting& light) {
  lut.upload(tf, step);
  view.write(viewBlockOf(cam, step, spacing, target.width(), target.height(), light));
  glBindTextureUnit(MS_UNIT_LUT, lut.get());
  glBindTextureUnit(MS_UNIT_TMAX, target.distanceTexture());
  if (light.on) glBindTextureUnit(MS_UNIT_MATERIAL, lut.materials());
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
