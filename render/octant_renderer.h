#pragma once
// The paper's texture-based octant renderer on OpenGL 4.5. Proxy cubes are drawn in
// the octree's display order (front to back with "under" blending, which composites
// as back to front does) in instanced draws; the fragment shader composites the ray
// segment inside its cube, from the brick atlas for voxel leaves and in closed form
// for mean-only leaves. White octants are not stored and octants the transfer
// function makes transparent are skipped. Opaque instruments are drawn first; the
// volume stops at their distance.
//
// Three kinds of proxy, the same picture:
// - kLeaves: one cube per visible leaf, as the paper draws them.
// - kRegions (default): one cube per region, the octree node of regionEdge() voxels
//   (or a bigger leaf), holding visible leaves. Its fragment walks the region's cells
//   through the CellTable, skipping invisible cells and stopping once opaque. Far
//   fewer, larger fragments: on llvmpipe a frame of ch2 costs a third to a half of the
//   leaf proxies' (docs/BENCHMARKS.md).
// - kDense (the default where the scan fits the texture budget): the scan as one dense
//   3D texture, kept current by re-sending the boxes of changed leaves; the octree only
//   leaps over invisible space (the outer faces of the visible blocks bound each
//   pixel's ray: render/ray_bounds.h) and each pixel marches between its bounds in one
//   fragment, stopping once opaque. A sample costs what the naive renderer's does.
//   With level of detail (on by default, render/level_of_detail.h), each ray samples
//   the mip level its pixel's footprint and the scan's detail allow, stepping that
//   level's voxel. The atlas kinds sample level 0.
//
// The texture budget: the dense renderer where the dense scan fits it (kAuto), else
// the atlas; where the atlas's bricks do not fit it either, the atlas is paged
// (render/brick_atlas.h). A paged draw's rays report the cells they enter (a shader
// storage buffer, one word a cell, read back after the draw: what the rays reached
// before they stopped, not every brick in the frustum); the bricks there that are not
// resident were drawn as their means, and go up after the draw (up to
// PagedAtlasBackend::kMaxUploadsPerDraw), evicting those least recently used. So a new view settles over
// a few frames. Edits to a brick that is not resident stay in the LLO until it goes up.
//
// Where the voxels live is the backend's (render/volume_backend.h): DenseBackend,
// AtlasBackend or PagedAtlasBackend, each owning its textures, residency and level of
// detail. The renderer keeps the transfer function and each node's visibility, the
// programs, the instruments and the frame.
//
// Render thread; GL context current. Allocates at construction and when the tree
// grows; a frame allocates only when the visible set outgrows its buffers.
#include <algorithm>
#include <memory>
#include <span>
#include <vector>

#include "render/brick_atlas.h"
#include "render/display_order.h"
#include "render/fluid_volume.h"
#include "render/frame.h"
#include "render/volume_backend.h"

namespace microsim {

const char* proxiesName(Proxies p) noexcept;  // "leaves", "regions", "dense", "auto"
// How a kind's lit samples differentiate the field (render/lighting.h): the dense
// renderer's central difference, or the atlas kinds' tetrahedral one (kAuto: resolve first).
constexpr GradientStencil gradientStencil(Proxies p) noexcept {
  return p == Proxies::kDense ? GradientStencil::kCentral : GradientStencil::kTetrahedral;
}

class OctantRenderer {
 public:
  static constexpr int kDefaultRegionEdge = 64;  // kRegions [voxels]
  static constexpr int kDefaultBlockEdge = 8;    // kDense: the ray bounds' blocks [voxels]
  // `region_edge` (a power of two, at least the brick edge; 0: the kind's default) is
  // the region of kRegions or the block of kDense; `borders` picks how the atlas keeps
  // filtering seamless (render/brick_atlas.h; kLeaves and kRegions only).
  // `texture_budget` [bytes] picks kAuto's kind and, for the atlas, whether it pages;
  // a budget too small for kDense (when asked for) or for kMinPagedSlots slots throws
  // GlError, naming the budget.
  explicit OctantRenderer(const Llo& llo, Proxies proxies = Proxies::kAuto, int region_edge = 0,
                          AtlasBorders borders = AtlasBorders::kCopied, size_t texture_budget = kDefaultTextureBudget);
  static constexpr size_t kMinPagedSlots = microsim::kMinPagedSlots;  // paged atlas: the fewest slots worth paging into
  // The texture budget [bytes] that holds an atlas of `slots` slots for `llo` beside its
  // cell table and transfer-function LUT.
  static size_t atlasBudgetFor(const Llo& llo, AtlasBorders borders, size_t slots) noexcept {
    return microsim::atlasBudgetFor(llo, borders, slots);
  }

