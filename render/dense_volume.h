#pragma once
// The scan as one dense 3D texture (R8 intensities, and an R8UI twin for labels when
// the scan has them), at the scan's own extent and one layer of the LLO's padding
// beyond it on each high side the cube has (so that a sample at the scan's face filters
// against the padding's zeros, as the LLO, the atlas and the CPU reference do; the low
// sides clamp, as they do), decoded from the LLO: what the dense
// octant renderer (Proxies::kDense) samples. Edits re-send only the boxes of the leaves
// and subtrees that changed, as the atlas re-sends their bricks.
// For lit frames it also holds the field's gradient per voxel (RGB10_A2, made on first
// use): the central difference at +-1 voxel on each axis, which the hardware's
// trilinear filter turns into exactly the central difference of the interpolated field
// at any point (render/lighting.h), so a lit sample costs one fetch, not six. An edit
// re-sends the gradients of its box grown by one voxel, whose differences it changed.
// Level of detail: every texture holds kMaxLevels mip levels where the scan is large
// enough (levels()), each texel of level l the mean of the 2^l voxels a side under it
// (the gradients': the mean of their differences, still per level-0 voxel; the labels':
// the most frequent label). So the texture's extent is rounded up to a multiple of the
// coarsest level's block, padding with zeros as above. An edit re-sends the texels of
// every level over its box.
// Render thread; GL current. Allocates at construction; upload() allocates only while
// its scratch box grows.
#include <cstdint>
#include <span>
#include <vector>

#include "render/box_merge.h"
#include "render/gl_util.h"
#include "scene/llo.h"

namespace microsim {

class DenseVolume {
 public:
  // A merged box holds at most this many times the voxels of the boxes in it.
  static constexpr double kMergeSlack = 1.5;
  // Creates the textures and sends the whole scan.
  explicit DenseVolume(const Llo& llo);
  // Re-sends the voxels of the changed leaves and of the subtrees under `roots` (a split
  // leaf, a replaced subtree), clipped to the scan: runs of neighbouring boxes as one
  // (render/box_merge.h, at most kMergeSlack times their voxels), each box's samples,
  // labels, gradients and levels in one call per texture and level. Returns the bytes sent.
  size_t upload(const Llo& llo, std::span<const uint32_t> leaves, std::span<const CodeKey> roots);

  GLuint samples() const noexcept { return samples_.get(); }
  GLuint labels() const noexcept { return labels_.get(); }
  // Makes the gradient texture and sends it whole, if it is not there yet. Allocates.
  void enableGradients(const Llo& llo);
  bool hasGradients() const noexcept { return gradients_.get() != 0; }
  // RGB10_A2: per axis 512 + the difference of the voxel's two neighbours (twice the
  // central difference [intensity per voxel]), exact; A unused. 0 until enableGradients().
  GLuint gradients() const noexcept { return gradients_.get(); }
  static constexpr int kMaxLevels = 4;  // level 0 and three coarser ones, where the scan is large enough
  int levels() const noexcept { return levels_; }
  // The coarsest level that still holds the scan's detail: trilinear interpolation of
  // it gives back level 0 within kDetailTolerance (RMS, intensity 0-255, over the voxels
  // that are not air in both; measured on a sixteenth of the rows at construction).
  // 0 for a scan with detail at its own spacing; 1 for one resampled finer than it was
  // acquired (render/level_of_detail.h).
  // 4 is about 36 dB on the intensities, between what interpolation loses of a scan at
  // its own spacing (ch2 at 2 mm: 7.4) and of ch2 resampled to 0.5 mm with noise of +-2
  // (at 1 mm: 2.9, of which 1.4 is the noise).
  static constexpr double kDetailTolerance = 4.0;
  int detailLevel() const noexcept { return detail_level_; }
  glm::ivec3 dims() const noexcept { return dims_; }      // the scan [voxels]
  glm::ivec3 texels() const noexcept { return texels_; }  // the texture: dims() and the padding layer
  bool hasLabels() const noexcept { return has_labels_; }
  // Bytes held on the GPU (samples, labels where the scan has them, gradients once lit).
  size_t bytes() const noexcept { return bytes_; }
  // Bytes the textures need for `llo`'s scan, before making them, gradients included
  // (lighting is on by default).
  static size_t bytesFor(const Llo& llo) noexcept;
  size_t uploadCalls() const noexcept { return calls_; }

 private:
  size_t sendBox(const Llo& llo, glm::ivec3 lo, glm::ivec3 size);
  size_t sendGradients(const Llo& llo, glm::ivec3 lo, glm::ivec3 size);
  // Levels 1 and up over the level-0 box [lo, lo + size): the samples and labels, or
  // the gradients.
  size_t sendSampleLevels(const Llo& llo, glm::ivec3 lo, glm::ivec3 size);
  size_t sendGradientLevels(const Llo& llo, glm::ivec3 lo, glm::ivec3 size);
  void measureDetail(const Llo& llo);
  int detail_level_ = 0;
  glm::ivec3 dims_, texels_;
  int levels_ = 1;
  bool has_labels_;
  size_t bytes_ = 0, calls_ = 0;
  gl::Texture samples_, labels_, gradients_;
  std::vector<uint8_t> scratch_s_, scratch_l_, level_s_, level_l_;
  std::vector<uint32_t> scratch_g_, level_g_;
  std::vector<VoxelBox> boxes_, merged_;
};

}  // namespace microsim
