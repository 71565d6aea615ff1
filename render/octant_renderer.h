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
// kMaxUploadsPerDraw), evicting those least recently used. So a new view settles over
// a few frames. Edits to a brick that is not resident stay in the LLO until it goes up.
//
// Render thread; GL context current. Allocates at construction and when the tree
// grows; a frame allocates only when the visible set outgrows its buffers.
#include <algorithm>
#include <span>
#include <vector>

#include <memory>

#include "render/brick_atlas.h"
#include "render/cell_table.h"
#include "render/dense_volume.h"
#include "render/fluid_volume.h"
#include "render/ray_bounds.h"
#include "render/display_order.h"
#include "render/frame.h"

namespace microsim {

// What one proxy cube stands for.
enum class Proxies {
  kLeaves,   // one per visible leaf, as the paper draws them
  kRegions,  // one per region (octree node of the region edge) holding visible leaves
  kDense,    // the dense scan, each ray bounded by the visible blocks' faces
  kAuto,     // kDense where the dense scan fits the texture budget, else kRegions
};
// Bytes of texture a renderer may hold by default (kAuto's choice).
inline constexpr size_t kDefaultTextureBudget = size_t(1) << 30;
const char* proxiesName(Proxies p) noexcept;  // "leaves", "regions", "dense", "auto"
// What kAuto resolves to for `llo` under `budget_bytes`.
Proxies autoProxies(const Llo& llo, size_t budget_bytes = kDefaultTextureBudget) noexcept;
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
  static constexpr size_t kMaxUploadsPerDraw = 4096;  // paged atlas: bricks sent per draw, at most
  static constexpr size_t kMinPagedSlots = 64;        // paged atlas: the fewest slots worth paging into
  // The texture budget [bytes] that holds an atlas of `slots` slots for `llo` beside its
  // cell table and transfer-function LUT.
  static size_t atlasBudgetFor(const Llo& llo, AtlasBorders borders, size_t slots) noexcept;

  // A frame of several views (the two eyes and the supervisor): a paged atlas evicts
  // no brick any view of the current frame used. Call once before a frame's draws; a
  // caller that never calls it makes each draw() a frame of its own.
  void beginFrame() noexcept {
    ++frame_;
    explicit_frames_ = true;
  }
  // Paged atlas: the draws that follow may evict only bricks unused for at least this
  // many frames (default 1: none a view of this frame used). A view drawn in bands (the
  // supervisor's, a band a frame) sets its band count, so that over budget it neither
  // takes the bricks its other bands hold nor those of a view drawn every frame (the
  // trainee's eyes); those views set 1 again.
  void setEvictionAge(int frames) noexcept { eviction_age_ = uint64_t(std::max(frames, 1)); }
  // Paged atlas, after a draw: bricks its rays reached that it showed as their means
  // (0 once the resident set has settled; it stays above 0 where the budget cannot hold
  // what the view reaches). The next draw of the view has those that fitted.
  size_t bricksMissing() const noexcept { return missing_; }
  bool paged() const noexcept { return atlas_ && atlas_->paged(); }
  size_t textureBudget() const noexcept { return budget_; }
  // Paged atlas: bricks sent into a slot and evicted since construction.
  size_t bricksPagedIn() const noexcept { return atlas_ ? atlas_->pagedIn() : 0; }
  size_t bricksEvicted() const noexcept { return atlas_ ? atlas_->evictions() : 0; }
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
  bool levelOfDetail() const noexcept { return lod_ && dense_ && dense_->levels() > 1; }
  // The coarsest level a ray of the last dense draw could sample (0: full detail only).
  int maxLevelDrawn() const noexcept { return max_level_; }
  // Mip levels the dense scan holds (1 for the atlas kinds, which sample level 0).
  int levelsHeld() const noexcept { return dense_ ? dense_->levels() : 1; }
  // The coarsest level that holds the scan's detail (DenseVolume::detailLevel(); 0 for
  // the atlas kinds): no ray samples finer.
  int detailLevel() const noexcept { return dense_ ? dense_->detailLevel() : 0; }
  // How rays classify (render/preintegration.h): pre-integrated by default for kDense;
  // kLeaves and kRegions classify each sample, and refuse kPre (GlError).
  void setClassification(Classification c);
  Classification classification() const noexcept { return classification_; }

  // What an edit knows about its neighbours' borders (ApplyChanges has both).
  struct BorderHints {
    std::span<const BorderChange> leaves;  // parallel to `changed`
    std::span<const CodeKey> roots;        // regions whose every neighbour needs borders
  };
  // After edits to `llo`: `changed` are leaves whose voxels or stats changed,
  // `topology` the roots of subtrees whose shape changed (a split leaf, a replaced
  // subtree). Re-uploads only the affected bricks and the borders that mirror them:
  // without hints, every neighbour of `changed` and `topology`; with them, only those
  // the hints name. Returns the bytes uploaded.
  // The operating field's picture (scene/fluid/): the dense renderer draws its blood,
  // rinse and char; the atlas renderers do not (false). Sends what changed; `bytes` gets
  // how much. Render thread; GL current; allocates the texture on first use.
  bool setField(const std::vector<FieldVoxel>& picture, size_t* bytes = nullptr);
  const FluidVolume* fluid() const noexcept { return fluid_.get(); }
  size_t applyChanges(const Llo& llo, std::span<const uint32_t> changed, std::span<const CodeKey> topology,
                      const BorderHints* hints = nullptr);

