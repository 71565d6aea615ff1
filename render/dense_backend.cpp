#include "render/dense_backend.h"

#include <algorithm>

#include "render/level_of_detail.h"
#include "render/proxy_cube.h"
#include "render/shader_programs.h"
#include "render/shaders/bindings.h"

namespace microsim {

DenseBackend::DenseBackend(const Llo& llo, int block_edge)
    : dense_(std::make_unique<DenseVolume>(llo)),
      bounds_(std::make_unique<RayBounds>(llo, block_edge)),
      brick_bytes_(llo.brickVoxels() * (llo.meta().has_labels ? 2 : 1)),
      brick_voxels_(llo.brickVoxels()) {
  built_bytes_ = dense_->bytes();
  setupProxyVao(vao_, cube_, instance_buf_);
  // One cube enclosing the scan; the shader clips each ray to the scan's box.
  const glm::ivec3 d = llo.meta().dims;
  const ProxyInstance box{{0, 0, 0, float(std::max({d.x, d.y, d.z}))}, {0, 0, 0, 0}};
  glNamedBufferStorage(instance_buf_.get(), sizeof(box), &box, 0);
  glVertexArrayVertexBuffer(vao_.get(), 1, instance_buf_.get(), 0, sizeof(ProxyInstance));
}

gl::Program DenseBackend::compile(bool lit, Classification classification, bool level_of_detail) const {
  return gl::Program(gl::program(shaders::denseRecipe(lit, classification == Classification::kPre, dense_->hasLabels(),
                                                      level_of_detail && dense_->levels() > 1)));
}

size_t DenseBackend::visibilityChanged(const Llo&, std::span<const uint8_t>) {
  bounds_stale_ = true;
  return 0;
}

size_t DenseBackend::applyChanges(const Llo& llo, std::span<const uint8_t>, std::span<const uint32_t> changed,
                                  std::span<const CodeKey> topology, const BorderHints*) {
  // The voxels of what changed, and the blocks' visibility with them.
  const size_t bytes = dense_->upload(llo, changed, topology);
  bounds_stale_ = true;
  return bytes;
}

size_t DenseBackend::prepareLighting(const Llo& llo) {
  if (dense_->hasGradients()) return 0;
  const size_t before = dense_->bytes();
  dense_->enableGradients(llo);
  return dense_->bytes() - before;
}

bool DenseBackend::raysFromNear(const Camera& cam, const glm::dvec3& sp, const ViewFrusta& frusta) const {
  const double be = double(bounds_->blockEdge());
  const glm::dvec3 fwd = cam.forward();
  const double near = cam.nearPlane(), margin = glm::length(sp);
  for (const glm::ivec3& b : bounds_->visibleBlocks()) {
    const glm::dvec3 lo = (glm::dvec3(b) - 1.0) * sp, hi = (glm::dvec3(b) + be + 1.0) * sp;
    double dmin = 1e300;
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
      dmin = std::min(dmin, glm::dot(p - cam.eye, fwd));
    }
    if (dmin <= near + margin && frusta.meets(lo, hi)) return true;
  }
  return false;
}

size_t DenseBackend::draw(const VolumeDraw& d) {
  if (bounds_stale_) {
    bounds_->rebuild(d.llo, d.visible, fluid_ ? fluid_->occupiedBlocks() : std::span<const glm::ivec3>());
    bounds_stale_ = false;
  }
  const glm::dvec3 sp = d.llo.meta().spacing_mm;
  const double be = double(bounds_->blockEdge());
  // The faces of blocks the view meets.
  faces_in_view_.clear();
  culled_ = 0;
  for (const RayBounds::Face& f : bounds_->faces()) {
    const glm::dvec3 lo = (glm::dvec3(f.block_lo) - 1.0) * sp, hi = (glm::dvec3(f.block_lo) + be + 1.0) * sp;
    if (d.frusta.meets(lo, hi))
      faces_in_view_.push_back(f);
    else
      ++culled_;
  }
  drawn_ = faces_in_view_.size();
  const bool from_near = raysFromNear(d.cam, sp, d.frusta);
  bounds_->draw(d.cam, sp, faces_in_view_, d.target);
  d.target.beginVolume();
  max_level_ = 0;
  if (faces_in_view_.empty()) return 0;
  bindRayState(d, from_near);
  glBindVertexArray(vao_.get());
  glDrawArraysInstanced(GL_TRIANGLES, 0, GLsizei(unitCube().size()), 1);
  gl::check("DenseBackend::draw");
  return 0;
}

void DenseBackend::bindRayState(const VolumeDraw& d, bool from_near) {
  const glm::dvec3 sp = d.llo.meta().spacing_mm;
  glUseProgram(d.program.get());
  setVolumeUniforms(d.view, d.cam, d.tf, d.step_mm, sp, d.lut, d.target, d.light);
  glBindTextureUnit(MS_UNIT_SAMPLES, dense_->samples());
  glBindTextureUnit(MS_UNIT_LABELS, dense_->labels());
  glBindTextureUnit(MS_UNIT_BOUNDS, d.target.rayBoundsTexture());
  VolumeBlockData v;
  v.dims = glm::vec3(dense_->dims());
  v.texels = glm::vec3(dense_->texels());
  v.from_near = from_near ? 1 : 0;
  const bool fluid = fluid_ && fluid_->made() && !fluid_->occupiedBlocks().empty();
  v.has_fluid = fluid ? 1 : 0;
  if (fluid) glBindTextureUnit(MS_UNIT_FLUID, fluid_->texture());  // its own unit even when unused: no two sampler types share one
  if (d.light.on) glBindTextureUnit(MS_UNIT_GRADIENTS, dense_->gradients());
  // Level of detail: the coarsest level a ray of this view can sample bounds the
  // pre-integration tables built. The footprint is weighed against the voxel's widest
  // side: a level halves every axis, so an anisotropic scan's coarse axis decides.
  const double voxel = std::max(sp.x, std::max(sp.y, sp.z));
  max_level_ = levelOfDetail() ? coarsestLevelInView(d.cam, glm::dvec3(0.0), glm::dvec3(dense_->dims()) * sp, voxel,
                                                     dense_->detailLevel(), dense_->levels() - 1)
                               : 0;
  if (levelOfDetail()) {
    v.voxel_mm = float(voxel);
    v.min_lod = float(dense_->detailLevel());
    v.max_lod = float(max_level_);
  }
  if (d.classification == Classification::kPre) {
    d.preint.upload(d.tf, d.step_mm, d.llo.meta().has_labels, max_level_ + 1);
    d.preint.bind();
    if (levelOfDetail()) v.level_rows = float(d.preint.rows());
  }
  block_.write(v);
}

bool DenseBackend::setField(const std::vector<FieldVoxel>& picture, size_t* bytes) {
  if (!fluid_) fluid_ = std::make_unique<FluidVolume>(dense_->dims(), dense_->texels(), bounds_->blockEdge());
  const size_t sent = fluid_->update(picture);
  if (bytes) *bytes = sent;
  if (fluid_->occupiedChanged()) bounds_stale_ = true;
  return true;
}

}  // namespace microsim
