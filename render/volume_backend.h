#pragma once
// The seam between the octant renderer (render/octant_renderer.h: the transfer
// function and each leaf's visibility, the instruments, the programs and the frame)
// and where the scan's voxels live on the GPU. A backend owns its textures, what is
// resident and at which level of detail, and draws the volume part of a view:
// - DenseBackend (render/dense_backend.h): the scan as one dense 3D texture with its
//   mip levels, each ray bounded by the visible blocks' faces; the only one that draws
//   the operating field's blood (setField);
// - AtlasBackend (render/atlas_backend.h): the bricks in an atlas with a cell table,
//   drawn as leaf or region proxy cubes in the octree's display order;
// - PagedAtlasBackend (render/paged_atlas_backend.h): the atlas under a texture budget
//   its bricks do not fit, paging in what the rays reached.
// makeVolumeBackend picks one for the proxies and the budget asked for. Render thread;
// GL context current. Construction and edits allocate; draws allocate only when the
// visible set outgrows their buffers.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "render/atlas_borders.h"
#include "render/display_order.h"
#include "render/fluid_volume.h"
#include "render/frame.h"
#include "render/gl_util.h"
#include "render/lighting.h"
#include "render/preintegration.h"
#include "render/transfer_function.h"
#include "render/view_frusta.h"
#include "scene/border_mask.h"
#include "scene/llo.h"

namespace microsim {

// What one proxy cube stands for.
enum class Proxies {
  kLeaves,   // one per visible leaf, as the paper draws them
  kRegions,  // one per region (octree node of the region edge) holding visible leaves
  kDense,    // the dense scan, each ray bounded by the visible blocks' faces
  kAuto,     // kDense where the dense scan fits the texture budget, else kRegions
};

// What an edit knows about its neighbours' borders (ApplyChanges has both).
struct BorderHints {
  std::span<const BorderChange> leaves;  // parallel to `changed`
  std::span<const CodeKey> roots;        // regions whose every neighbour needs borders
};

// One view's volume draw, as the renderer hands it to its backend (after the
// instruments, whose depth the rays stop at).
struct VolumeDraw {
  const Llo& llo;
  const Camera& cam;
  double step_mm;
  const ViewFrusta& frusta;
  FrameTarget& target;
  const gl::Program& program;  // the backend's, lit or not (compile())
  ViewBlock& view;
  const TransferFunction& tf;
  LutTexture& lut;  // the transfer function's, sent by setVolumeUniforms when it changed
  const Lighting& light;
  Classification classification;
  PreintTexture& preint;  // the pre-integration table (kPre)
  std::span<const uint8_t> visible;  // per node slot: 1 where the transfer function shows it
};

class VolumeBackend {
 public:
  virtual ~VolumeBackend() = default;
  virtual Proxies proxies() const noexcept = 0;
  // This backend's ray program in a variant (lit; pre-integrated; level of detail).
  virtual gl::Program compile(bool lit, Classification classification, bool level_of_detail) const = 0;
  // Whether the backend's rays can pre-integrate (render/preintegration.h) and sample
  // coarser levels (render/level_of_detail.h).
  virtual bool preintegrates() const noexcept { return false; }
  virtual int levelsHeld() const noexcept { return 1; }
  virtual int detailLevel() const noexcept { return 0; }
  virtual int maxLevelDrawn() const noexcept { return 0; }
  virtual void setLevelOfDetail(bool) noexcept {}

  // Every node's visibility changed (a new transfer function). Returns the bytes sent.
  virtual size_t visibilityChanged(const Llo& llo, std::span<const uint8_t> visible) = 0;
  // After edits: `changed` leaves and `topology` roots (OctantRenderer::applyChanges),
  // their visibility already refreshed. Returns the bytes sent.
  virtual size_t applyChanges(const Llo& llo, std::span<const uint8_t> visible, std::span<const uint32_t> changed,
                              std::span<const CodeKey> topology, const BorderHints* hints) = 0;
  // Lit draws need gradients: made now rather than in the first lit draw. Returns bytes.
  virtual size_t prepareLighting(const Llo&) { return 0; }
  // Draws the view's volume part; returns the bytes it sent (a paged atlas's bricks).
  virtual size_t draw(const VolumeDraw& d) = 0;

  // The operating field's blood, rinse and char (scene/fluid/): false where this
  // backend does not draw it. `bytes` gets what was sent.
  virtual bool setField(const std::vector<FieldVoxel>&, size_t* bytes) {
    if (bytes) *bytes = 0;
    return false;
  }
  virtual const FluidVolume* fluid() const noexcept { return nullptr; }

  // Residency under the texture budget (the paged atlas; nothing for the others).
  virtual void beginFrame() noexcept {}
  virtual void setEvictionAge(int) noexcept {}
  virtual bool paged() const noexcept { return false; }
  virtual size_t bricksMissing() const noexcept { return 0; }
  virtual size_t bricksPagedIn() const noexcept { return 0; }
  virtual size_t bricksEvicted() const noexcept { return 0; }
  virtual size_t bricksResident() const noexcept { return 0; }

  // Figures: texture held (without the renderer's LUT), upload calls and what a whole
  // upload or one brick sends; what the last draw drew and culled (proxy cubes, or the
  // dense renderer's ray-bound faces).
  virtual size_t textureBytes() const noexcept = 0;
  virtual size_t uploadCalls() const noexcept = 0;
  virtual size_t wholeUploadBytes(const Llo& llo) const noexcept = 0;
  virtual size_t bytesPerBrick() const noexcept = 0;
  size_t uploadedAtBuild() const noexcept { return built_bytes_; }  // what construction sent
  size_t drawn() const noexcept { return drawn_; }
  size_t culled() const noexcept { return culled_; }
  // The leaves' display order (the atlas kinds; the dense backend draws no leaves).
  virtual const DisplayOrder* displayOrder() const noexcept { return nullptr; }

 protected:
  size_t drawn_ = 0, culled_ = 0, built_bytes_ = 0;
};

// Bytes of texture a renderer may hold by default (kAuto's choice).
inline constexpr size_t kDefaultTextureBudget = size_t(1) << 30;
// The paged atlas's fewest slots worth paging into.
inline constexpr size_t kMinPagedSlots = 64;
// What kAuto resolves to for `llo` under `budget_bytes`.
Proxies autoProxies(const Llo& llo, size_t budget_bytes = kDefaultTextureBudget) noexcept;
// The texture budget [bytes] that holds an atlas of `slots` slots for `llo` beside its
// cell table and transfer-function LUT.
size_t atlasBudgetFor(const Llo& llo, AtlasBorders borders, size_t slots) noexcept;

// The backend for `proxies` (kAuto resolved: the dense scan where it fits the budget)
// with `edge` the region or ray-bound block edge. Throws GlError naming the budget where
// it holds neither the dense scan (when asked for) nor kMinPagedSlots atlas slots.
std::unique_ptr<VolumeBackend> makeVolumeBackend(const Llo& llo, Proxies proxies, int edge, AtlasBorders borders,
                                                 size_t texture_budget);

}  // namespace microsim
