#pragma once
// The operating field's picture as a texture the dense renderer samples beside the
// scan (render/octant_renderer.h): RGBA8 over the dense scan's texels, R the fluid's
// fill of the voxel, G its blood share (the rest is rinse), B char on coagulated
// tissue. Made on the first picture that has anything in it. An update re-sends only
// the blocks (blockEdge() voxels a side: the ray bounds' blocks) whose voxels changed,
// as cuts re-send only their bricks, and lists them, so that the frame redraws only
// where they show and the ray bounds take in the blocks with fluid.
// Render thread; GL current. Allocates (its CPU mirror) when made.
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "render/gl_util.h"
#include "scene/fluid/operating_field.h"

namespace microsim {

class FluidVolume {
 public:
  // dims: the scan's [voxels] (FieldVoxel's index runs over them); texels: the dense
  // textures' extent (dims and padding), which this one matches.
  FluidVolume(glm::ivec3 dims, glm::ivec3 texels, int block_edge);
  // Sends what changed since the last picture. Returns the bytes sent.
  size_t update(const std::vector<FieldVoxel>& picture);
  bool made() const noexcept { return texture_.get() != 0; }
  GLuint texture() const noexcept { return texture_.get(); }
  int blockEdge() const noexcept { return block_; }
  // The blocks (low corners [voxels]) the last update changed, and those with fluid or char.
  std::span<const glm::ivec3> changedBlocks() const noexcept { return changed_; }
  std::span<const glm::ivec3> occupiedBlocks() const noexcept { return occupied_; }
  bool occupiedChanged() const noexcept { return occupied_changed_; }
  size_t bytes() const noexcept { return made() ? mirror_.size() : 0; }

 private:
  void make();
  glm::ivec3 dims_, texels_;
  int block_;
  gl::Texture texture_;
  std::vector<uint8_t> mirror_;     // the texture's contents, RGBA
  std::vector<FieldVoxel> shown_;   // the picture it holds
  std::vector<uint32_t> dirty_;     // block ids
  std::vector<glm::ivec3> changed_, occupied_;
  bool occupied_changed_ = false;
};

}  // namespace microsim
