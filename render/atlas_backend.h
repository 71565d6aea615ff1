#pragma once
// The atlas backend (Proxies::kLeaves and kRegions): every brick in a 3D texture atlas
// (render/brick_atlas.h) with a cell table (render/cell_table.h), drawn as proxy cubes
// in the octree's display order, front to back with "under" blending, in instanced
// batches with saturated pixels masked between them. kLeaves draws one cube per visible
// leaf, as the paper does; kRegions one per region (the octree node of the region
// edge) holding visible leaves, whose fragment walks the region's cells and stops once
// opaque. Every brick is resident; PagedAtlasBackend (render/paged_atlas_backend.h)
// is the same drawing under a budget the bricks do not fit. Samples level 0 only.
// Render thread; GL current.
#include <memory>
#include <vector>

#include "render/brick_atlas.h"
#include "render/cell_table.h"
#include "render/proxy_cube.h"
#include "render/volume_backend.h"

namespace microsim {

class AtlasBackend : public VolumeBackend {
 public:
  // region_edge: kRegions' region [voxels]; slots: 0 for every brick (and room to cut),
  // else the paged atlas's capacity. Sends every brick it holds (uploadedAtBuild()).
  AtlasBackend(const Llo& llo, Proxies proxies, int region_edge, AtlasBorders borders, size_t slots = 0);

  Proxies proxies() const noexcept override { return proxies_; }
  gl::Program compile(bool lit, Classification classification, bool level_of_detail) const override;
  size_t visibilityChanged(const Llo& llo, std::span<const uint8_t> visible) override;
  size_t applyChanges(const Llo& llo, std::span<const uint8_t> visible, std::span<const uint32_t> changed,
                      std::span<const CodeKey> topology, const BorderHints* hints) override;
  size_t draw(const VolumeDraw& d) override;

  size_t bricksResident() const noexcept override { return atlas_->residentBricks(); }
  size_t textureBytes() const noexcept override { return atlas_->textureBytes() + cells_->bytes(); }
  size_t uploadCalls() const noexcept override { return atlas_->uploadCalls() + cells_->uploadCalls(); }
  size_t wholeUploadBytes(const Llo& llo) const noexcept override { return atlas_->bytesPerSlot() * llo.brickCount(); }
  size_t bytesPerBrick() const noexcept override { return atlas_->bytesPerSlot(); }
  const DisplayOrder* displayOrder() const noexcept override { return &order_; }

 protected:
  // The paged atlas's share of a draw and an edit: none here.
  virtual void beforeDraw() {}
  virtual void bindFeedback() {}
  virtual size_t afterDraw(const Llo&, std::span<const uint8_t>) { return 0; }
  virtual size_t afterEdit(const Llo&, std::span<const uint8_t>, std::span<const uint32_t>) { return 0; }

  std::unique_ptr<BrickAtlas> atlas_;
  std::unique_ptr<CellTable> cells_;

 private:
  // The visible octants that meet the frusta, front to back, into instances_.
  void collectInstances(const VolumeDraw& d);
  // Draws instances_ in batches, masking saturated pixels between them.
  void drawInstances(const VolumeDraw& d);

  Proxies proxies_;
  int region_edge_;
  bool labels_;
  DisplayOrder order_;
  std::vector<uint32_t> scratch_order_;
  std::vector<ProxyInstance> instances_;
  size_t instance_capacity_ = 0;
  VolumeBlock block_;
  gl::Buffer cube_, instance_buf_;
  gl::VertexArray vao_;
};

}  // namespace microsim
