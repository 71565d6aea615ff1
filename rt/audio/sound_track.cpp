#include "rt/audio/sound_track.h"

#include <algorithm>

namespace microsim {
namespace {

SynthSettings atRate(SynthSettings s) {
  s.sample_rate = SoundTrack::kSampleRate;
  return s;
}

}  // namespace

SoundTrack::SoundTrack(const SynthSettings& synth, const std::string& wav_path, double warn_distance_mm, const std::string& what)
    : synth_settings_(atRate(synth)), synth_(synth_settings_), warn_mm_(warn_distance_mm) {
  if (!wav_path.empty()) wav_ = std::make_unique<WavFile>(wav_path, kSampleRate, what);
}

void SoundTrack::renderBlock(const SoundParams& p, double vessel_mm, float* block) noexcept {
  // The proximity tone: 0 at the warning distance (or none in reach), 1 at the vessel.
  const double near = vessel_mm < 0.0 || warn_mm_ <= 0.0 ? 0.0 : std::clamp(1.0 - vessel_mm / warn_mm_, 0.0, 1.0);
  synth_.render(p, near, block, kBlock);
  if (wav_) wav_->append(block, kBlock);
  ++blocks_;
}

void SoundTrack::advanceTo(const SoundParams& p, double vessel_mm) noexcept {
  float block[kBlock];
  while (due(p)) {
    renderBlock(p, vessel_mm, block);
    time_ns_ += kBlockNs;
  }
}

bool SoundTrack::finish() noexcept {
  if (!wav_) return true;
  const bool ok = wav_->close();
  return ok;
}

}  // namespace microsim
