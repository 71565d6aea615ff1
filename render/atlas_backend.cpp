#include "render/atlas_backend.h"

#include <algorithm>

#include "render/shader_programs.h"
#include "render/shaders/bindings.h"

namespace microsim {
namespace {

// Batches start small and grow by a quarter: the front-most octants saturate many
// pixels, and a fresh mask then spares the batches behind them (measured on llvmpipe:
// 16 and x1.25 beat 256 and x2 by 1.5-2.5x on a microscope close-up).
constexpr size_t kFirstBatch = 16;

}  // namespace

AtlasBackend::AtlasBackend(const Llo& llo, Proxies proxies, int region_edge, AtlasBorders borders, size_t slots)
    : atlas_(std::make_unique<BrickAtlas>(llo, borders, slots)),
      cells_(std::make_unique<CellTable>(llo)),
      proxies_(proxies),
      region_edge_(region_edge),
      labels_(llo.meta().has_labels) {
  order_.rebuild(llo);
  setupProxyVao(vao_, cube_, instance_buf_);
  built_bytes_ = atlas_->uploadAll(llo);
  glVertexArrayVertexBuffer(vao_.get(), 1, instance_buf_.get(), 0, sizeof(ProxyInstance));
}

gl::Program AtlasBackend::compile(bool lit, Classification, bool) const {
  return gl::Program(gl::program(shaders::proxyRecipe(proxies_ != Proxies::kLeaves, atlas_->border(), lit, atlas_->paged(), labels_)));
}

size_t AtlasBackend::visibilityChanged(const Llo& llo, std::span<const uint8_t> visible) {
  return cells_->updateAll(llo, *atlas_, visible);
}

size_t AtlasBackend::applyChanges(const Llo& llo, std::span<const uint8_t> visible, std::span<const uint32_t> changed,
                                  std::span<const CodeKey> topology, const BorderHints* hints) {
  if (!topology.empty()) order_.replaceSubtrees(llo, topology);
  size_t bytes = hints ? atlas_->uploadChanged(llo, changed, hints->roots, hints->leaves)
                       : atlas_->uploadChanged(llo, changed, topology);
  bytes += afterEdit(llo, visible, changed);
  // The cell table follows: a leaf's kind, slot, mean or visibility may have changed.
  bytes += cells_->update(llo, *atlas_, visible, changed, topology);
  return bytes;
}

size_t AtlasBackend::draw(const VolumeDraw& d) {
  collectInstances(d);
  drawn_ = instances_.size();
  d.target.beginVolume();
  beforeDraw();
  if (!instances_.empty()) drawInstances(d);
  return afterDraw(d.llo, d.visible);
}

void AtlasBackend::collectInstances(const VolumeDraw& d) {
  const Llo& llo = d.llo;
  instances_.clear();
  const glm::dvec3 sp = llo.meta().spacing_mm;
  culled_ = 0;
  // Region mode: a leaf smaller than the region edge stands in for its region. A
  // subtree's leaves are contiguous in any display order, so a region's leaves come
  // one after another and the region is emitted once, at its first visible leaf.
  glm::ivec4 last_region(-1);
  auto add = [&](uint32_t i) {
    if (!d.visible[i]) return;
    const LloNode& n = llo.node(i);
    glm::ivec3 o = llo.nodeOrigin(n);
    int edge = llo.nodeEdge(n);
    if (proxies_ == Proxies::kRegions) {
      if (edge < region_edge_) {
        o &= ~(region_edge_ - 1);
        edge = region_edge_;
      }
      if (glm::ivec4(o, edge) == last_region) return;
      last_region = glm::ivec4(o, edge);
    }
    if (!d.frusta.meets(glm::dvec3(o) * sp, glm::dvec3(o + edge) * sp)) {
      ++culled_;
      return;
    }
    uint32_t kind = uint32_t(n.kind), slot = 0;
    if (n.kind == NodeKind::kBrick) {
      if (const uint32_t s = atlas_->slotOf(n.brick); s != BrickAtlas::kNoSlot) {
        const glm::ivec3 c = atlas_->slotCell(s);
        slot = uint32_t(c.x) | uint32_t(c.y) << 10 | uint32_t(c.z) << 20;
      } else {
        kind = uint32_t(NodeKind::kMean);  // not resident (paged): its mean stands in
      }
    }
    instances_.push_back({{float(o.x), float(o.y), float(o.z), float(edge)}, {kind, slot, n.mean, n.label}});
  };
  // The display order is back to front; drawing it reversed (front to back, "under"
  // blending) lets saturated pixels be masked between batches.
  if (d.cam.projection == Projection::kParallel) {
    const std::vector<DisplayOrder::Entry>& order = order_.parallel(DisplayOrder::viewClass(d.cam.forward()));
    for (auto it = order.rbegin(); it != order.rend(); ++it) add(it->node);
  } else {
    scratch_order_.clear();
    DisplayOrder::perspective(llo, d.cam.eye / llo.meta().spacing_mm, scratch_order_);
    for (auto it = scratch_order_.rbegin(); it != scratch_order_.rend(); ++it) add(*it);
  }
}

void AtlasBackend::drawInstances(const VolumeDraw& d) {
  const GLsizeiptr bytes = GLsizeiptr(instances_.size() * sizeof(ProxyInstance));
  if (instances_.size() > instance_capacity_) {
    instance_capacity_ = instances_.size() * 3 / 2;
    glNamedBufferData(instance_buf_.get(), GLsizeiptr(instance_capacity_ * sizeof(ProxyInstance)), nullptr, GL_STREAM_DRAW);
  }
  glNamedBufferSubData(instance_buf_.get(), 0, bytes, instances_.data());
  const GLuint p = d.program.get();
  glUseProgram(p);
  setVolumeUniforms(d.view, d.cam, d.tf, d.step_mm, d.llo.meta().spacing_mm, d.lut, d.target, d.light);
  glBindTextureUnit(MS_UNIT_SAMPLES, atlas_->samples());
  glBindTextureUnit(MS_UNIT_LABELS, atlas_->labels());
  // Region proxies walk the cell table; a borderless atlas reads neighbours through it.
  glBindTextureUnit(MS_UNIT_CELLS, cells_->texture());
  VolumeBlockData v;
  v.slot_edge = atlas_->slotEdge();
  v.atlas_size = glm::vec3(atlas_->sizeTexels());
  v.cells_axis = cells_->cellsPerAxis();
  v.brick_edge = d.llo.brickEdge();
  block_.write(v);
  bindFeedback();
  glBindVertexArray(vao_.get());
  // Batches of octants with the saturation mask refreshed between them.
  size_t first = 0, batch = kFirstBatch;
  while (first < instances_.size()) {
    const size_t count = std::min(batch, instances_.size() - first);
    glDrawArraysInstancedBaseInstance(GL_TRIANGLES, 0, GLsizei(unitCube().size()), GLsizei(count), GLuint(first));
    first += count;
    batch += batch / 4;
    if (first < instances_.size()) {
      d.target.maskSaturated();
      glUseProgram(p);
      glBindVertexArray(vao_.get());
    }
  }
  gl::check("AtlasBackend::draw");
}

}  // namespace microsim
