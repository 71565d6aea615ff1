#include "render/octant_renderer.h"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "render/proxy_cube.h"
#include "render/shader_programs.h"
#include "render/shaders/bindings.h"

namespace microsim {

const char* proxiesName(Proxies p) noexcept {
  switch (p) {
    case Proxies::kLeaves: return "leaves";
    case Proxies::kRegions: return "regions";
    case Proxies::kDense: return "dense";
    case Proxies::kAuto: break;
  }
  return "auto";
}

namespace {
Proxies resolved(const Llo& llo, Proxies p, size_t budget) { return p == Proxies::kAuto ? autoProxies(llo, budget) : p; }
int edgeFor(const Llo& llo, Proxies p, int edge) {
  if (edge == 0) edge = p == Proxies::kDense ? OctantRenderer::kDefaultBlockEdge : OctantRenderer::kDefaultRegionEdge;
  return std::clamp(edge, llo.brickEdge(), llo.treeEdge());
}
int checkedEdge(const Llo& llo, Proxies p, int edge) {
  const int e = edgeFor(llo, p, edge);
  if ((e & (e - 1)) != 0) throw GlError("region edge must be a power of two");
  return e;
}
}  // namespace

OctantRenderer::OctantRenderer(const Llo& llo, Proxies proxies, int region_edge, AtlasBorders borders,
                               size_t texture_budget)
    : region_edge_(checkedEdge(llo, resolved(llo, proxies, texture_budget), region_edge)),
      backend_(makeVolumeBackend(llo, resolved(llo, proxies, texture_budget), region_edge_, borders, texture_budget)),
      lut_(llo.meta().has_labels),
      budget_(texture_budget) {
  if (backend_->preintegrates()) classification_ = Classification::kPre;
  uploaded_ += backend_->uploadedAtBuild();
  prog_ = compile(false);
  setTransferFunction(llo, tf_);
  gl::check("OctantRenderer");
}

gl::Program OctantRenderer::compile(bool lit) const { return backend_->compile(lit, classification_, lod_); }

void OctantRenderer::setClassification(Classification c) {
  if (c == classification_) return;
  if (!backend_->preintegrates()) throw GlError("pre-integrated classification needs the dense renderer (--proxies dense)");
  classification_ = c;
  prog_ = compile(false);
  if (prog_lit_.get()) prog_lit_ = compile(true);
}

void OctantRenderer::setLevelOfDetail(bool on) {
  if (on == lod_) return;
  lod_ = on;
  backend_->setLevelOfDetail(on);
  if (backend_->levelsHeld() <= 1) return;
  prog_ = compile(false);
  if (prog_lit_.get()) prog_lit_ = compile(true);
}

void OctantRenderer::setLighting(const Lighting& light) {
  if (light.on && !prog_lit_.get()) prog_lit_ = compile(true);
  light_ = light;
}

void OctantRenderer::prepareLighting(const Llo& llo) {
  if (light_.on) uploaded_ += backend_->prepareLighting(llo);
}

void OctantRenderer::ensureNodeTables(const Llo& llo) {
  if (visible_.size() < llo.nodeCapacity()) visible_.resize(llo.nodeCapacity(), 0);
}

void OctantRenderer::refreshVisibility(const Llo& llo, uint32_t i) {
  const LloNode& n = llo.node(i);
  if (n.kind == NodeKind::kMean) visible_[i] = tf_.entry(n.mean, n.label).a > 0.0f;
  else if (n.kind == NodeKind::kBrick) visible_[i] = tf_.maxAlpha(n.min, n.max, n.label_mask) > 0.0f;
  else visible_[i] = 0;
}

void OctantRenderer::setTransferFunction(const Llo& llo, const TransferFunction& tf) {
  tf_ = tf;
  ensureNodeTables(llo);
  for (uint32_t i = 0; i < llo.nodeSlots(); ++i) refreshVisibility(llo, i);
  uploaded_ += backend_->visibilityChanged(llo, visible_);
}

size_t OctantRenderer::applyChanges(const Llo& llo, std::span<const uint32_t> changed, std::span<const CodeKey> topology,
                                    const BorderHints* hints) {
  ensureNodeTables(llo);
  for (uint32_t i : changed) refreshVisibility(llo, i);
  // A split or replaced subtree has leaves no edit touched (the mean children of a
  // split leaf, say), in node slots whose visibility is stale: refresh every leaf
  // under each root.
  const int s = llo.meta().brick_log2;
  for (CodeKey k : topology) {
    const glm::ivec3 lo = llo.keyOrigin(k) >> s, hi = (llo.keyOrigin(k) + llo.keyEdge(k)) >> s;
    for (int z = lo.z; z < hi.z; ++z)
      for (int y = lo.y; y < hi.y; ++y)
        for (int x = lo.x; x < hi.x; ++x)
          if (const uint32_t leaf = llo.leafAtCell(x, y, z); leaf != kNoNode) refreshVisibility(llo, leaf);
  }
  const size_t bytes = backend_->applyChanges(llo, visible_, changed, topology, hints);
  uploaded_ += bytes;
  return bytes;
}

void OctantRenderer::draw(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments, double step,
                          FrameTarget& target) {
  instruments_.draw(cam, instruments, target);
  prepareLighting(llo);
  if (!explicit_frames_) backend_->beginFrame();
  const ViewFrusta frusta(cam, target);
  const VolumeDraw d{llo, cam, step, frusta, target, light_.on ? prog_lit_ : prog_, view_, tf_, lut_, light_,
                     classification_, preint_, visible_};
  uploaded_ += backend_->draw(d);
}

int OctantRenderer::drawSettled(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments,
                                double step, FrameTarget& target, int max_draws) {
  int draws = 0;
  size_t before = 0;
  do {
    before = bricksPagedIn();
    draw(llo, cam, instruments, step, target);
    ++draws;
  } while (draws < max_draws && bricksMissing() > 0 && bricksPagedIn() > before);
  return draws;
}

bool OctantRenderer::setField(const std::vector<FieldVoxel>& picture, size_t* bytes) {
  return backend_->setField(picture, bytes);
}

NaiveRenderer::NaiveRenderer(const Llo& llo)
    : lut_(llo.meta().has_labels),
      prog_(gl::program(shaders::naiveRecipe(false, false, llo.meta().has_labels))),
      spacing_(llo.meta().spacing_mm),
      dims_(llo.meta().dims),
      has_labels_(llo.meta().has_labels) {
  // The scan's own extent, not the LLO's padded cube: the baseline marches exactly the
  // voxels a plain volume renderer would hold.
  std::vector<uint8_t> s, l;
  llo.decodeCube(s, l);
  const int edge = llo.treeEdge();
  auto upload = [&](gl::Texture& tex, GLenum internal, GLenum format, const std::vector<uint8_t>& data, GLenum filter) {
    tex = gl::createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(tex.get(), 1, internal, dims_.x, dims_.y, dims_.z);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, edge);
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, edge);
    glTextureSubImage3D(tex.get(), 0, 0, 0, 0, dims_.x, dims_.y, dims_.z, format, GL_UNSIGNED_BYTE, data.data());
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
    glTextureParameteri(tex.get(), GL_TEXTURE_MIN_FILTER, filter);
    glTextureParameteri(tex.get(), GL_TEXTURE_MAG_FILTER, filter);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
      glTextureParameteri(tex.get(), w, GL_CLAMP_TO_EDGE);
  };
  upload(volume_, GL_R8, GL_RED, s, GL_LINEAR);
  const size_t voxels = size_t(dims_.x) * size_t(dims_.y) * size_t(dims_.z);
  if (has_labels_) {
    upload(labels_, GL_R8UI, GL_RED_INTEGER, l, GL_NEAREST);
  } else {
    labels_ = gl::createTexture(GL_TEXTURE_3D);  // every label is 0: a 1-texel stand-in
    glTextureStorage3D(labels_.get(), 1, GL_R8UI, 1, 1, 1);
  }
  bytes_ = voxels * (has_labels_ ? 2 : 1) + lut_.bytes();
  setupProxyVao(vao_, cube_, instance_buf_);
  // A cube proxy enclosing the scan; the shader clips each ray to the scan's box.
  const float box[8] = {0, 0, 0, float(std::max({dims_.x, dims_.y, dims_.z})), 0, 0, 0, 0};
  glNamedBufferStorage(instance_buf_.get(), sizeof(box), box, 0);
  glVertexArrayVertexBuffer(vao_.get(), 1, instance_buf_.get(), 0, sizeof(box));
  gl::check("NaiveRenderer");
}

