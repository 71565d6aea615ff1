#pragma once
// Empty-space leaping for the dense octant renderer (Proxies::kDense): the octree's
// visible leaves, gathered into blocks of blockEdge() voxels, bound each pixel's ray.
// The outer faces of the visible blocks (a face whose neighbour block shows nothing),
// each on its block's box grown by one voxel so that trilinear samples reaching into
// a neighbour are kept, are rasterised with GL_MIN blending into the frame target's
// ray-bounds texture: the nearest entry and the farthest exit of every pixel's ray.
// The ray then marches only between them. A ray that enters the union of the blocks
// crosses one of these faces, so nothing visible is skipped; empty space inside the
// union is sampled (it is transparent), not leapt.
// Render thread; GL current. rebuild() allocates while the face list grows.
#include <cstdint>
#include <span>
#include <vector>

#include "render/camera.h"
#include "render/frame.h"
#include "render/view_block.h"
#include "render/gl_util.h"
#include "scene/llo.h"

namespace microsim {

class RayBounds {
 public:
  // `block_edge`: a power of two, at least the LLO's brick edge [voxels].
  RayBounds(const Llo& llo, int block_edge);
  int blockEdge() const noexcept { return block_edge_; }

  // Re-derives the visible blocks and their outer faces from the LLO's leaves and
  // `visible` (per node: 0 where the transfer function makes it transparent).
  // `extra`: blocks' low corners [voxels] to count visible whatever their leaves hold
  // (the operating field's fluid, which stands where the cuts left nothing).
  void rebuild(const Llo& llo, std::span<const uint8_t> visible, std::span<const glm::ivec3> extra = {});

  // A face to draw: the block's low corner [voxels] and which face (axis * 2 + side,
  // side 1 the high one).
  struct Face {
    glm::ivec3 block_lo;
    uint32_t face;
  };
  std::span<const Face> faces() const noexcept { return faces_; }
  // The visible blocks' low corners [voxels].
  std::span<const glm::ivec3> visibleBlocks() const noexcept { return blocks_; }

  // Clears target's ray bounds and draws `faces` (a subset of faces(), those the view
  // meets) into them; leaves that target bound.
  void draw(const Camera& cam, glm::dvec3 spacing_mm, std::span<const Face> faces, FrameTarget& target);

 private:
  struct Instance {
    float box[4];  // grown box: low corner [voxels], edge [voxels]
    uint32_t face[4];
  };
  int block_edge_;
  glm::ivec3 blocks_per_axis_;
  std::vector<uint8_t> block_visible_;
  std::vector<glm::ivec3> blocks_;
  std::vector<Face> faces_;
  std::vector<Instance> instances_;
  size_t capacity_ = 0;
  gl::Program prog_;
  ViewBlock view_;  // the camera and the spacing
  gl::Buffer buffer_;
  gl::VertexArray vao_;
};

}  // namespace microsim
