#pragma once
// The paged atlas backend: the atlas kinds' drawing (render/atlas_backend.h) where the
// bricks do not fit the texture budget. A draw's rays report the cells they enter (a
// shader storage buffer, one word a cell, read back after the draw: what the rays
// reached before they stopped, not every brick in the frustum); the bricks there that
// are not resident were drawn as their means, and go up after the draw (up to
// kMaxUploadsPerDraw, the nearest first), evicting those least recently used but never
// one a view of this frame used. So a new view settles over a few frames. An edit's
// bricks go up at once; edits to a brick that is not resident stay in the LLO until it
// is next needed. Render thread; GL current.
#include <utility>
#include <vector>

#include "render/atlas_backend.h"

namespace microsim {

class PagedAtlasBackend final : public AtlasBackend {
 public:
  static constexpr size_t kMaxUploadsPerDraw = 4096;  // bricks sent per draw, at most
  PagedAtlasBackend(const Llo& llo, Proxies proxies, int region_edge, AtlasBorders borders, size_t slots);

  void beginFrame() noexcept override { ++frame_; }
  void setEvictionAge(int frames) noexcept override { eviction_age_ = uint64_t(std::max(frames, 1)); }
  bool paged() const noexcept override { return true; }
  size_t bricksMissing() const noexcept override { return missing_; }
  size_t bricksPagedIn() const noexcept override { return atlas_->pagedIn(); }
  size_t bricksEvicted() const noexcept override { return atlas_->evictions(); }

 private:
  void beforeDraw() override;
  void bindFeedback() override;
  // Reads back which cells the rays entered, makes their bricks resident and updates
  // the cell table.
  size_t afterDraw(const Llo& llo, std::span<const uint8_t> visible) override;
  // What an edit changed is where the tool is, in view: the bricks not resident (new
  // ones from a split, say) go up now rather than show as their means for a frame,
  // evicting none that the last frame used.
  size_t afterEdit(const Llo& llo, std::span<const uint8_t> visible, std::span<const uint32_t> changed) override;

  uint64_t frame_ = 0;
  size_t missing_ = 0;
  uint64_t eviction_age_ = 1;
  std::vector<uint32_t> needed_, page_changed_;
  std::vector<std::pair<uint32_t, uint32_t>> near_;  // (nearest entry [1/16 mm], leaf)
  gl::Buffer usage_;                   // per cell: the last draw's nearest ray entry
  std::vector<uint32_t> usage_shadow_;
};

}  // namespace microsim
