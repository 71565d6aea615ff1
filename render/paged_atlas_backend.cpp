#include "render/paged_atlas_backend.h"

#include <algorithm>

namespace microsim {
namespace {

constexpr uint32_t kNotEntered = 0xffffffffu;  // a cell's usage word before a draw (see proxy_prelude.glsl)

}  // namespace

PagedAtlasBackend::PagedAtlasBackend(const Llo& llo, Proxies proxies, int region_edge, AtlasBorders borders, size_t slots)
    : AtlasBackend(llo, proxies, region_edge, borders, slots) {
  // One word per cell: the nearest distance at which a draw's rays entered it (the
  // shader's feedback; kNotEntered where none did).
  const size_t cells = size_t(llo.cellsPerAxis());
  usage_shadow_.assign(cells * cells * cells, 0);
  usage_ = gl::createBuffer();
  glNamedBufferStorage(usage_.get(), GLsizeiptr(usage_shadow_.size() * sizeof(uint32_t)), nullptr, GL_DYNAMIC_STORAGE_BIT);
}

void PagedAtlasBackend::beforeDraw() {
  missing_ = 0;
  glClearNamedBufferData(usage_.get(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &kNotEntered);
}

void PagedAtlasBackend::bindFeedback() { glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, usage_.get()); }

size_t PagedAtlasBackend::afterDraw(const Llo& llo, std::span<const uint8_t> visible) {
  // What this draw's rays entered: the brick leaves among those cells are made
  // resident (the ones not yet resident were drawn as their means).
  const size_t n = usage_shadow_.size();
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);  // the shader's writes, before the read and the next clear
  glGetNamedBufferSubData(usage_.get(), 0, GLsizeiptr(n * sizeof(uint32_t)), usage_shadow_.data());
  // The nearest first: over budget, what the rays meet first is what shows.
  near_.clear();
  const int axis = llo.cellsPerAxis();
  for (size_t i = 0; i < n; ++i) {
    if (usage_shadow_[i] == kNotEntered) continue;
    const int x = int(i % size_t(axis)), y = int(i / size_t(axis) % size_t(axis)), z = int(i / (size_t(axis) * size_t(axis)));
    const uint32_t leaf = llo.leafAtCell(x, y, z);
    if (leaf != kNoNode && llo.node(leaf).kind == NodeKind::kBrick) near_.push_back({usage_shadow_[i], leaf});
  }
  std::sort(near_.begin(), near_.end());
  needed_.clear();
  for (const auto& [t, leaf] : near_) needed_.push_back(leaf);
  page_changed_.clear();
  const BrickAtlas::Residency r = atlas_->makeResident(llo, needed_, frame_, kMaxUploadsPerDraw, page_changed_, eviction_age_);
  size_t bytes = r.bytes;
  if (!page_changed_.empty()) bytes += cells_->update(llo, *atlas_, visible, page_changed_, {});
  missing_ = r.uploaded + r.missing;
  return bytes;
}

size_t PagedAtlasBackend::afterEdit(const Llo& llo, std::span<const uint8_t> visible, std::span<const uint32_t> changed) {
  page_changed_.clear();
  size_t bytes = atlas_->makeResident(llo, changed, frame_, kMaxUploadsPerDraw, page_changed_).bytes;
  if (!page_changed_.empty()) bytes += cells_->update(llo, *atlas_, visible, page_changed_, {});
  return bytes;
}

}  // namespace microsim
