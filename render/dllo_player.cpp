#include "render/dllo_player.h"

#include <chrono>
#include <stdexcept>

namespace microsim {
namespace {
double ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

DlloPlayer::DlloPlayer(const DlloSeries& series, const TransferFunction& tf, AtlasBorders borders, Proxies proxies)
    : series_(series),
      tf_(tf),
      borders_(borders),
      proxies_(proxies),
      working_(series.first),
      renderer_(std::make_unique<OctantRenderer>(working_, proxies, 0, borders)) {
  renderer_->setTransferFunction(working_, tf_);
  if (frames() > 1) {
    Llo last = series_.first;
    for (size_t i = 0; i < series_.deltas.size(); ++i)
      if (applyDllo(last, series_.deltas[i]) != ApplyStatus::kOk)
        throw std::runtime_error("dLLO of frame " + std::to_string(i + 2) + " does not apply");
    wrap_ = differenceLlo(last, series_.first);
    back_.resize(series_.deltas.size());
  }
  changes_.leaves.reserve(4096);
  changes_.roots.reserve(1024);
  changes_.borders.reserve(4096);
  changes_.border_roots.reserve(1024);
}

StepStats DlloPlayer::step(bool loop) {
  if (frame_ >= frames()) {
    if (!loop) return {};
    if (frames() == 1) return seek(1);
    return apply(wrap_, 1);
  }
  // Record the way back the first time this step is played; it never changes. Every
  // frame is reached by playing the steps before it, so back_[0..recorded_) covers
  // every frame below the furthest one reached.
  const size_t i = size_t(frame_ - 1);
  if (i < recorded_) return apply(series_.deltas[i], frame_ + 1);
  const StepStats s = apply(series_.deltas[i], frame_ + 1, &back_[i]);
  recorded_ = i + 1;
  return s;
}

StepStats DlloPlayer::apply(const Dllo& d, int to_frame, Dllo* undo) {
  StepStats s;
  changes_.leaves.clear();
  changes_.roots.clear();
  changes_.borders.clear();
  changes_.border_roots.clear();
  const auto t0 = std::chrono::steady_clock::now();
  if (applyDllo(working_, d, &changes_, undo) != ApplyStatus::kOk)
    throw std::runtime_error("dLLO to frame " + std::to_string(to_frame) + " does not apply");
  s.apply_ms = ms(t0);
  const auto t1 = std::chrono::steady_clock::now();
  const OctantRenderer::BorderHints hints{changes_.borders, changes_.border_roots};
  const size_t calls0 = renderer_->uploadCallsTotal();
  s.bytes_uploaded = renderer_->applyChanges(working_, changes_.leaves, changes_.roots, &hints);
  s.upload_ms = ms(t1);
  s.upload_calls = renderer_->uploadCallsTotal() - calls0;
  for (uint32_t leaf : changes_.leaves) s.bricks_uploaded += working_.node(leaf).kind == NodeKind::kBrick;
  s.changed_octants = d.changed_octants;
  frame_ = to_frame;
  return s;
}

StepStats DlloPlayer::seek(int k) {
  if (k < 1 || k > frames()) throw std::out_of_range("frame " + std::to_string(k));
  StepStats s;
  last_seek_stepped_ = false;
  auto add = [&s](const StepStats& one) {
    s.apply_ms += one.apply_ms;
    s.upload_ms += one.upload_ms;
    s.bytes_uploaded += one.bytes_uploaded;
    s.bricks_uploaded += one.bricks_uploaded;
    s.upload_calls += one.upload_calls;
  };
  if (k < frame_) {
    // Back by reverse steps (all recorded on the way here) when together they carry
    // fewer bytes than a rebuild sends: each brick sent is one slot (or its voxels in
    // the dense scan), and a rebuild sends every slot (or the whole scan).
    size_t bricks = 0;
    for (int f = k; f < frame_; ++f) bricks += back_[size_t(f - 1)].brick_count;
    if (bricks * renderer_->bytesPerBrick() >= renderer_->wholeUploadBytes(working_)) return rebuild(k);
    while (frame_ > k) add(apply(back_[size_t(frame_ - 2)], frame_ - 1));
    last_seek_stepped_ = true;
    return s;
  }
  while (frame_ < k) add(step(false));
  return s;
}

StepStats DlloPlayer::rebuild(int k) {
  StepStats s;
  const auto t0 = std::chrono::steady_clock::now();
  working_ = series_.first;
  for (int i = 2; i <= k; ++i)
    if (applyDllo(working_, series_.deltas[size_t(i - 2)]) != ApplyStatus::kOk)
      throw std::runtime_error("dLLO of frame " + std::to_string(i) + " does not apply");
  s.apply_ms = ms(t0);
  const auto t1 = std::chrono::steady_clock::now();
  const Lighting light = renderer_->lighting();
  renderer_ = std::make_unique<OctantRenderer>(working_, proxies_, 0, borders_);
  renderer_->setTransferFunction(working_, tf_);
  renderer_->setLighting(light);
  s.upload_ms = ms(t1);
  s.bytes_uploaded = renderer_->bytesUploadedTotal();
  s.upload_calls = renderer_->uploadCallsTotal();
  frame_ = k;
  return s;
}

void DlloPlayer::draw(const Camera& cam, double step_mm, FrameTarget& target, const std::vector<Instrument>& inst) {
  renderer_->draw(working_, cam, inst, step_mm, target);
}

}  // namespace microsim
