#include "render/dense_volume.h"

#include <algorithm>
#include <cmath>

namespace microsim {
namespace {

gl::Texture makeTexture(glm::ivec3 d, GLenum internal, GLenum filter, int levels) {
  if (levels == 1) return gl::texture3d(internal, filter, d.x, d.y, d.z);
  const GLenum min_filter = filter == GL_LINEAR ? GL_LINEAR_MIPMAP_NEAREST : GL_NEAREST_MIPMAP_NEAREST;
  return gl::texture3dMipmapped(internal, min_filter, filter, levels, d.x, d.y, d.z);
}

// The scan and a layer of padding, within the cube.
glm::ivec3 paddedDims(const Llo& llo) { return glm::min(llo.meta().dims + 1, glm::ivec3(llo.treeEdge())); }
// Levels while the coarsest keeps at least 4 texels a side and its block divides the
// cube (a power of two), so that rounding the extent up stays inside the cube.
int levelsFor(const Llo& llo) {
  const glm::ivec3 d = paddedDims(llo);
  const int smallest = std::min(d.x, std::min(d.y, d.z));
  int levels = 1;
  while (levels < DenseVolume::kMaxLevels && (smallest >> levels) >= 4 && llo.treeEdge() % (1 << levels) == 0) ++levels;
  return levels;
}
glm::ivec3 texelsFor(const Llo& llo) {
  const int block = 1 << (levelsFor(llo) - 1);
  return (paddedDims(llo) + block - 1) / block * block;
}
size_t texelCount(glm::ivec3 d) { return size_t(d.x) * size_t(d.y) * size_t(d.z); }
// Texels of every level from 0 to levels - 1.
size_t chainTexels(glm::ivec3 d, int levels) {
  size_t n = 0;
  for (int l = 0; l < levels; ++l) n += texelCount(d >> l);
  return n;
}

// The level-0 box [lo, lo + size) rounded out to the blocks of the coarsest of
// `levels` and clipped to `texels` (a multiple of them), so that one copy of it feeds
// every level; empty where there is one level or the box misses the texture.
struct SourceBox {
  glm::ivec3 lo{0}, size{0};
  bool empty() const noexcept { return glm::any(glm::lessThanEqual(size, glm::ivec3(0))); }
};
SourceBox coarsestBlocks(glm::ivec3 lo, glm::ivec3 size, int levels, glm::ivec3 texels) {
  if (levels == 1) return {};
  const int b = 1 << (levels - 1);
  const glm::ivec3 l = glm::max(lo, glm::ivec3(0)) / b * b;
  const glm::ivec3 h = glm::min((glm::max(lo + size, glm::ivec3(0)) + b - 1) / b * b, texels);
  return {l, h - l};
}

// Each texel of a coarser level (`size` texels) from the f^3 values of `in` (a box of
// size * f) under it: visit(row, f) is called for each of the block's f^2 rows of f
// values, then done(k) for output texel k (x fastest).
template <typename T, typename Visit, typename Done>
void eachBlock(const T* in, glm::ivec3 size, int f, Visit&& visit, Done&& done) {
  const size_t row = size_t(size.x) * size_t(f), slice = row * size_t(size.y) * size_t(f);
  size_t k = 0;
  for (int z = 0; z < size.z; ++z)
    for (int y = 0; y < size.y; ++y)
      for (int x = 0; x < size.x; ++x, ++k) {
        for (int c = 0; c < f; ++c)
          for (int b = 0; b < f; ++b) visit(in + size_t(z * f + c) * slice + size_t(y * f + b) * row + size_t(x * f));
        done(k);
      }
}

// The rounded mean of the values under each block.
void meanBlocks(const uint8_t* in, glm::ivec3 size, int f, uint8_t* out) {
  const uint32_t n = uint32_t(f * f * f);
  uint32_t sum = 0;
  eachBlock(
      in, size, f, [&](const uint8_t* r) { for (int a = 0; a < f; ++a) sum += r[a]; },
      [&](size_t k) {
        out[k] = uint8_t((sum + n / 2) / n);
        sum = 0;
      });
}

// The most frequent label of each block (ties: the larger label).
void modeBlocks(const uint8_t* in, glm::ivec3 size, int f, uint8_t* out) {
  uint16_t count[256] = {};
  int best = 0;
  std::vector<const uint8_t*> rows;  // this block's, to reset only what it counted
  rows.reserve(size_t(f) * size_t(f));
  eachBlock(
      in, size, f,
      [&](const uint8_t* r) {
        rows.push_back(r);
        for (int a = 0; a < f; ++a) {
          const int n = ++count[r[a]];
          if (n > count[best] || (n == count[best] && r[a] > best)) best = r[a];
        }
      },
      [&](size_t k) {
        out[k] = uint8_t(best);
        for (const uint8_t* r : rows)
          for (int a = 0; a < f; ++a) count[r[a]] = 0;
        rows.clear();
        best = 0;
      });
}

// The rounded mean of each channel of the RGB10_A2 gradients under each block.
void meanGradientBlocks(const uint32_t* in, glm::ivec3 size, int f, uint32_t* out) {
  const uint32_t n = uint32_t(f * f * f);
  uint32_t sx = 0, sy = 0, sz = 0;
  eachBlock(
      in, size, f,
      [&](const uint32_t* r) {
        for (int a = 0; a < f; ++a) {
          sx += r[a] & 1023u;
          sy += (r[a] >> 10) & 1023u;
          sz += (r[a] >> 20) & 1023u;
        }
      },
      [&](size_t k) {
        out[k] = ((sx + n / 2) / n) | (((sy + n / 2) / n) << 10) | (((sz + n / 2) / n) << 20);
        sx = sy = sz = 0;
      });
}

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
  return chainTexels(texelsFor(llo), levelsFor(llo)) * ((llo.meta().has_labels ? 2 : 1) + 4);
}

DenseVolume::DenseVolume(const Llo& llo)
    : dims_(llo.meta().dims), texels_(texelsFor(llo)), levels_(levelsFor(llo)), has_labels_(llo.meta().has_labels) {
  samples_ = makeTexture(texels_, GL_R8, GL_LINEAR, levels_);
  if (has_labels_) {
    labels_ = makeTexture(texels_, GL_R8UI, GL_NEAREST, levels_);
  } else {
    labels_ = makeTexture(glm::ivec3(1), GL_R8UI, GL_NEAREST, 1);  // every label is 0: a 1-texel stand-in
    const uint8_t zero = 0;
    glTextureSubImage3D(labels_.get(), 0, 0, 0, 0, 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_BYTE, &zero);
  }
  bytes_ = chainTexels(texels_, levels_) * (has_labels_ ? 2 : 1);
  const int block = 1 << (levels_ - 1), slab = std::max(block, slabSlices(texels_, 1) / block * block);
  for (int z = 0; z < texels_.z; z += slab)
    sendBox(llo, {0, 0, z}, {texels_.x, texels_.y, std::min(slab, texels_.z - z)});
  calls_ = 0;
  measureDetail(llo);
  gl::check("DenseVolume");
}

void DenseVolume::measureDetail(const Llo& llo) {
  detail_level_ = 0;
  // Every kDetailStride-th row of every kDetailStride-th slice: about a sixteenth.
  constexpr int kDetailStride = 4;
  std::vector<uint8_t> row(size_t(texels_.x));
  for (int l = 1; l < levels_; ++l) {
    const glm::ivec3 t = texels_ >> l;
    std::vector<uint8_t> level(texelCount(t));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(samples_.get(), l, GL_RED, GL_UNSIGNED_BYTE, GLsizei(level.size()), level.data());
    const auto at = [&](int x, int y, int z) {
      return float(level[(size_t(std::clamp(z, 0, t.z - 1)) * size_t(t.y) + size_t(std::clamp(y, 0, t.y - 1))) *
                             size_t(t.x) +
                         size_t(std::clamp(x, 0, t.x - 1))]);
    };
    const float inv = 1.0f / float(1 << l);
    double sum = 0.0;
    size_t n = 0;
    for (int z = 0; z < dims_.z; z += kDetailStride) {
      const float uz = (float(z) + 0.5f) * inv - 0.5f;
      const int z0 = int(std::floor(uz));
      const float fz = uz - float(z0);
      for (int y = 0; y < dims_.y; y += kDetailStride) {
        const float uy = (float(y) + 0.5f) * inv - 0.5f;
        const int y0 = int(std::floor(uy));
        const float fy = uy - float(y0);
        llo.copyRowClamped(0, y, z, dims_.x, row.data(), nullptr);
        for (int x = 0; x < dims_.x; ++x) {
          const float ux = (float(x) + 0.5f) * inv - 0.5f;
          const int x0 = int(std::floor(ux));
          const float fx = ux - float(x0);
          const auto lerp = [](float a, float b, float f) { return a + (b - a) * f; };
          const float r = lerp(lerp(lerp(at(x0, y0, z0), at(x0 + 1, y0, z0), fx), lerp(at(x0, y0 + 1, z0), at(x0 + 1, y0 + 1, z0), fx), fy),
                               lerp(lerp(at(x0, y0, z0 + 1), at(x0 + 1, y0, z0 + 1), fx), lerp(at(x0, y0 + 1, z0 + 1), at(x0 + 1, y0 + 1, z0 + 1), fx), fy),
                               fz);
          if (row[size_t(x)] == 0 && r < 0.5f) continue;  // air in both
          const double e = double(row[size_t(x)]) - double(r);
          sum += e * e;
          ++n;
        }
      }
    }
    const double rms = n ? std::sqrt(sum / double(n)) : 0.0;
    if (rms > kDetailTolerance) break;  // coarser levels lose more
    detail_level_ = l;
  }
}

void DenseVolume::enableGradients(const Llo& llo) {
  if (gradients_.get()) return;
  gradients_ = makeTexture(texels_, GL_RGB10_A2, GL_LINEAR, levels_);
  bytes_ += chainTexels(texels_, levels_) * 4;
  const size_t calls = calls_;  // uploadCalls() counts edits' sends
  const int block = 1 << (levels_ - 1), slab = std::max(block, slabSlices(texels_, 5) / block * block);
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
  sent += sendSampleLevels(llo, lo, size);
  // The box's differences changed one voxel beyond it too.
  if (gradients_.get()) sent += sendGradients(llo, lo - 1, size + 2);
  return sent;
}

size_t DenseVolume::sendSampleLevels(const Llo& llo, glm::ivec3 lo, glm::ivec3 size) {
  const SourceBox box = coarsestBlocks(lo, size, levels_, texels_);
  if (box.empty()) return 0;
  const glm::ivec3 src_lo = box.lo, src = box.size;
  const size_t nv = texelCount(src);
  if (scratch_s_.size() < nv) scratch_s_.resize(nv);
  if (has_labels_ && scratch_l_.size() < nv) scratch_l_.resize(nv);
  if (level_s_.size() < nv / 8) level_s_.resize(nv / 8);
  if (has_labels_ && level_l_.size() < nv / 8) level_l_.resize(nv / 8);
  llo.copyBoxClamped(src_lo, src, scratch_s_.data(), has_labels_ ? scratch_l_.data() : nullptr);
  unpackTightly();
  size_t sent = 0;
  for (int l = 1; l < levels_; ++l) {
    const int f = 1 << l;
    const glm::ivec3 at = src_lo / f, n3 = src / f;
    const size_t n = texelCount(n3);
    meanBlocks(scratch_s_.data(), n3, f, level_s_.data());
    glTextureSubImage3D(samples_.get(), l, at.x, at.y, at.z, n3.x, n3.y, n3.z, GL_RED, GL_UNSIGNED_BYTE,
                        level_s_.data());
    ++calls_;
    sent += n;
    if (has_labels_) {
      modeBlocks(scratch_l_.data(), n3, f, level_l_.data());
      glTextureSubImage3D(labels_.get(), l, at.x, at.y, at.z, n3.x, n3.y, n3.z, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                          level_l_.data());
      ++calls_;
      sent += n;
    }
  }
  return sent;
}

size_t DenseVolume::sendGradientLevels(const Llo& llo, glm::ivec3 lo, glm::ivec3 size) {
  const SourceBox box = coarsestBlocks(lo, size, levels_, texels_);
  if (box.empty()) return 0;
  const glm::ivec3 src_lo = box.lo, src = box.size, vs = src + 2;
  const size_t ng = texelCount(src), nv = texelCount(vs);
  if (scratch_s_.size() < nv) scratch_s_.resize(nv);
  if (scratch_g_.size() < ng) scratch_g_.resize(ng);
  if (level_g_.size() < ng / 8) level_g_.resize(ng / 8);
  // Level 0's differences over the box once (one voxel beyond it on each side feeds
  // them), then each level's means of them.
  llo.copyBoxClamped(src_lo - 1, vs, scratch_s_.data(), nullptr);
  encodeGradients(scratch_s_.data(), vs, scratch_g_.data());
  unpackTightly();
  size_t sent = 0;
  for (int l = 1; l < levels_; ++l) {
    const int f = 1 << l;
    const glm::ivec3 at = src_lo / f, n3 = src / f;
    meanGradientBlocks(scratch_g_.data(), n3, f, level_g_.data());
    glTextureSubImage3D(gradients_.get(), l, at.x, at.y, at.z, n3.x, n3.y, n3.z, GL_RGBA,
                        GL_UNSIGNED_INT_2_10_10_10_REV, level_g_.data());
    ++calls_;
    sent += 4 * texelCount(n3);
  }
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
  return 4 * n + sendGradientLevels(llo, lo, size);
}

size_t DenseVolume::upload(const Llo& llo, std::span<const uint32_t> leaves, std::span<const CodeKey> roots) {
  boxes_.clear();
  for (uint32_t i : leaves) {
    const LloNode& n = llo.node(i);
    const glm::ivec3 o = llo.nodeOrigin(n);
    boxes_.push_back({o, o + glm::ivec3(llo.nodeEdge(n))});
  }
  for (CodeKey k : roots) {
    const glm::ivec3 o = llo.keyOrigin(k);
    boxes_.push_back({o, o + glm::ivec3(llo.keyEdge(k))});
  }
  mergeBoxRuns(boxes_, kMergeSlack, merged_);
  size_t bytes = 0;
  for (const VoxelBox& b : merged_) bytes += sendBox(llo, b.lo, b.hi - b.lo);
  return bytes;
}

}  // namespace microsim
