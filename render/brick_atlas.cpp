#include "render/brick_atlas.h"

#include <algorithm>
#include <cmath>

namespace microsim {

BrickAtlas::BrickAtlas(const Llo& llo) {
  slot_edge_ = llo.brickEdge() + 2;
  const size_t cap = std::max<size_t>(1, llo.brickCapacity());
  GLint max3d = 2048;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  const int per_axis_max = max3d / slot_edge_;
  // Near-cubic: sx = sy = ceil(cbrt(cap)), then as many z layers as needed.
  const int sx = std::min(per_axis_max, int(std::ceil(std::cbrt(double(cap)))));
  const int sz = int((cap + size_t(sx) * size_t(sx) - 1) / (size_t(sx) * size_t(sx)));
  if (sz > per_axis_max) throw GlError("brick pool does not fit in a 3D texture");
  slots_ = {sx, sx, sz};
  const glm::ivec3 size = sizeTexels();
  samples_ = gl::createTexture(GL_TEXTURE_3D);
  glTextureStorage3D(samples_.get(), 1, GL_R8, size.x, size.y, size.z);
  glTextureParameteri(samples_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(samples_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glTextureParameteri(samples_.get(), w, GL_CLAMP_TO_EDGE);
  // Without labels every label is 0: a 1-texel stand-in keeps the sampler bound.
  has_labels_ = llo.meta().has_labels;
  labels_ = gl::createTexture(GL_TEXTURE_3D);
  if (has_labels_) glTextureStorage3D(labels_.get(), 1, GL_R8UI, size.x, size.y, size.z);
  else glTextureStorage3D(labels_.get(), 1, GL_R8UI, 1, 1, 1);
  glTextureParameteri(labels_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(labels_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  const size_t sv = size_t(slot_edge_) * size_t(slot_edge_) * size_t(slot_edge_);
  staging_.resize(sv);
  staging_labels_.resize(sv);
  stamp_.assign(cap, 0);
  is_resident_.assign(cap, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl::check("BrickAtlas");
}

glm::ivec3 BrickAtlas::slotOrigin(uint32_t s) const noexcept {
  const int si = int(s);
  return glm::ivec3(si % slots_.x, (si / slots_.x) % slots_.y, si / (slots_.x * slots_.y)) * slot_edge_;
}

size_t BrickAtlas::textureBytes() const noexcept {
  const glm::ivec3 s = sizeTexels();
  return size_t(s.x) * size_t(s.y) * size_t(s.z) * (has_labels_ ? 2 : 1);
}

size_t BrickAtlas::upload(const Llo& llo, uint32_t node) {
  const LloNode& n = llo.node(node);
  const int b = llo.brickEdge(), se = slot_edge_;
  const glm::ivec3 o = llo.nodeOrigin(n);
  const int edge = llo.treeEdge();
  const uint8_t* bs = llo.brickSamples(n.brick);
  const uint8_t* bl = llo.brickLabels(n.brick);
  for (int z = 0; z < se; ++z)
    for (int y = 0; y < se; ++y)
      for (int x = 0; x < se; ++x) {
        const size_t d = (size_t(z) * size_t(se) + size_t(y)) * size_t(se) + size_t(x);
        const int lx = x - 1, ly = y - 1, lz = z - 1;
        if (lx >= 0 && ly >= 0 && lz >= 0 && lx < b && ly < b && lz < b) {
          const size_t s = (size_t(lz) * size_t(b) + size_t(ly)) * size_t(b) + size_t(lx);
          staging_[d] = bs[s];
          staging_labels_[d] = bl[s];
        } else {
          // Border: the neighbour's voxel, clamped at the cube's edge as the reference clamps.
          const int gx = std::clamp(o.x + lx, 0, edge - 1), gy = std::clamp(o.y + ly, 0, edge - 1),
                    gz = std::clamp(o.z + lz, 0, edge - 1);
          staging_[d] = llo.sampleAt(gx, gy, gz);
          staging_labels_[d] = llo.labelAt(gx, gy, gz);
        }
      }
  const glm::ivec3 so = slotOrigin(n.brick);
  if (!is_resident_[n.brick]) {
    is_resident_[n.brick] = 1;
    ++resident_;
  }
  glTextureSubImage3D(samples_.get(), 0, so.x, so.y, so.z, se, se, se, GL_RED, GL_UNSIGNED_BYTE, staging_.data());
  if (!has_labels_) return staging_.size();
  glTextureSubImage3D(labels_.get(), 0, so.x, so.y, so.z, se, se, se, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                      staging_labels_.data());
  return staging_.size() * 2;
}

size_t BrickAtlas::uploadAll(const Llo& llo) {
  size_t bytes = 0;
  for (uint32_t i = 0; i < llo.nodeSlots(); ++i)
    if (llo.node(i).kind == NodeKind::kBrick) bytes += upload(llo, i);
  gl::check("BrickAtlas::uploadAll");
  return bytes;
}

size_t BrickAtlas::uploadChanged(const Llo& llo, std::span<const uint32_t> leaves) {
  if (++pass_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    pass_ = 1;
  }
  size_t bytes = 0;
  const int s = llo.meta().brick_log2, c = llo.cellsPerAxis();
  for (uint32_t leaf : leaves) {
    const LloNode& n = llo.node(leaf);
    if (n.kind != NodeKind::kBrick && n.kind != NodeKind::kMean) continue;
    const glm::ivec3 lo = llo.nodeOrigin(n) >> s;
    const glm::ivec3 hi = lo + std::max(1, llo.nodeEdge(n) >> s);
    // The leaf's own cells and a ring of one cell around them.
    for (int z = std::max(0, lo.z - 1); z < std::min(c, hi.z + 1); ++z)
      for (int y = std::max(0, lo.y - 1); y < std::min(c, hi.y + 1); ++y)
        for (int x = std::max(0, lo.x - 1); x < std::min(c, hi.x + 1); ++x) {
          const uint32_t nb = llo.leafAtCell(x, y, z);
          if (nb == kNoNode || llo.node(nb).kind != NodeKind::kBrick) continue;
          const uint32_t slot = llo.node(nb).brick;
          if (stamp_[slot] == pass_) continue;
          stamp_[slot] = pass_;
          bytes += upload(llo, nb);
        }
  }
  gl::check("BrickAtlas::uploadChanged");
  return bytes;
}

}  // namespace microsim