  // A frame of several views (the two eyes and the supervisor): a paged atlas evicts
  // no brick any view of the current frame used. Call once before a frame's draws; a
  // caller that never calls it makes each draw() a frame of its own.
  void beginFrame() noexcept {
    backend_->beginFrame();
    explicit_frames_ = true;
  }
  // Paged atlas: the draws that follow may evict only bricks unused for at least this
  // many frames (default 1: none a view of this frame used). A view drawn in bands (the
  // supervisor's, a band a frame) sets its band count, so that over budget it neither
  // takes the bricks its other bands hold nor those of a view drawn every frame (the
  // trainee's eyes); those views set 1 again.
  void setEvictionAge(int frames) noexcept { backend_->setEvictionAge(frames); }
  // Paged atlas, after a draw: bricks its rays reached that it showed as their means
  // (0 once the resident set has settled; it stays above 0 where the budget cannot hold
  // what the view reaches). The next draw of the view has those that fitted.
  size_t bricksMissing() const noexcept { return backend_->bricksMissing(); }
  bool paged() const noexcept { return backend_->paged(); }
  size_t textureBudget() const noexcept { return budget_; }
  // Paged atlas: bricks sent into a slot and evicted since construction.
  size_t bricksPagedIn() const noexcept { return backend_->bricksPagedIn(); }
  size_t bricksEvicted() const noexcept { return backend_->bricksEvicted(); }
  void setTransferFunction(const Llo& llo, const TransferFunction& tf);
  // Gradient lighting (render/lighting.h); off by default. The first time it is
  // turned on the lit program is compiled.
  void setLighting(const Lighting& light);
  const Lighting& lighting() const noexcept { return light_; }
  // Lit, kDense: makes the gradient texture (and its levels) now, rather than in the
  // first lit draw, which would otherwise stall (a simulator's first frame). Nothing
  // where it exists or the view is unlit. Allocates.
  void prepareLighting(const Llo& llo);
  // Level of detail (kDense, render/level_of_detail.h): on by default, each ray samples
  // the mip level its pixel's footprint asks for; off, every ray samples level 0 with
  // the caller's step. Recompiles the dense programs.
  void setLevelOfDetail(bool on);
  bool levelOfDetail() const noexcept { return lod_ && backend_->levelsHeld() > 1; }
  // The coarsest level a ray of the last dense draw could sample (0: full detail only).
  int maxLevelDrawn() const noexcept { return backend_->maxLevelDrawn(); }
  // Mip levels the dense scan holds (1 for the atlas kinds, which sample level 0).
  int levelsHeld() const noexcept { return backend_->levelsHeld(); }
  // The coarsest level that holds the scan's detail (DenseVolume::detailLevel(); 0 for
  // the atlas kinds): no ray samples finer.
  int detailLevel() const noexcept { return backend_->detailLevel(); }
  // How rays classify (render/preintegration.h): pre-integrated by default for kDense;
  // kLeaves and kRegions classify each sample, and refuse kPre (GlError).
  void setClassification(Classification c);
  Classification classification() const noexcept { return classification_; }

  using BorderHints = microsim::BorderHints;  // what an edit knows about its neighbours' borders
  // After edits to `llo`: `changed` are leaves whose voxels or stats changed,
  // `topology` the roots of subtrees whose shape changed (a split leaf, a replaced
  // subtree). Re-uploads only the affected bricks and the borders that mirror them:
  // without hints, every neighbour of `changed` and `topology`; with them, only those
  // the hints name. Returns the bytes uploaded.
  // The operating field's picture (scene/fluid/): the dense renderer draws its blood,
  // rinse and char; the atlas renderers do not (false). Sends what changed; `bytes` gets
  // how much. Render thread; GL current; allocates the texture on first use.
  bool setField(const std::vector<FieldVoxel>& picture, size_t* bytes = nullptr);
  const FluidVolume* fluid() const noexcept { return backend_->fluid(); }
  size_t applyChanges(const Llo& llo, std::span<const uint32_t> changed, std::span<const CodeKey> topology,
                      const BorderHints* hints = nullptr);

