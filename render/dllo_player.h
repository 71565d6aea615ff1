#pragma once
// 4D playback: the working LLO is updated by each dLLO in turn and only the bricks of
// changed subtrees are re-uploaded, through the same path as cutting; the display-order
// arrays are spliced, not rebuilt.
//
// Each forward step also records its reverse dLLO, the first time it is played (the
// subtrees it replaced, as they were). Stepping or seeking back is then a run of steps
// too, uploading only what changed, while their reverse dLLOs together carry fewer
// bricks than the tree holds (a rebuild uploads every brick). Otherwise seeking back
// rebuilds from LLO1 and re-applies the dLLOs up to the target (dLLOs are small, so
// replaying k of them costs less than keyframes would in memory, and LLO1 must be kept
// anyway), then rebuilds the renderer once for the new tree. Looping from the last frame to the first is a step,
// not a seek: the player differences LLO_N against LLO1 once, at construction, and
// applies that dLLO at the wrap. Render thread; GL current; allocates while it records
// reverse dLLOs of frames not yet played.
#include <memory>
#include <vector>

#include "render/octant_renderer.h"
#include "scene/dllo_file.h"

namespace microsim {

struct StepStats {
  double apply_ms = 0.0, upload_ms = 0.0;
  size_t bricks_uploaded = 0, bytes_uploaded = 0, upload_calls = 0, changed_octants = 0;
};

class DlloPlayer {
 public:
  // `proxies` picks the octant renderer (render/octant_renderer.h; by default the dense
  // one where the scan fits), `borders` the atlas layout of the others
  // (render/brick_atlas.h): without borders a step re-sends only the changed bricks,
  // never a neighbour's border.
  DlloPlayer(const DlloSeries& series, const TransferFunction& tf, AtlasBorders borders = AtlasBorders::kCopied,
             Proxies proxies = Proxies::kAuto);
  int frame() const noexcept { return frame_; }  // 1-based
  int frames() const noexcept { return series_.frames(); }
  // Advances one frame (wrapping to 1 with `loop`, else staying at the last).
  StepStats step(bool loop);
  // The dLLO from the last frame back to the first (empty for a single frame).
  const Dllo& wrap() const noexcept { return wrap_; }
  // Jumps to frame k (1-based): forwards by steps; backwards by reverse steps where
  // they carry fewer bricks than a rebuild sends, else by a rebuild from LLO1.
  StepStats seek(int k);
  // Rebuilds the working LLO at frame k from LLO1 and the renderer from it: a whole
  // upload (what seek() does when the reverse steps would send more).
  StepStats rebuild(int k);
  // Whether the last seek() went back by reverse steps (false: rebuilt, or forwards).
  bool lastSeekStepped() const noexcept { return last_seek_stepped_; }
  void draw(const Camera& cam, double step_mm, FrameTarget& target, const std::vector<Instrument>& inst = {});
  const Llo& working() const noexcept { return working_; }
  OctantRenderer& renderer() noexcept { return *renderer_; }

 private:
  const DlloSeries& series_;
  TransferFunction tf_;
  AtlasBorders borders_;
  Proxies proxies_;
  Llo working_;
  std::unique_ptr<OctantRenderer> renderer_;
  StepStats apply(const Dllo& d, int to_frame, Dllo* undo = nullptr);
  Dllo wrap_;
  std::vector<Dllo> back_;  // back_[k - 1]: frame k + 1 to frame k
  size_t recorded_ = 0;     // back_[0..recorded_) are recorded
  bool last_seek_stepped_ = false;
  ApplyChanges changes_;
  int frame_ = 1;
};

}  // namespace microsim
