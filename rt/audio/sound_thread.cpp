#include "rt/audio/sound_thread.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "devices/audio/audio_out.h"
#include "devices/clock.h"
#include "devices/probe.h"

namespace microsim {
namespace {

constexpr size_t kLatencySamples = 1 << 16;  // about five minutes of blocks

}  // namespace

SoundThread::SoundThread(const SoundSettings& s, LatestValue<SoundParams>& params, LatestValue<double>& vessel_mm)
    : s_(s), params_(params), vessel_mm_(vessel_mm), track_(s.synth, s.wav_path, s.warn_distance_mm) {
  report_.wav_path = s_.wav_path;
}

SoundThread::~SoundThread() { stop(); }

void SoundThread::start() {
  if (s_.live) {
    try {
      out_ = std::make_unique<AudioOut>(kSampleRate, kQueued, s_.alsoft_conf);
      report_.device = out_->deviceName();
    } catch (const DeviceError& e) {
      report_.warning = std::string(e.what()) + ": the session goes on silently";
    }
  }
  if (!out_ && s_.wav_path.empty()) return;
  latencies_ms_.reserve(kLatencySamples);
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void SoundThread::run() {
  float block[kBlock];
  int16_t pcm[kBlock];
  while (!stop_.load(std::memory_order_acquire)) {
    // Until the render thread has measured it once, no vessel is in reach.
    if (double d; vessel_mm_.read(d)) vessel_last_mm_ = d;
    if (out_) {
      // Paced by the device: a block for each buffer it has played, with the newest
      // parameters, to the device and (the same samples) to the file.
      for (int n = out_->freeBuffers(); n > 0; --n) {
        (void)params_.read(last_);
        track_.renderBlock(last_, vessel_last_mm_, block);
        for (size_t i = 0; i < kBlock; ++i) pcm[i] = int16_t(std::lround(double(block[i]) * 32767.0));
        const int queued_ahead = kQueued - out_->freeBuffers();
        (void)out_->queue(pcm, kBlock);
        if (last_.wall_ns > 0 && latencies_ms_.size() < latencies_ms_.capacity())
          latencies_ms_.push_back(double(monotonicNs() - last_.wall_ns) * 1e-6 +
                                  double(queued_ahead) * double(SoundTrack::kBlockNs) * 1e-6);
      }
    } else {
      // A file alone: on the session's clock.
      (void)params_.read(last_);
      track_.advanceTo(last_, vessel_last_mm_);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!out_) {  // the rest of the session, up to its last tick
    (void)params_.read(last_);
    track_.advanceTo(last_, vessel_last_mm_);
  }
}

void SoundThread::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  if (out_) {
    report_.played = true;
    report_.underruns = out_->underruns();
    report_.device_latency_ms = out_->deviceLatencyS() * 1e3;
    out_.reset();
  }
  if (!latencies_ms_.empty()) {
    std::vector<double> v = latencies_ms_;
    std::sort(v.begin(), v.end());
    report_.latency_p50_ms = v[v.size() / 2] + report_.device_latency_ms;
    report_.latency_p99_ms = v[std::min(v.size() - 1, v.size() * 99 / 100)] + report_.device_latency_ms;
    report_.latency_max_ms = v.back() + report_.device_latency_ms;
  }
  report_.blocks = track_.blocks();
  report_.wav_samples = track_.samples();
  if (!track_.finish()) report_.warning = "writing " + s_.wav_path + " failed (disk full?)";
}

SoundReport SoundThread::report() const { return report_; }

}  // namespace microsim
