#pragma once
// A session's sound rendered on the session's own clock: each 5 ms block is synthesised
// with the parameters of the last tick in it, and appended to a WAV file (when given).
// Fed tick by tick (a replay), or with the newest parameters now and then (the audio
// thread writing a file alone), it makes a file whose time is the session's time. Fed
// the same ticks, it writes the same file, sample for sample. One thread; after
// construction nothing allocates.
#include <cstdint>
#include <memory>
#include <string>

#include "rt/audio/instrument_synth.h"
#include "rt/audio/wav_file.h"
#include "rt/sound_params.h"

namespace microsim {

class SoundTrack {
 public:
  static constexpr int kSampleRate = 48000;
  static constexpr size_t kBlock = 240;  // 5 ms
  static constexpr int64_t kBlockNs = int64_t(kBlock) * 1'000'000'000 / kSampleRate;

  // wav_path empty: no file (the blocks are only handed back). Opening the file may throw
  // InputError naming `what` (--audio-out).
  SoundTrack(const SynthSettings& synth, const std::string& wav_path, double warn_distance_mm,
             const std::string& what = "--audio-out");

  // One block now, with these parameters, appended to the file; into `block` (kBlock samples).
  void renderBlock(const SoundParams& p, double vessel_mm, float* block) noexcept;
  // Every block the session's clock has passed up to p.time_ns, with p.
  void advanceTo(const SoundParams& p, double vessel_mm) noexcept;
  // Whether advanceTo(p) would render a block.
  bool due(const SoundParams& p) const noexcept { return time_ns_ + kBlockNs <= p.time_ns; }
  // Closes the file; false when writing it failed.
  bool finish() noexcept;
  uint64_t samples() const noexcept { return wav_ ? wav_->samples() : 0; }
  uint64_t blocks() const noexcept { return blocks_; }

 private:
  SynthSettings synth_settings_;
  InstrumentSynth synth_;
  std::unique_ptr<WavFile> wav_;
  double warn_mm_;
  int64_t time_ns_ = 0;
  uint64_t blocks_ = 0;
};

}  // namespace microsim
