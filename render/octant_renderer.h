#pragma once
// The paper's texture-based octant renderer on OpenGL 4.5: every visible LLO leaf is
// a proxy cube drawn back to front in one instanced draw (instance order is blending
// order); the fragment shader composites the ray segment inside its cube, from the
// brick atlas for voxel leaves and in closed form for mean-only leaves. White octants
// are not stored and octants the transfer function makes transparent are skipped.
// Opaque instruments are drawn first; the volume stops at their distance.
//
// Render thread; GL context current. Allocates at construction and when the tree
// grows; a frame allocates only when the visible set outgrows its buffers.
#include <span>
#include <vector>

#include "render/brick_atlas.h"
#include "render/display_order.h"
#include "render/frame.h"

namespace microsim {

class OctantRenderer {
 public:
  explicit OctantRenderer(const Llo& llo);
  void setTransferFunction(const Llo& llo, const TransferFunction& tf);

  // After edits to `llo`: `changed` are leaves whose voxels or stats changed,
  // `topology` the roots of subtrees whose shape changed (a split leaf, a replaced
  // subtree). Re-uploads only the affected bricks; returns the bytes uploaded.
  size_t applyChanges(const Llo& llo, std::span<const uint32_t> changed, std::span<const CodeKey> topology);

  void draw(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments, double step_mm,
            FrameTarget& target);

  size_t octantsDrawn() const noexcept { return drawn_; }
  size_t octantsCulled() const noexcept { return culled_; }
  size_t bricksResident() const noexcept { return atlas_.residentBricks(); }
  size_t textureBytes() const noexcept { return atlas_.textureBytes() + LutTexture::kBytes; }
  size_t bytesUploadedTotal() const noexcept { return uploaded_; }
  size_t bytesPerBrick() const noexcept { return atlas_.bytesPerSlot(); }
  const DisplayOrder& displayOrder() const noexcept { return order_; }

 private:
  struct Instance {
    float box[4];
    uint32_t data[4];
  };
  void refreshVisibility(const Llo& llo, uint32_t node);
  void ensureNodeTables(const Llo& llo);

  DisplayOrder order_;
  BrickAtlas atlas_;
  LutTexture lut_;
  InstrumentPass instruments_;
  gl::Program prog_;
  gl::Buffer cube_, instance_buf_;
  gl::VertexArray vao_;
  TransferFunction tf_;
  std::vector<uint8_t> visible_;
  std::vector<uint32_t> scratch_order_;
  std::vector<Instance> instances_;
  size_t instance_capacity_ = 0;
  size_t drawn_ = 0, culled_ = 0;
  size_t uploaded_ = 0;
};

// The benchmark's baseline: the whole cube as one 3D texture, ray-marched through
// every sample of the volume's box (no empty-space skipping, no octree), with the
// same sampling, transfer function and instruments.
class NaiveRenderer {
 public:
  explicit NaiveRenderer(const Llo& llo);
  void setTransferFunction(const TransferFunction& tf);
  void setEarlyTermination(bool on) noexcept { early_termination_ = on; }
  void draw(const Camera& cam, const std::vector<Instrument>& instruments, double step_mm, FrameTarget& target);
  size_t textureBytes() const noexcept { return bytes_; }

 private:
  gl::Texture volume_, labels_;
  LutTexture lut_;
  InstrumentPass instruments_;
  gl::Program prog_;
  gl::Buffer cube_, instance_buf_;
  gl::VertexArray vao_;
  TransferFunction tf_;
  glm::dvec3 spacing_;
  int edge_;
  size_t bytes_ = 0;
  bool early_termination_ = false;
};

}  // namespace microsim
