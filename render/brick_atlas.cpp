#include "render/brick_atlas.h"

#include <algorithm>
#include <cmath>

namespace microsim {

namespace {
gl::Texture makeTexture(GLenum internal, GLenum filter, glm::ivec3 size) {
  return gl::texture3d(internal, filter, size.x, size.y, size.z);
}
}  // namespace

BrickAtlas::BrickAtlas(const Llo& llo, AtlasBorders borders, size_t capacity) {
  border_ = borders == AtlasBorders::kNone ? 0 : 1;
  slot_edge_ = llo.brickEdge() + 2 * border_;
  const size_t cap = std::max<size_t>(1, llo.brickCapacity());
  GLint max3d = 2048;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  per_axis_max_ = std::min(kMaxSlotsPerAxis, max3d / slot_edge_);
  // Near-cubic for the whole pool: sx = sy = ceil(cbrt(cap)); z layers are added as
  // slots are taken, so the texture grows only along z and no slot ever moves.
  const int sx = std::min(per_axis_max_, int(std::ceil(std::cbrt(double(cap)))));
  const int sz_pool = int((cap + size_t(sx) * size_t(sx) - 1) / (size_t(sx) * size_t(sx)));
  if (sz_pool > per_axis_max_) throw GlError("brick pool does not fit in a 3D texture");
  has_labels_ = llo.meta().has_labels;
  if (capacity > 0) {
    // Paged: as many whole slots as `capacity` allows, near-cubic, and never more.
    paged_ = true;
    const int px = std::max(1, std::min(per_axis_max_, int(std::floor(std::cbrt(double(capacity))))));
    const int pz = int(std::min<size_t>(size_t(per_axis_max_), capacity / (size_t(px) * size_t(px))));
    if (pz < 1) throw GlError("a paged brick atlas of " + std::to_string(capacity) + " slots does not fit a 3D texture");
    slots_ = {px, px, 0};
    grow(size_t(px) * size_t(px) * size_t(pz));
    const size_t n = this->capacity();
    slot_brick_.assign(n, kNoSlot);
    slot_node_.assign(n, kNoNode);
    last_use_.assign(n, 0);
    prev_.assign(n, kNoSlot);
    next_.assign(n, kNoSlot);
  } else {
    slots_ = {sx, sx, 0};
    // The bricks in use now, and of the spare pool an eighth of them (at least a layer)
    // for cutting to take before the first growth.
    const size_t layer = size_t(sx) * size_t(sx);
    const size_t used = llo.brickCount(), spare = cap - std::min(cap, used);
    grow(std::max<size_t>(1, used + std::min(spare, std::max(used / 8, layer))));
  }
  const size_t sv = size_t(slot_edge_) * size_t(slot_edge_) * size_t(slot_edge_);
  staging_.resize(sv);
  staging_labels_.resize(sv);
  wide_.resize(sv * kMaxRun);
  wide_labels_.resize(sv * kMaxRun);
  whole_.reserve(cap);
  stamp_.assign(cap, 0);
  pending_.assign(cap, Pending{});
  owed_.reserve(cap);
  slot_of_.assign(cap, kNoSlot);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl::check("BrickAtlas");
}

void BrickAtlas::grow(size_t slots) {
  const size_t layer = size_t(slots_.x) * size_t(slots_.y);
  const int sz = std::min(per_axis_max_, int((slots + layer - 1) / layer));
  if (sz <= slots_.z) return;
  const glm::ivec3 old = sizeTexels();
  const glm::ivec3 size(slots_.x * slot_edge_, slots_.y * slot_edge_, sz * slot_edge_);
  gl::Texture samples = makeTexture(GL_R8, GL_LINEAR, size);
  // Without labels every label is 0: a 1-texel stand-in keeps the sampler bound.
  gl::Texture labels = makeTexture(GL_R8UI, GL_NEAREST, has_labels_ ? size : glm::ivec3(1));
  if (old.z > 0) {
    glCopyImageSubData(samples_.get(), GL_TEXTURE_3D, 0, 0, 0, 0, samples.get(), GL_TEXTURE_3D, 0, 0, 0, 0, old.x, old.y,
                       old.z);
    if (has_labels_)
      glCopyImageSubData(labels_.get(), GL_TEXTURE_3D, 0, 0, 0, 0, labels.get(), GL_TEXTURE_3D, 0, 0, 0, 0, old.x, old.y,
                         old.z);
    ++grown_;
  }
  samples_ = std::move(samples);
  labels_ = std::move(labels);
  slots_.z = sz;
  gl::check("BrickAtlas::grow");
}

size_t BrickAtlas::slotBytes(const Llo& llo, AtlasBorders borders) noexcept {
  const size_t e = size_t(llo.brickEdge() + (borders == AtlasBorders::kNone ? 0 : 2));
  return e * e * e * (llo.meta().has_labels ? 2 : 1);
}

void BrickAtlas::unlink(uint32_t s) noexcept {
  if (prev_[s] != kNoSlot) next_[prev_[s]] = next_[s];
  else if (lru_head_ == s) lru_head_ = next_[s];
  if (next_[s] != kNoSlot) prev_[next_[s]] = prev_[s];
  else if (lru_tail_ == s) lru_tail_ = prev_[s];
  prev_[s] = next_[s] = kNoSlot;
}

void BrickAtlas::append(uint32_t s) noexcept {
  prev_[s] = lru_tail_;
  next_[s] = kNoSlot;
  if (lru_tail_ != kNoSlot) next_[lru_tail_] = s;
  else lru_head_ = s;
  lru_tail_ = s;
}

BrickAtlas::Residency BrickAtlas::makeResident(const Llo& llo, std::span<const uint32_t> nodes, uint64_t frame,
                                               size_t max_uploads, std::vector<uint32_t>& changed, uint64_t min_age) {
  Residency r;
  if (!paged_) return r;
  const size_t n = capacity();
  // First every resident one is marked used, so that none of them is evicted for
  // another this frame needs (over budget, the resident set then stays put).
  for (const uint32_t node : nodes) {
    const LloNode& leaf = llo.node(node);
    if (leaf.kind != NodeKind::kBrick) continue;
    const uint32_t s = slot_of_[leaf.brick];
    if (s == kNoSlot) continue;
    last_use_[s] = frame;
    if (lru_tail_ != s) {
      unlink(s);
      append(s);
    }
  }
  for (const uint32_t node : nodes) {
    const LloNode& leaf = llo.node(node);
    if (leaf.kind != NodeKind::kBrick) continue;
    const uint32_t brick = leaf.brick;
    uint32_t s = slot_of_[brick];
    if (s != kNoSlot && last_use_[s] == frame) continue;  // resident (or sent just now)
    if (r.uploaded >= max_uploads) {
      ++r.missing;
      continue;
    }
    if (next_slot_ < n) {
      s = next_slot_++;
    } else {
      // The least recently used slot, unless even that one was used too lately.
      s = lru_head_;
      if (s == kNoSlot || last_use_[s] + std::max<uint64_t>(min_age, 1) > frame) {
        ++r.missing;
        continue;
      }
      unlink(s);
      const uint32_t old = slot_brick_[s], old_node = slot_node_[s];
      slot_of_[old] = kNoSlot;
      ++r.evicted;
      // Its leaf, if it still holds that brick, now reads as its mean.
      if (old_node < llo.nodeSlots() && llo.node(old_node).kind == NodeKind::kBrick && llo.node(old_node).brick == old)
        changed.push_back(old_node);
    }
    slot_of_[brick] = s;
    last_use_[s] = frame;
    append(s);
    whole_.push_back({s, brick, node, has_labels_});
    slot_brick_[s] = brick;
    slot_node_[s] = node;
    changed.push_back(node);
    ++r.uploaded;
  }
  r.bytes = uploadWhole(llo);
  paged_in_ += r.uploaded;
  evictions_ += r.evicted;
  gl::check("BrickAtlas::makeResident");
  return r;
}

uint32_t BrickAtlas::slotFor(uint32_t brick) {
  if (slot_of_[brick] != kNoSlot) return slot_of_[brick];
  const size_t capacity = size_t(slots_.x) * size_t(slots_.y) * size_t(slots_.z);
  if (next_slot_ >= capacity) grow(capacity + capacity / 2 + 1);
  slot_of_[brick] = next_slot_++;
  return slot_of_[brick];
}

glm::ivec3 BrickAtlas::slotOrigin(uint32_t s) const noexcept { return slotCell(s) * slot_edge_; }

size_t BrickAtlas::textureBytes() const noexcept {
  const glm::ivec3 s = sizeTexels();
  return size_t(s.x) * size_t(s.y) * size_t(s.z) * (has_labels_ ? 2 : 1);
}

size_t BrickAtlas::upload(const Llo& llo, uint32_t node, bool labels) {
  queue(llo, node, has_labels_ && labels);
  return uploadWhole(llo);
}

void BrickAtlas::queue(const Llo& llo, uint32_t node, bool labels) {
  const uint32_t brick = llo.node(node).brick;
  if (!sendable(brick)) return;  // paged and not resident: it goes up when next needed
  const uint32_t s = slotFor(brick);
  if (paged_) {
    slot_brick_[s] = brick;
    slot_node_[s] = node;
  }
  whole_.push_back({s, brick, node, labels});
}

size_t BrickAtlas::uploadWhole(const Llo& llo) {
  // Slots s, s+1, ... of one atlas row sit side by side in the texture: one upload
  // each run, staged as one wide box.
  std::sort(whole_.begin(), whole_.end(), [](const Whole& a, const Whole& b) { return a.slot < b.slot; });
  const int se = slot_edge_;
  const size_t slot = size_t(se) * size_t(se) * size_t(se);
  size_t bytes = 0;
  for (size_t i = 0; i < whole_.size();) {
    size_t j = i + 1;
    while (j < whole_.size() && j - i < kMaxRun && whole_[j].slot == whole_[j - 1].slot + 1 &&
           whole_[j].slot % uint32_t(slots_.x) != 0 && whole_[j].labels == whole_[i].labels)
      ++j;
    const size_t k = j - i;
    const size_t row = size_t(se) * k;
    const bool labels = whole_[i].labels;
    for (size_t m = i; m < j; ++m) {
      const size_t at = (m - i) * size_t(se);
      stageSlot(llo, whole_[m].node, wide_.data() + at, labels ? wide_labels_.data() + at : nullptr, row, row * size_t(se));
    }
    const glm::ivec3 so = slotOrigin(whole_[i].slot);
    ++calls_;
    glTextureSubImage3D(samples_.get(), 0, so.x, so.y, so.z, GLsizei(row), se, se, GL_RED, GL_UNSIGNED_BYTE, wide_.data());
    bytes += slot * k;
    if (labels) {
      ++calls_;
      glTextureSubImage3D(labels_.get(), 0, so.x, so.y, so.z, GLsizei(row), se, se, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                          wide_labels_.data());
      bytes += slot * k;
    }
    i = j;
  }
  whole_.clear();
  return bytes;
}

void BrickAtlas::stageSlot(const Llo& llo, uint32_t node, uint8_t* samples, uint8_t* labels, size_t row,
                           size_t slice) const {
  const LloNode& n = llo.node(node);
  if (border_ == 1) {
    // The border voxels come from the neighbours (or the clamped cube edge, as the
    // reference clamps), the rest from the brick itself.
    llo.copyPaddedCell(llo.nodeOrigin(n) >> llo.meta().brick_log2, samples, labels, row, slice);
    return;
  }
  const size_t b = size_t(llo.brickEdge());
  const uint8_t* s = llo.brickSamples(n.brick);
  const uint8_t* l = llo.brickLabels(n.brick);
  for (size_t z = 0; z < b; ++z)
    for (size_t y = 0; y < b; ++y) {
      const size_t from = (z * b + y) * b, to = z * slice + y * row;
      std::copy_n(s + from, b, samples + to);
      if (labels) std::copy_n(l + from, b, labels + to);
    }
}

size_t BrickAtlas::uploadAll(const Llo& llo) {
  // Slots in the pool's brick order, which the encoder fills in space-filling order:
  // bricks that are neighbours in the volume stay near in the atlas (texture caches).
  std::vector<uint32_t> nodes;
  nodes.reserve(llo.brickCount());
  for (uint32_t i = 0; i < llo.nodeSlots(); ++i)
    if (llo.node(i).kind == NodeKind::kBrick) nodes.push_back(i);
  std::sort(nodes.begin(), nodes.end(), [&llo](uint32_t a, uint32_t b) { return llo.node(a).brick < llo.node(b).brick; });
  for (uint32_t i : nodes) queue(llo, i, has_labels_);
  const size_t bytes = uploadWhole(llo);
  gl::check("BrickAtlas::uploadAll");
  return bytes;
}

size_t BrickAtlas::uploadBox(const Llo& llo, uint32_t node, glm::ivec3 lo, glm::ivec3 hi, bool samples, bool labels) {
  const LloNode& n = llo.node(node);
  const glm::ivec3 pad_lo = llo.nodeOrigin(n) - 1, pad_hi = llo.nodeOrigin(n) + llo.brickEdge() + 1;
  lo = glm::max(lo, pad_lo);
  hi = glm::min(hi, pad_hi);
  if (glm::any(glm::lessThanEqual(hi, lo))) return 0;
  const glm::ivec3 size = hi - lo;
  const size_t k = size_t(size.x) * size_t(size.y) * size_t(size.z);
  labels = labels && has_labels_;
  llo.copyBoxClamped(lo, size, staging_.data(), labels ? staging_labels_.data() : nullptr);
  const glm::ivec3 at = slotOrigin(slotFor(n.brick)) + (lo - pad_lo);
  size_t bytes = 0;
  if (samples) {
    ++calls_;
    glTextureSubImage3D(samples_.get(), 0, at.x, at.y, at.z, size.x, size.y, size.z, GL_RED, GL_UNSIGNED_BYTE,
                        staging_.data());
    bytes += k;
  }
  if (labels) {
    ++calls_;
    glTextureSubImage3D(labels_.get(), 0, at.x, at.y, at.z, size.x, size.y, size.z, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                        staging_labels_.data());
    bytes += k;
  }
  return bytes;
}

void BrickAtlas::borderFor(const Llo& llo, glm::ivec3 lo, glm::ivec3 hi, const BorderChange& change) {
  // Bricks in the ring of cells around [lo, hi) hold copies of its edge voxels.
  const int s = llo.meta().brick_log2, c = llo.cellsPerAxis();
  const glm::ivec3 clo = glm::max((lo >> s) - 1, glm::ivec3(0));
  const glm::ivec3 chi = glm::min(((hi - 1) >> s) + 2, glm::ivec3(c));
  const glm::ivec3 b(llo.brickEdge());
  for (int z = clo.z; z < chi.z; ++z)
    for (int y = clo.y; y < chi.y; ++y)
      for (int x = clo.x; x < chi.x; ++x) {
        const uint32_t nb = llo.leafAtCell(x, y, z);
        if (nb == kNoNode || llo.node(nb).kind != NodeKind::kBrick) continue;
        const uint32_t brick = llo.node(nb).brick;
        if (stamp_[brick] == pass_) continue;  // sent whole this pass
        if (slot_of_[brick] == kNoSlot) {  // never sent: its border alone would leave it empty
          stamp_[brick] = pass_;
          if (paged_) continue;  // paged: it goes up whole when next needed
          (void)upload(llo, nb, has_labels_);
          continue;
        }
        const glm::ivec3 o = glm::ivec3(x, y, z) << s;
        if (glm::all(glm::greaterThanEqual(o, lo)) && glm::all(glm::lessThanEqual(o + b, hi))) continue;  // inside
        // The neighbour's side of the region: below, beside or above on each axis.
        const glm::ivec3 side = glm::ivec3(glm::greaterThanEqual(o, hi)) - glm::ivec3(glm::lessThanEqual(o + b, lo));
        const uint32_t bit = borderBit(side.x, side.y, side.z);
        const bool samples = (change.samples & bit) != 0, labels = (change.labels & bit) != 0;
        if (!samples && !labels) continue;
        // The part of its padded slot that mirrors the region, merged with what this
        // pass already owes it: one upload per neighbour, not one per changed leaf.
        const glm::ivec3 blo = glm::max(lo, o - 1), bhi = glm::min(hi, o + b + 1);
        if (glm::any(glm::lessThanEqual(bhi, blo))) continue;
        Pending& p = pending_[brick];
        if (p.pass != pass_) {
          p = Pending{pass_, nb, blo, bhi, samples, labels};
          owed_.push_back(brick);
          continue;
        }
        p.lo = glm::min(p.lo, blo);
        p.hi = glm::max(p.hi, bhi);
        p.samples |= samples;
        p.labels |= labels;
      }
}

size_t BrickAtlas::uploadChanged(const Llo& llo, std::span<const uint32_t> leaves, std::span<const CodeKey> regions,
                                 std::span<const BorderChange> borders) {
  if (++pass_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    for (Pending& p : pending_) p.pass = 0;
    pass_ = 1;
  }
  size_t bytes = 0;
  const BorderChange all;
  // Changed bricks in full.
  for (size_t i = 0; i < leaves.size(); ++i) {
    const LloNode& n = llo.node(leaves[i]);
    if (n.kind != NodeKind::kBrick || stamp_[n.brick] == pass_) continue;
    stamp_[n.brick] = pass_;
    queue(llo, leaves[i], has_labels_ && (borders.empty() || !borders[i].labels_in_place));
  }
  bytes += uploadWhole(llo);
  if (border_ == 0) {  // no copies of the changed voxels lie anywhere else
    gl::check("BrickAtlas::uploadChanged");
    return bytes;
  }
  // Then the borders of their neighbours, gathered per neighbour and sent once each.
  owed_.clear();
  for (size_t i = 0; i < leaves.size(); ++i) {
    const LloNode& n = llo.node(leaves[i]);
    if (n.kind != NodeKind::kBrick && n.kind != NodeKind::kMean) continue;
    const BorderChange& change = borders.empty() ? all : borders[i];
    if ((change.samples | change.labels) == 0) continue;
    const glm::ivec3 lo = llo.nodeOrigin(n);
    borderFor(llo, lo, lo + llo.nodeEdge(n), change);
  }
  for (CodeKey k : regions) {
    const glm::ivec3 lo = llo.keyOrigin(k);
    borderFor(llo, lo, lo + llo.keyEdge(k), all);
  }
  for (uint32_t brick : owed_) {
    const Pending& p = pending_[brick];
    bytes += uploadBox(llo, p.node, p.lo, p.hi, p.samples, p.labels);
  }
  gl::check("BrickAtlas::uploadChanged");
  return bytes;
}

}  // namespace microsim