size_t NaiveRenderer::denseBytes(const Llo& llo) noexcept {
  const glm::ivec3 d = llo.meta().dims;
  return size_t(d.x) * size_t(d.y) * size_t(d.z) * (llo.meta().has_labels ? 2 : 1);
}

void NaiveRenderer::setTransferFunction(const TransferFunction& tf) { tf_ = tf; }

gl::Program NaiveRenderer::compile(bool lit) const {
  const bool pre = classification_ == Classification::kPre;
  return gl::Program(gl::program(shaders::naiveRecipe(lit, pre, has_labels_)));
}

void NaiveRenderer::setClassification(Classification c) {
  if (c == classification_) return;
  classification_ = c;
  prog_ = compile(false);
  if (prog_lit_.get()) prog_lit_ = compile(true);
}

void NaiveRenderer::setLighting(const Lighting& light) {
  if (light.on && !prog_lit_.get()) prog_lit_ = compile(true);
  light_ = light;
}

void NaiveRenderer::draw(const Camera& cam, const std::vector<Instrument>& instruments, double step, FrameTarget& target) {
  instruments_.draw(cam, instruments, target);
  target.beginVolume();
  glUseProgram((light_.on ? prog_lit_ : prog_).get());
  setVolumeUniforms(view_, cam, tf_, step, spacing_, lut_, target, light_);
  glBindTextureUnit(MS_UNIT_SAMPLES, volume_.get());
  glBindTextureUnit(MS_UNIT_LABELS, labels_.get());
  VolumeBlockData v;
  v.dims = glm::vec3(dims_);
  v.early_termination = early_termination_ ? 1 : 0;
  block_.write(v);
  if (classification_ == Classification::kPre) {
    preint_.upload(tf_, step, has_labels_);
    preint_.bind();
  }
  glBindVertexArray(vao_.get());
  glDrawArraysInstanced(GL_TRIANGLES, 0, GLsizei(unitCube().size()), 1);
  gl::check("NaiveRenderer::draw");
}

}  // namespace microsim