  void draw(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments, double step_mm,
            FrameTarget& target);
  // A picture that does not wait for a later frame (a saved picture, a snapshot): draws,
  // and with a paged atlas draws again while bricks were missing and more went up, at
  // most `max_draws` times. Returns the draws made.
  int drawSettled(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments, double step_mm,
                  FrameTarget& target, int max_draws = 32);

  Proxies proxies() const noexcept { return backend_->proxies(); }
  int regionEdge() const noexcept { return region_edge_; }
  // Proxy cubes drawn in the last frame (leaves or regions, by proxies()).
  size_t octantsDrawn() const noexcept { return backend_->drawn(); }
  size_t octantsCulled() const noexcept { return backend_->culled(); }
  // Bricks in the atlas (kDense: 0, it holds none).
  size_t bricksResident() const noexcept { return backend_->bricksResident(); }
  // Atlas, cell table and transfer-function LUT; for kDense the dense scan, the LUT and
  // the pre-integration table.
  size_t textureBytes() const noexcept {
    return backend_->textureBytes() + lut_.bytes() + (classification_ == Classification::kPre ? preint_.bytes() : 0);
  }
  size_t bytesUploadedTotal() const noexcept { return uploaded_; }
  // Upload calls so far, atlas and cell table, or dense texture (applyChanges() sends
  // few, large ones).
  size_t uploadCallsTotal() const noexcept { return backend_->uploadCalls(); }
  // Bytes a rebuild of `llo`'s textures sends: every brick's slot, or the dense scan.
  size_t wholeUploadBytes(const Llo& llo) const noexcept { return backend_->wholeUploadBytes(llo); }
  // Bytes one brick takes when sent: its atlas slot, or its voxels in the dense scan.
  size_t bytesPerBrick() const noexcept { return backend_->bytesPerBrick(); }
  // The leaves' display order (kLeaves, kRegions; empty for kDense, which draws none).
  const DisplayOrder& displayOrder() const noexcept {
    static const DisplayOrder kNone;
    const DisplayOrder* o = backend_->displayOrder();
    return o ? *o : kNone;
  }

 private:
  gl::Program compile(bool lit) const;
  void refreshVisibility(const Llo& llo, uint32_t node);
  void ensureNodeTables(const Llo& llo);

  int region_edge_;
  std::unique_ptr<VolumeBackend> backend_;
  LutTexture lut_;
  ViewBlock view_;
  PreintTexture preint_;
  Classification classification_ = Classification::kPost;
  bool lod_ = true;
  InstrumentPass instruments_;
  gl::Program prog_, prog_lit_;  // the backend's ray program, unlit and lit
  TransferFunction tf_;
  Lighting light_;
  std::vector<uint8_t> visible_;
  size_t uploaded_ = 0;
  size_t budget_ = kDefaultTextureBudget;
  bool explicit_frames_ = false;
};

// The benchmark's baseline: the whole scan (its own extent, not the LLO's padded
// cube) as one 3D texture, ray-marched through every sample of the scan's box (no empty-space skipping, no octree), with the
// same sampling, transfer function and instruments.
class NaiveRenderer {
 public:
  explicit NaiveRenderer(const Llo& llo);
  void setTransferFunction(const TransferFunction& tf);
  void setEarlyTermination(bool on) noexcept { early_termination_ = on; }
  void setLighting(const Lighting& light);  // as OctantRenderer::setLighting
  // Post-classification by default (the plain baseline); kPre as the dense renderer.
  void setClassification(Classification c);
  Classification classification() const noexcept { return classification_; }
  void draw(const Camera& cam, const std::vector<Instrument>& instruments, double step_mm, FrameTarget& target);
  // Resident bytes: the scan's voxels (and labels), plus the transfer function's LUT.
  size_t textureBytes() const noexcept { return bytes_; }
  // Bytes of the scan held densely at its own extent (labels included), no LUT.
  static size_t denseBytes(const Llo& llo) noexcept;

 private:
  gl::Program compile(bool lit) const;
  gl::Texture volume_, labels_;
  LutTexture lut_;
  ViewBlock view_;
  VolumeBlock block_;
  PreintTexture preint_;
  Classification classification_ = Classification::kPost;
  InstrumentPass instruments_;
  gl::Program prog_, prog_lit_;
  gl::Buffer cube_, instance_buf_;
  gl::VertexArray vao_;
  TransferFunction tf_;
  Lighting light_;
  glm::dvec3 spacing_;
  glm::ivec3 dims_;
  bool has_labels_;
  size_t bytes_ = 0;
  bool early_termination_ = false;
};

}  // namespace microsim
