#pragma once
// The brick atlas: one slot per brick in a 3D texture (R8 intensities) and a twin
// (R8UI labels). Filtering across octant boundaries stays seamless in one of two ways
// (AtlasBorders):
// - kCopied: each slot holds the brick plus a one-voxel border copied from its
//   neighbours (mean leaves, other bricks, or the clamped cube edge), so one hardware
//   trilinear fetch serves every sample. A brick's edits are re-sent into its
//   neighbours' borders too. For 8^3 bricks a slot is 1.95x its brick.
// - kNone: each slot holds the brick alone. Within half a voxel of a brick face the
//   shader reads the neighbour's face layer from the neighbour's own slot (found
//   through the CellTable) and blends the layers, which is the same trilinear sample.
//   An edit re-sends only its own bricks.
// A pool brick gets a slot the first time it is sent and keeps it; the LLO's pools
// hand freed bricks back first, so the slots taken follow the bricks in use rather
// than the whole pool, spare included. The texture holds the bricks in use at
// construction and an eighth more of the spare (at least one layer of slots), and
// grows by half along z when it fills: slots never move, so what refers to them (the
// cell table, the proxies) stays valid. Slots that are neighbours in one atlas row go
// up in one glTextureSubImage3D call, other uploads one call per slot or border box.
//
// Paged (a capacity is given, for scans whose bricks do not fit the texture budget):
// the texture holds that many slots and never grows. A brick takes a slot only through
// makeResident(), which the renderer calls each frame with the bricks its views need;
// when no slot is free it takes the one least recently used, so long as no view of
// this frame used it. Edits re-send resident bricks only: a brick that is not resident
// keeps its edits in the CPU's LLO and goes up with them when it is next needed. The
// cell table shows a brick without a slot as its mean (render/cell_table.h).
// Render thread; GL current; allocates when it grows (never once paged).
#include <cstdint>
#include <span>
#include <vector>

#include "render/atlas_borders.h"
#include "render/gl_util.h"
#include "scene/border_mask.h"
#include "scene/llo.h"

namespace microsim {

class BrickAtlas {
 public:
  // Sizes the texture for the bricks in use (see above), or for `capacity` slots when
  // it is not 0 (paged); sends nothing. Throws GlError when the slots do not fit a 3D
  // texture.
  explicit BrickAtlas(const Llo& llo, AtlasBorders borders = AtlasBorders::kCopied, size_t capacity = 0);

  bool paged() const noexcept { return paged_; }
  // Slots the texture holds now.
  size_t capacity() const noexcept { return size_t(slots_.x) * size_t(slots_.y) * size_t(slots_.z); }
  // Slot bytes, samples and labels, for a brick edge and border (what a budget buys).
  static size_t slotBytes(const Llo& llo, AtlasBorders borders) noexcept;

  // What makeResident() did.
  struct Residency {
    size_t bytes = 0;      // sent
    size_t uploaded = 0;   // bricks sent into a slot
    size_t evicted = 0;    // bricks that lost their slot to them
    size_t missing = 0;    // needed bricks still without a slot (the upload limit, or every slot in use this frame)
  };
  // Paged only. `nodes` are the brick leaves a view of frame `frame` needs, the most
  // needed first (front to back). Resident ones are marked used in `frame`; then the
  // others are sent in order, up to `max_uploads`, each into a free slot or else the
  // least recently used one, if it has gone unused for at least `min_age` frames (1: not
  // used in `frame`). Appends to `changed` the leaves whose slot changed (sent or
  // evicted), for the cell table. `frame` must not go backwards. Allocates nothing once
  // `changed` has room.
  Residency makeResident(const Llo& llo, std::span<const uint32_t> nodes, uint64_t frame, size_t max_uploads,
                         std::vector<uint32_t>& changed, uint64_t min_age = 1);

  // Uploads the brick of leaf `node` (kind kBrick) with its border if any, its labels too
  // unless `labels` is false. Returns bytes sent.
  size_t upload(const Llo& llo, uint32_t node, bool labels = true);
  // Uploads every brick leaf.
  size_t uploadAll(const Llo& llo);
  // Re-uploads the given changed brick leaves and, with copied borders, of every brick
  // beside a changed region (a changed leaf, or the root of a replaced subtree) only
  // the border voxels that mirror that region, in one box per neighbour covering all
  // it mirrors. `borders`, when given, runs parallel to `leaves`: it limits each
  // leaf's neighbours to the directions it names, samples and labels apart, and skips
  // the labels of a brick that kept them in place (scene/border_mask.h). Returns bytes
  // sent.
  size_t uploadChanged(const Llo& llo, std::span<const uint32_t> leaves, std::span<const CodeKey> regions = {},
                       std::span<const BorderChange> borders = {});

