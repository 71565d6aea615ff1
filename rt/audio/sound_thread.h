#pragma once
// The audio thread: it synthesises the instruments' sound (rt/audio/instrument_synth.h)
// from the newest SoundParams the haptic thread published (a wait-free LatestValue: the
// haptic thread never waits for it) and the vessel's distance the render thread
// measures, and plays it through OpenAL Soft, writes it to a WAV file, or both (the
// same samples). It never blocks either loop; it sleeps between blocks.
//
// Playing, it keeps 4 blocks of 5 ms queued: a change reaches the device within about
// 25 ms plus the device's own latency (both measured, in report()). Writing a WAV alone
// (headless, or a replay at any speed), it follows the session's clock in the params,
// so the file's time is the session's time.
#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "devices/lockfree/latest_value.h"
#include "rt/audio/sound_track.h"
#include "rt/sound_params.h"

namespace microsim {

class AudioOut;

struct SoundSettings {
  SynthSettings synth;
  bool live = true;              // play through the audio device (a warning, then silence, if there is none)
  std::string wav_path;          // also write the mix here (empty: no file)
  double warn_distance_mm = 3.0;  // the proximity tone starts this far from the vessel
  std::string alsoft_conf;        // OpenAL Soft's settings (config/alsoft.conf: 5 ms periods)
};

struct SoundReport {
  bool played = false;        // an audio device played it
  std::string device;         // its name
  std::string warning;        // why nothing played, when live was asked for
  std::string wav_path;
  uint64_t wav_samples = 0;
  uint64_t blocks = 0, underruns = 0;
  // From a tick's parameters to the block they shaped leaving for the device, plus what
  // was queued ahead of it and the device's own latency [ms].
  double latency_p50_ms = 0.0, latency_p99_ms = 0.0, latency_max_ms = 0.0, device_latency_ms = 0.0;
};

class SoundThread {
 public:
  static constexpr int kSampleRate = SoundTrack::kSampleRate;
  static constexpr size_t kBlock = SoundTrack::kBlock;
  static constexpr int kQueued = 4;

  // Setup thread. Opens the WAV file (InputError naming --audio-out when it cannot).
  SoundThread(const SoundSettings& s, LatestValue<SoundParams>& params, LatestValue<double>& vessel_mm);
  ~SoundThread();
  SoundThread(const SoundThread&) = delete;
  SoundThread& operator=(const SoundThread&) = delete;

  // Opens the audio device when live (its absence is a warning, not an error) and
  // starts the thread. stop() writes the WAV up to the last parameters' time and closes.
  void start();
  void stop();
  SoundReport report() const;  // after stop()

 private:
  void run();
  SoundSettings s_;
  LatestValue<SoundParams>& params_;
  LatestValue<double>& vessel_mm_;
  SoundTrack track_;
  std::unique_ptr<AudioOut> out_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  SoundParams last_{};
  double vessel_last_mm_ = -1.0;
  std::vector<double> latencies_ms_;  // reserved at start; one per block played, while there is room
  SoundReport report_;
};

}  // namespace microsim
