#include "render/fluid_volume.h"

#include <algorithm>

namespace microsim {

FluidVolume::FluidVolume(glm::ivec3 dims, glm::ivec3 texels, int block_edge) : dims_(dims), texels_(texels), block_(block_edge) {}

void FluidVolume::make() {
  texture_ = gl::texture3d(GL_RGBA8, GL_LINEAR, texels_.x, texels_.y, texels_.z);
  const uint8_t zero[4] = {0, 0, 0, 0};
  glClearTexImage(texture_.get(), 0, GL_RGBA, GL_UNSIGNED_BYTE, zero);
  mirror_.assign(size_t(texels_.x) * size_t(texels_.y) * size_t(texels_.z) * 4, 0);
}

size_t FluidVolume::update(const std::vector<FieldVoxel>& pic) {
  changed_.clear();
  occupied_changed_ = false;
  if (!made() && pic.empty()) return 0;
  if (!made()) make();
  const glm::ivec3 nb = (dims_ + block_ - 1) / block_;
  const auto blockOf = [&](uint32_t i) {
    const int x = int(i % uint32_t(dims_.x)), y = int(i / uint32_t(dims_.x) % uint32_t(dims_.y)),
              z = int(i / (uint32_t(dims_.x) * uint32_t(dims_.y)));
    return uint32_t((size_t(z / block_) * size_t(nb.y) + size_t(y / block_)) * size_t(nb.x) + size_t(x / block_));
  };
  const auto put = [&](uint32_t i, const FieldVoxel* v) {
    const size_t x = i % uint32_t(dims_.x), y = i / uint32_t(dims_.x) % uint32_t(dims_.y), z = i / (uint32_t(dims_.x) * uint32_t(dims_.y));
    uint8_t* t = mirror_.data() + ((z * size_t(texels_.y) + y) * size_t(texels_.x) + x) * 4;
    t[0] = v ? v->fill : 0;
    t[1] = v ? v->blood : 0;
    t[2] = v ? v->charred : 0;
    t[3] = 0;
  };
  // Both lists run by index: walk them together.
  dirty_.clear();
  size_t a = 0, b = 0;
  const auto same = [](const FieldVoxel& p, const FieldVoxel& q) {
    return p.fill == q.fill && p.blood == q.blood && p.charred == q.charred;
  };
  while (a < shown_.size() || b < pic.size()) {
    if (b == pic.size() || (a < shown_.size() && shown_[a].index < pic[b].index)) {
      put(shown_[a].index, nullptr);
      dirty_.push_back(blockOf(shown_[a++].index));
    } else if (a == shown_.size() || pic[b].index < shown_[a].index) {
      put(pic[b].index, &pic[b]);
      dirty_.push_back(blockOf(pic[b++].index));
    } else {
      if (!same(shown_[a], pic[b])) {
        put(pic[b].index, &pic[b]);
        dirty_.push_back(blockOf(pic[b].index));
      }
      ++a;
      ++b;
    }
  }
  std::sort(dirty_.begin(), dirty_.end());
  dirty_.erase(std::unique(dirty_.begin(), dirty_.end()), dirty_.end());
  size_t bytes = 0;
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, texels_.x);
  glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, texels_.y);
  for (uint32_t id : dirty_) {
    const glm::ivec3 blk(int(id % uint32_t(nb.x)), int(id / uint32_t(nb.x) % uint32_t(nb.y)), int(id / (uint32_t(nb.x) * uint32_t(nb.y))));
    const glm::ivec3 lo = blk * block_, size = glm::min(lo + block_, dims_) - lo;
    const uint8_t* src = mirror_.data() + ((size_t(lo.z) * size_t(texels_.y) + size_t(lo.y)) * size_t(texels_.x) + size_t(lo.x)) * 4;
    glTextureSubImage3D(texture_.get(), 0, lo.x, lo.y, lo.z, size.x, size.y, size.z, GL_RGBA, GL_UNSIGNED_BYTE, src);
    bytes += size_t(size.x) * size_t(size.y) * size_t(size.z) * 4;
    changed_.push_back(lo);
  }
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
  shown_ = pic;
  // The blocks with anything in them, for the ray bounds.
  std::vector<glm::ivec3> occ;
  uint32_t last = UINT32_MAX;
  std::vector<uint32_t> ids;
  ids.reserve(pic.size());
  for (const FieldVoxel& v : pic) {
    const uint32_t id = blockOf(v.index);
    if (id != last) ids.push_back(id);
    last = id;
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (uint32_t id : ids)
    occ.push_back(glm::ivec3(int(id % uint32_t(nb.x)), int(id / uint32_t(nb.x) % uint32_t(nb.y)), int(id / (uint32_t(nb.x) * uint32_t(nb.y)))) * block_);
  occupied_changed_ = occ != occupied_;
  occupied_ = std::move(occ);
  return bytes;
}

}  // namespace microsim