  // The textures: their names change when the atlas grows, so bind them per frame.
  GLuint samples() const noexcept { return samples_.get(); }
  GLuint labels() const noexcept { return labels_.get(); }
  static constexpr uint32_t kNoSlot = 0xffffffffu;
  // The slot of pool brick `brick`, kNoSlot until it is first sent.
  uint32_t slotOf(uint32_t brick) const noexcept { return slot_of_[brick]; }
  // Where a sent brick lies in the atlas, in slots.
  glm::ivec3 brickCell(uint32_t brick) const noexcept { return slotCell(slot_of_[brick]); }
  size_t timesGrown() const noexcept { return grown_; }
  // Slot s's position in the atlas, in slots (multiply by slotEdge() for texels).
  glm::ivec3 slotCell(uint32_t s) const noexcept {
    const int si = int(s);
    return {si % slots_.x, (si / slots_.x) % slots_.y, si / (slots_.x * slots_.y)};
  }
  int slotEdge() const noexcept { return slot_edge_; }
  // Voxels of border on each side of a slot's brick: 1 (kCopied) or 0 (kNone).
  int border() const noexcept { return border_; }
  // Slots per atlas axis at most: the cell table's 9-bit fields.
  static constexpr int kMaxSlotsPerAxis = 511;
  glm::ivec3 sizeTexels() const noexcept { return slots_ * slot_edge_; }
  size_t textureBytes() const noexcept;
  size_t bytesPerSlot() const noexcept {
    return size_t(slot_edge_) * size_t(slot_edge_) * size_t(slot_edge_) * (has_labels_ ? 2 : 1);
  }
  // Bricks with a slot: each sent at least once (paged: those holding one now).
  size_t residentBricks() const noexcept { return next_slot_; }
  // Paged: bricks sent into a slot, and evicted from one, since construction.
  size_t pagedIn() const noexcept { return paged_in_; }
  size_t evictions() const noexcept { return evictions_; }
  // Texture upload calls (glTextureSubImage3D) made so far: on a GPU each costs a
  // driver round of its own, whatever its size.
  size_t uploadCalls() const noexcept { return calls_; }

 private:
  glm::ivec3 slotOrigin(uint32_t slot) const noexcept;
  // The slot of `brick`, taken now if it has none (growing the texture if full).
  uint32_t slotFor(uint32_t brick);
  // Adds z layers until the texture holds `slots` slots (up to the 3D texture limit),
  // copying what it held.
  void grow(size_t slots);
  void queue(const Llo& llo, uint32_t node, bool labels);
  // Uploads the slots queued in whole_ (then empties it): runs of consecutive slots in
  // one atlas row go up as one box. Returns bytes sent.
  size_t uploadWhole(const Llo& llo);
  struct Whole {
    uint32_t slot, brick, node;
    bool labels;
  };
  static constexpr size_t kMaxRun = 32;  // slots per upload, at most
  std::vector<Whole> whole_;
  std::vector<uint8_t> wide_, wide_labels_;  // a run's staging, kMaxRun slots wide
  // Copies brick leaf `node`'s slot (its border too, if any) into `samples` (and
  // `labels` unless null) at the given strides.
  void stageSlot(const Llo& llo, uint32_t node, uint8_t* samples, uint8_t* labels, size_t row, size_t slice) const;
  // Uploads the part of brick leaf `node`'s padded slot that lies in [lo, hi) (voxels),
  // of the samples, the labels or both.
  size_t uploadBox(const Llo& llo, uint32_t node, glm::ivec3 lo, glm::ivec3 hi, bool samples, bool labels);
  // Adds to pending_ the border voxels of the bricks around [lo, hi) that mirror it.
  void borderFor(const Llo& llo, glm::ivec3 lo, glm::ivec3 hi, const BorderChange& change);
  // A neighbour's border owed in the current uploadChanged() pass: the box (voxels)
  // that covers every part it mirrors, samples and/or labels.
  struct Pending {
    uint32_t pass = 0;
    uint32_t node = kNoNode;
    glm::ivec3 lo{0}, hi{0};
    bool samples = false, labels = false;
  };
  gl::Texture samples_, labels_;
  glm::ivec3 slots_{1};
  int slot_edge_ = 10;
  int border_ = 1;
  size_t calls_ = 0;
  int per_axis_max_ = 1;
  std::vector<uint32_t> slot_of_;  // per pool brick
  uint32_t next_slot_ = 0;
  size_t grown_ = 0;
  bool has_labels_ = true;
  std::vector<uint8_t> staging_, staging_labels_;
  std::vector<uint32_t> stamp_;  // per pool slot: last uploadChanged() pass that sent it
  uint32_t pass_ = 0;
  std::vector<Pending> pending_;  // per pool slot
  std::vector<uint32_t> owed_;    // pool slots with a Pending this pass
  // Paging: per slot its brick and the leaf it was sent for, its last frame of use, and
  // a list of slots from least to most recently used (kNoSlot ends it).
  bool paged_ = false;
  std::vector<uint32_t> slot_brick_, slot_node_;
  std::vector<uint64_t> last_use_;
  std::vector<uint32_t> prev_, next_;
  uint32_t lru_head_ = kNoSlot, lru_tail_ = kNoSlot;
  size_t paged_in_ = 0, evictions_ = 0;
  void unlink(uint32_t slot) noexcept;
  void append(uint32_t slot) noexcept;
  // Whether brick `brick` may take a slot now: always, unless paged and not resident.
  bool sendable(uint32_t brick) const noexcept { return !paged_ || slot_of_[brick] != kNoSlot; }
};

}  // namespace microsim
