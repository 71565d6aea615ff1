#include "render/volume_backend.h"

#include <algorithm>
#include <string>

#include "render/atlas_backend.h"
#include "render/dense_backend.h"
#include "render/dense_volume.h"
#include "render/paged_atlas_backend.h"

namespace microsim {
namespace {

std::string megabytes(size_t bytes) { return std::to_string((bytes + (size_t(1) << 20) - 1) >> 20) + " MB"; }

// What the atlas holds besides its slots: the cell table and the transfer function's LUT.
size_t atlasFixedBytes(const Llo& llo) {
  const size_t cells = size_t(llo.cellsPerAxis());
  return cells * cells * cells * sizeof(uint32_t) + LutTexture::bytesFor(llo.meta().has_labels);
}

}  // namespace

size_t atlasBudgetFor(const Llo& llo, AtlasBorders borders, size_t slots) noexcept {
  return atlasFixedBytes(llo) + slots * BrickAtlas::slotBytes(llo, borders);
}

Proxies autoProxies(const Llo& llo, size_t budget) noexcept {
  return DenseVolume::bytesFor(llo) + size_t(TransferFunction::kIntensities) * TransferFunction::kLabels * 16 <= budget
             ? Proxies::kDense
             : Proxies::kRegions;
}

std::unique_ptr<VolumeBackend> makeVolumeBackend(const Llo& llo, Proxies proxies, int edge, AtlasBorders borders,
                                                 size_t budget) {
  if (proxies == Proxies::kAuto) proxies = autoProxies(llo, budget);
  if (proxies == Proxies::kDense) {
    if (autoProxies(llo, budget) != Proxies::kDense)
      throw GlError("the dense scan needs " + megabytes(DenseVolume::bytesFor(llo)) + " of texture, over the texture budget of " +
                    megabytes(budget) + " (use the atlas: --proxies regions or auto)");
    return std::make_unique<DenseBackend>(llo, edge);
  }
  // Page the atlas where its bricks (and an eighth more for cutting) would not fit.
  const size_t slot = BrickAtlas::slotBytes(llo, borders);
  const size_t fixed = atlasBudgetFor(llo, borders, 0);
  const size_t whole = (llo.brickCount() + llo.brickCount() / 8 + 1) * slot;
  if (fixed + whole <= budget) return std::make_unique<AtlasBackend>(llo, proxies, edge, borders);
  const size_t capacity = budget > fixed ? (budget - fixed) / slot : 0;
  if (capacity < kMinPagedSlots)
    throw GlError("a texture budget of " + megabytes(budget) + " holds " + std::to_string(capacity) +
                  " bricks beside the cell table; the brick atlas needs at least " + std::to_string(kMinPagedSlots) + " (" +
                  megabytes(fixed + kMinPagedSlots * slot) + ")");
  return std::make_unique<PagedAtlasBackend>(llo, proxies, edge, borders, capacity);
}

}  // namespace microsim
