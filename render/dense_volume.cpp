#include "render/dense_volume.h"

#include <algorithm>

namespace microsim {
namespace {

gl::Texture makeTexture(glm::ivec3 d, GLenum internal, GLenum filter) {
  return gl::texture3d(internal, filter, d.x, d.y, d.z);
}

glm::ivec3 texelsFor(const Llo& llo) { return glm::min(llo.meta().dims + 1, glm::ivec3(llo.treeEdge())); }
size_t texelCount(glm::ivec3 d) { return size_t(d.x) * size_t(d.y) * size_t(d.z); }

// The central difference at +-1 voxel of `v` (a box of `vs` voxels) on each axis, for
// the voxels one in from each face, into RGB10_A2 texels `out` (vs - 2 a side): each
// channel 512 + the difference of the two neighbours (-255..255), exactly.
void encodeGradients(const uint8_t* v, glm::ivec3 vs, uint32_t* out) {
  const size_t row = size_t(vs.x), slice = row * size_t(vs.y);
  size_t k = 0;
  for (int z = 1; z + 1 < vs.z; ++z)
    for (int y = 1; y + 1 < vs.y; ++y) {
      const uint8_t* c = v + size_t(z) * slice + size_t(y) * row;
      for (int x = 1; x + 1 < vs.x; ++x, ++k) {
        const uint32_t gx = uint32_t(512 + int(c[x + 1]) - int(c[x - 1]));
        const uint32_t gy = uint32_t(512 + int(c[x + row]) - int(c[x - row]));
        const uint32_t gz = uint32_t(512 + int(c[x + slice]) - int(c[x - slice]));
        out[k] = gx | (gy << 10) | (gz << 20);
      }
    }
}

void unpackTightly() {
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);  // packed rows and slices, whatever another upload left
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
}

// Slabs of whole slices of at most 16 MB, so that a whole-texture send keeps its
// scratch small.
int slabSlices(glm::ivec3 texels, size_t bytes_per_texel) {
  return std::max(1, int((size_t(16) << 20) / (size_t(texels.x) * size_t(texels.y) * bytes_per_texel)));
}

}  // namespace

size_t DenseVolume::bytesFor(const Llo& llo) noexcept {
  return texelCount(texelsFor(llo)) * ((llo.meta().has_labels ? 2 : 1) + 4);
}

DenseVolume::DenseVolume(const Llo& llo)
    : dims_(llo.meta().dims), texels_(texelsFor(llo)), has_labels_(llo.meta().has_labels) {
  samples_ = makeTexture(texels_, GL_R8, GL_LINEAR);
  if (has_labels_) {
    labels_ = makeTexture(texels_, GL_R8UI, GL_NEAREST);
  } else {
    labels_ = makeTexture(glm::ivec3(1), GL_R8UI, GL_NEAREST);  // every label is 0: a 1-texel stand-in
    const uint8_t zero = 0;
    glTextureSubImage3D(labels_.get(), 0, 0, 0, 0, 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_BYTE, &zero);
  }
  bytes_ = texelCount(texels_) * (has_labels_ ? 2 : 1);
  const int slab = slabSlices(texels_, 1);
  for (int z = 0; z < texels_.z; z += slab)
    sendBox(llo, {0, 0, z}, {texels_.x, texels_.y, std::min(slab, texels_.z - z)});
  calls_ = 0;
  gl::check("DenseVolume");
}

void DenseVolume::enableGradients(const Llo& llo) {
  if (gradients_.get()) return;
  gradients_ = makeTexture(texels_, GL_RGB10_A2, GL_LINEAR);
  bytes_ += texelCount(texels_) * 4;
  const size_t calls = calls_;  // uploadCalls() counts edits' sends
  const int slab = slabSlices(texels_, 5);
  for (int z = 0; z < texels_.z; z += slab)
    sendGradients(llo, {0, 0, z}, {texels_.x, texels_.y, std::min(slab, texels_.z - z)});
  calls_ = calls;
  gl::check("DenseVolume::enableGradients");
}

size_t DenseVolume::sendBox(const Llo& llo, glm::ivec3 lo, glm::ivec3 size) {
  const glm::ivec3 hi = glm::min(lo + size, texels_);
  lo = glm::max(lo, glm::ivec3(0));
  if (glm::any(glm::lessThanEqual(hi, lo))) return 0;
  size = hi - lo;
  const size_t n = texelCount(size);
  if (scratch_s_.size() < n) scratch_s_.resize(n);
  if (has_labels_ && scratch_l_.size() < n) scratch_l_.resize(n);
  llo.copyBoxClamped(lo, size, scratch_s_.data(), has_labels_ ? scratch_l_.data() : nullptr);
  unpackTightly();
  glTextureSubImage3D(samples_.get(), 0, lo.x, lo.y, lo.z, size.x, size.y, size.z, GL_RED, GL_UNSIGNED_BYTE,
                      scratch_s_.data());
  ++calls_;
  size_t sent = n;
  if (has_labels_) {
    glTextureSubImage3D(labels_.get(), 0, lo.x, lo.y, lo.z, size.x, size.y, size.z, GL_RED_INTEGER,
                        GL_UNSIGNED_BYTE, scratch_l_.data());
    ++calls_;
    sent += n;
  }
  // The box's differences changed one voxel beyond it too.
  if (gradients_.get()) sent += sendGradients(llo, lo - 1, size + 2);
  return sent;
}

size_t DenseVolume::sendGradients(const Llo& llo, glm::ivec3 lo, glm::ivec3 size) {
  const glm::ivec3 hi = glm::min(lo + size, texels_);
  lo = glm::max(lo, glm::ivec3(0));
  if (glm::any(glm::lessThanEqual(hi, lo))) return 0;
  size = hi - lo;
  // The voxels one beyond the box on each side, clamped at the cube as every sample is.
  const glm::ivec3 vs = size + 2;
  const size_t n = texelCount(size), nv = texelCount(vs);
  if (scratch_s_.size() < nv) scratch_s_.resize(nv);
  if (scratch_g_.size() < n) scratch_g_.resize(n);
  llo.copyBoxClamped(lo - 1, vs, scratch_s_.data(), nullptr);
  encodeGradients(scratch_s_.data(), vs, scratch_g_.data());
  unpackTightly();
  glTextureSubImage3D(gradients_.get(), 0, lo.x, lo.y, lo.z, size.x, size.y, size.z, GL_RGBA,
                      GL_UNSIGNED_INT_2_10_10_10_REV, scratch_g_.data());
  ++calls_;
  return 4 * n;
}

size_t DenseVolume::upload(const Llo& llo, std::span<const uint32_t> leaves, std::span<const CodeKey> roots) {
  size_t bytes = 0;
  for (uint32_t i : leaves) {
    const LloNode& n = llo.node(i);
    bytes += sendBox(llo, llo.nodeOrigin(n), glm::ivec3(llo.nodeEdge(n)));
  }
  for (CodeKey k : roots) bytes += sendBox(llo, llo.keyOrigin(k), glm::ivec3(llo.keyEdge(k)));
  return bytes;
}

}  // namespace microsim
