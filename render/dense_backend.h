#pragma once
// The dense backend (Proxies::kDense): the scan as one dense 3D texture with its mip
// levels (render/dense_volume.h), kept current by re-sending the boxes of changed
// leaves; the octree only leaps over invisible space (the outer faces of the visible
// blocks bound each pixel's ray: render/ray_bounds.h) and each pixel marches between
// its bounds in one fragment, stopping once opaque. With level of detail each ray
// samples the level its pixel's footprint and the scan's detail allow. The one backend
// that pre-integrates and that draws the operating field (render/fluid_volume.h).
// Render thread; GL current.
#include <memory>
#include <vector>

#include "render/dense_volume.h"
#include "render/ray_bounds.h"
#include "render/volume_backend.h"

namespace microsim {

class DenseBackend final : public VolumeBackend {
 public:
  // block_edge: the ray bounds' block [voxels]. Sends the whole scan (uploadedAtBuild()).
  DenseBackend(const Llo& llo, int block_edge);

  Proxies proxies() const noexcept override { return Proxies::kDense; }
  gl::Program compile(bool lit, Classification classification, bool level_of_detail) const override;
  bool preintegrates() const noexcept override { return true; }
  int levelsHeld() const noexcept override { return dense_->levels(); }
  int detailLevel() const noexcept override { return dense_->detailLevel(); }
  int maxLevelDrawn() const noexcept override { return max_level_; }
  void setLevelOfDetail(bool on) noexcept override { lod_ = on; }

  size_t visibilityChanged(const Llo& llo, std::span<const uint8_t> visible) override;
  size_t applyChanges(const Llo& llo, std::span<const uint8_t> visible, std::span<const uint32_t> changed,
                      std::span<const CodeKey> topology, const BorderHints* hints) override;
  size_t prepareLighting(const Llo& llo) override;
  size_t draw(const VolumeDraw& d) override;
  bool setField(const std::vector<FieldVoxel>& picture, size_t* bytes) override;
  const FluidVolume* fluid() const noexcept override { return fluid_.get(); }

  size_t textureBytes() const noexcept override { return dense_->bytes(); }
  size_t uploadCalls() const noexcept override { return dense_->uploadCalls(); }
  size_t wholeUploadBytes(const Llo&) const noexcept override { return dense_->bytes(); }
  size_t bytesPerBrick() const noexcept override {
    return brick_bytes_ + (dense_->hasGradients() ? 4 * brick_voxels_ : 0);
  }

 private:
  bool levelOfDetail() const noexcept { return lod_ && dense_->levels() > 1; }
  // Whether a visible block the view meets crosses the near plane, where its entry face
  // would be clipped away: those rays start at the near plane (their exit still bounds them).
  bool raysFromNear(const Camera& cam, const glm::dvec3& spacing_mm, const ViewFrusta& frusta) const;
  // The march's textures and uniforms; the level of detail's range.
  void bindRayState(const VolumeDraw& d, bool from_near);

  std::unique_ptr<DenseVolume> dense_;
  std::unique_ptr<RayBounds> bounds_;
  std::unique_ptr<FluidVolume> fluid_;
  bool bounds_stale_ = true;
  bool lod_ = true;
  int max_level_ = 0;
  size_t brick_bytes_ = 0, brick_voxels_ = 0;
  std::vector<RayBounds::Face> faces_in_view_;
  VolumeBlock block_;
  gl::Buffer cube_, instance_buf_;
  gl::VertexArray vao_;
};

}  // namespace microsim
