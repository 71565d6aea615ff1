#include "render/dense_volume.h"

#include <algorithm>

namespace microsim {
namespace {

gl::Texture makeTexture(glm::ivec3 d, GLenum internal, GLenum filter) {
  return gl::texture3d(internal, filter, d.x, d.y, d.z);
}

}  // namespace

namespace {
glm::ivec3 texelsFor(const Llo& llo) { return glm::min(llo.meta().dims + 1, glm::ivec3(llo.treeEdge())); }
}  // namespace

size_t DenseVolume::bytesFor(const Llo& llo) noexcept {
  const glm::ivec3 d = texelsFor(llo);
  return size_t(d.x) * size_t(d.y) * size_t(d.z) * (llo.meta().has_labels ? 2 : 1);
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
  bytes_ = bytesFor(llo);
  // The whole scan, a slab of slices at a time, so the scratch stays small.
  const int slab = std::max(1, int((size_t(16) << 20) / (size_t(texels_.x) * size_t(texels_.y))));
  for (int z = 0; z < texels_.z; z += slab)
    sendBox(llo, {0, 0, z}, {texels_.x, texels_.y, std::min(slab, texels_.z - z)});
  calls_ = 0;
  gl::check("DenseVolume");
}

size_t DenseVolume::sendBox(const Llo& llo, glm::ivec3 lo, glm::ivec3 size) {
  const glm::ivec3 hi = glm::min(lo + size, texels_);
  lo = glm::max(lo, glm::ivec3(0));
  if (glm::any(glm::lessThanEqual(hi, lo))) return 0;
  size = hi - lo;
  const size_t n = size_t(size.x) * size_t(size.y) * size_t(size.z);
  if (scratch_s_.size() < n) scratch_s_.resize(n);
  if (has_labels_ && scratch_l_.size() < n) scratch_l_.resize(n);
  llo.copyBoxClamped(lo, size, scratch_s_.data(), has_labels_ ? scratch_l_.data() : nullptr);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);  // packed rows and slices, whatever another upload left
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
  glTextureSubImage3D(samples_.get(), 0, lo.x, lo.y, lo.z, size.x, size.y, size.z, GL_RED, GL_UNSIGNED_BYTE,
                      scratch_s_.data());
  ++calls_;
  if (!has_labels_) return n;
  glTextureSubImage3D(labels_.get(), 0, lo.x, lo.y, lo.z, size.x, size.y, size.z, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                      scratch_l_.data());
  ++calls_;
  return 2 * n;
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
