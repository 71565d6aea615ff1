#include "render/ray_bounds.h"

#include <glm/gtc/type_ptr.hpp>

#include "render/proxy_cube.h"
#include "render/shader_programs.h"

namespace microsim {

RayBounds::RayBounds(const Llo& llo, int block_edge)
    : block_edge_(block_edge), prog_(gl::program(shaders::boundsRecipe())) {
  if (block_edge < llo.brickEdge() || (block_edge & (block_edge - 1)) != 0 || block_edge > llo.treeEdge())
    throw GlError("ray bounds: the block edge must be a power of two from the brick edge to the cube's");
  // Blocks that meet the scan's extent (the cube beyond it is padding, never stored).
  blocks_per_axis_ = (llo.meta().dims + block_edge - 1) / block_edge;
  block_visible_.assign(size_t(blocks_per_axis_.x) * size_t(blocks_per_axis_.y) * size_t(blocks_per_axis_.z), 0);
  buffer_ = gl::createBuffer();
  GLuint v;
  glCreateVertexArrays(1, &v);
  vao_ = gl::VertexArray(v);
  setupInstanceAttributes(v);
  gl::check("RayBounds");
}

void RayBounds::rebuild(const Llo& llo, std::span<const uint8_t> visible, std::span<const glm::ivec3> extra) {
  std::fill(block_visible_.begin(), block_visible_.end(), uint8_t(0));
  const glm::ivec3 nb = blocks_per_axis_;
  auto index = [&](glm::ivec3 b) { return (size_t(b.z) * size_t(nb.y) + size_t(b.y)) * size_t(nb.x) + size_t(b.x); };
  const int s = llo.meta().brick_log2, per_block = block_edge_ >> s;
  const glm::ivec3 cells = nb * per_block;
  const int cells_axis = llo.cellsPerAxis();
  for (int z = 0; z < std::min(cells.z, cells_axis); ++z)
    for (int y = 0; y < std::min(cells.y, cells_axis); ++y)
      for (int x = 0; x < std::min(cells.x, cells_axis); ++x) {
        const uint32_t leaf = llo.leafAtCell(x, y, z);
        if (leaf != kNoNode && visible[leaf]) block_visible_[index(glm::ivec3(x, y, z) / per_block)] = 1;
      }
  for (const glm::ivec3& lo : extra) {
    const glm::ivec3 b = lo / block_edge_;
    if (glm::all(glm::greaterThanEqual(b, glm::ivec3(0))) && glm::all(glm::lessThan(b, nb))) block_visible_[index(b)] = 1;
  }
  blocks_.clear();
  faces_.clear();
  for (int z = 0; z < nb.z; ++z)
    for (int y = 0; y < nb.y; ++y)
      for (int x = 0; x < nb.x; ++x) {
        const glm::ivec3 b(x, y, z);
        if (!block_visible_[index(b)]) continue;
        blocks_.push_back(b * block_edge_);
        for (uint32_t f = 0; f < 6; ++f) {
          glm::ivec3 n = b;
          n[int(f >> 1)] += (f & 1) ? 1 : -1;
          const bool outside = glm::any(glm::lessThan(n, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(n, nb));
          if (outside || !block_visible_[index(n)]) faces_.push_back({b * block_edge_, f});
        }
      }
}

void RayBounds::draw(const Camera& cam, glm::dvec3 spacing, std::span<const Face> faces, FrameTarget& target) {
  target.beginRayBounds();
  if (faces.empty()) return;
  instances_.clear();
  const float e = float(block_edge_ + 2);
  for (const Face& f : faces)
    instances_.push_back({{float(f.block_lo.x - 1), float(f.block_lo.y - 1), float(f.block_lo.z - 1), e}, {f.face, 0, 0, 0}});
  if (instances_.size() > capacity_) {
    capacity_ = instances_.size() * 3 / 2;
    glNamedBufferData(buffer_.get(), GLsizeiptr(capacity_ * sizeof(Instance)), nullptr, GL_STREAM_DRAW);
    glVertexArrayVertexBuffer(vao_.get(), 1, buffer_.get(), 0, sizeof(Instance));
  }
  glNamedBufferSubData(buffer_.get(), 0, GLsizeiptr(instances_.size() * sizeof(Instance)), instances_.data());
  glUseProgram(prog_.get());
  view_.write(viewBlockOf(cam, 1.0, spacing, target.width(), target.height(), Lighting{}));
  glBindVertexArray(vao_.get());
  glDrawArraysInstanced(GL_TRIANGLES, 0, 6, GLsizei(instances_.size()));
  glBlendEquation(GL_FUNC_ADD);
  gl::check("RayBounds::draw");
}

}  // namespace microsim