  void draw(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments, double step_mm,
            FrameTarget& target);
  // A picture that does not wait for a later frame (a saved picture, a snapshot): draws,
  // and with a paged atlas draws again while bricks were missing and more went up, at
  // most `max_draws` times. Returns the draws made.
  int drawSettled(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments, double step_mm,
                  FrameTarget& target, int max_draws = 32);

  Proxies proxies() const noexcept { return proxies_; }
  int regionEdge() const noexcept { return region_edge_; }
  // Proxy cubes drawn in the last frame (leaves or regions, by proxies()).
  size_t octantsDrawn() const noexcept { return drawn_; }
  size_t octantsCulled() const noexcept { return culled_; }
  // Bricks in the atlas (kDense: 0, it holds none).
  size_t bricksResident() const noexcept { return atlas_ ? atlas_->residentBricks() : 0; }
  // Atlas, cell table and transfer-function LUT; for kDense the dense scan, the LUT and
  // the pre-integration table.
  size_t textureBytes() const noexcept {
    return (atlas_ ? atlas_->textureBytes() + cells_->bytes() : dense_->bytes()) + lut_.bytes() +
           (classification_ == Classification::kPre ? preint_.bytes() : 0);
  }
  size_t bytesUploadedTotal() const noexcept { return uploaded_; }
  // Upload calls so far, atlas and cell table, or dense texture (applyChanges() sends
  // few, large ones).
  size_t uploadCallsTotal() const noexcept {
    return atlas_ ? atlas_->uploadCalls() + cells_->uploadCalls() : dense_->uploadCalls();
  }
  // Bytes a rebuild of `llo`'s textures sends: every brick's slot, or the dense scan.
  size_t wholeUploadBytes(const Llo& llo) const noexcept {
    return atlas_ ? atlas_->bytesPerSlot() * llo.brickCount() : dense_->bytes();
  }
  // Bytes one brick takes when sent: its atlas slot, or its voxels in the dense scan.
  size_t bytesPerBrick() const noexcept {
    return atlas_ ? atlas_->bytesPerSlot() : dense_brick_bytes_ + (dense_->hasGradients() ? 4 * dense_brick_voxels_ : 0);
  }
  // The leaves' display order (kLeaves, kRegions; empty for kDense, which draws none).
  const DisplayOrder& displayOrder() const noexcept { return order_; }

 private:
  struct Instance {
    float box[4];
    uint32_t data[4];
  };
  gl::Program compile(bool lit) const;
  void refreshVisibility(const Llo& llo, uint32_t node);
  void ensureNodeTables(const Llo& llo);
  // The view's frustum, or one per damage rectangle of an incremental frame: octants
  // that meet none are not drawn (the microscope's close-up culls most of the head).
  struct Frusta {
    Frusta(const Camera& cam, const FrameTarget& target);
    bool meets(const glm::dvec3& lo_mm, const glm::dvec3& hi_mm) const noexcept;
    glm::dvec4 planes[Damage::kMax][6];
    size_t count = 0;
  };
  // The visible octants that meet the frusta, front to back, into instances_.
  void collectInstances(const Llo& llo, const Camera& cam, const Frusta& frusta);
  // Paged, after a draw: reads back which cells its rays entered, makes their bricks
  // resident and updates the cell table.
  void page(const Llo& llo);
  // Draws instances_ in batches, masking saturated pixels between them.
  void drawInstances(const Llo& llo, const Camera& cam, double step_mm, FrameTarget& target);
  // kDense: the ray bounds of the faces the frusta meet, then one march per pixel.
  void drawDense(const Llo& llo, const Camera& cam, double step_mm, const Frusta& frusta, FrameTarget& target);

  Proxies proxies_;
  int region_edge_;
  DisplayOrder order_;
  std::unique_ptr<BrickAtlas> atlas_;  // kLeaves and kRegions
  std::unique_ptr<CellTable> cells_;
  std::unique_ptr<DenseVolume> dense_;  // kDense
  std::unique_ptr<RayBounds> bounds_;
  std::unique_ptr<FluidVolume> fluid_;
  bool bounds_stale_ = true;
  bool labels_ = true;  // the scan has labels: the shaders' MS_LABELS
  size_t dense_brick_bytes_ = 0, dense_brick_voxels_ = 0;
  std::vector<RayBounds::Face> faces_in_view_;
  LutTexture lut_;
  ViewBlock view_;
  PreintTexture preint_;
  Classification classification_ = Classification::kPost;
  bool lod_ = true;
  int max_level_ = 0;
  InstrumentPass instruments_;
  gl::Program prog_, prog_lit_;  // the fragment shader of proxies(), unlit and lit
  gl::Buffer cube_, instance_buf_;
  gl::VertexArray vao_;
  TransferFunction tf_;
  Lighting light_;
  std::vector<uint8_t> visible_;
  std::vector<uint32_t> scratch_order_;
  std::vector<Instance> instances_;
  size_t instance_capacity_ = 0;
  size_t drawn_ = 0, culled_ = 0;
  size_t uploaded_ = 0;
  // Paging (render/brick_atlas.h).
  size_t budget_ = kDefaultTextureBudget;
  uint64_t frame_ = 0;
  bool explicit_frames_ = false;
  size_t missing_ = 0;
  uint64_t eviction_age_ = 1;
  std::vector<uint32_t> needed_, page_changed_;
  std::vector<std::pair<uint32_t, uint32_t>> near_;  // (nearest entry [1/16 mm], leaf)
  gl::Buffer usage_;                   // per cell: the last draw's nearest ray entry
  std::vector<uint32_t> usage_shadow_;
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
