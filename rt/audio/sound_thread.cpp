#include "rt/audio/sound_thread.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "devices/audio_out.h"
#include "devices/clock.h"
#include "devices/probe.h"

namespace microsim {
namespace {

constexpr int64_t kBlockNs = int64_t(SoundThread::kBlock) * 1'000'000'000 / SoundThread::kSampleRate;
constexpr size_t kLatencySamples = 1 << 16;  // about five minutes of blocks

}  // namespace

SoundThread::SoundThread(const SoundSettings& s, LatestValue<SoundParams>& params, LatestValue<double>& vessel_mm)
    : s_(s), params_(params), vessel_mm_(vessel_mm), synth_([&] {
        SynthSettings ss = s.synth;
        ss.sample_rate = kSampleRate;
        return ss;
      }()) {
  if (!s_.wav_path.empty()) wav_ = std::make_unique<WavFile>(s_.wav_path, kSampleRate, "--audio-out");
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
  if (!out_ && !wav_) return;
  latencies_ms_.reserve(kLatencySamples);
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void SoundThread::renderBlock(float* block) noexcept {
  (void)params_.read(last_);
  (void)vessel_mm_.read(vessel_last_mm_);
  const double near = vessel_last_mm_ < 0.0 || s_.warn_distance_mm <= 0.0
                          ? 0.0
                          : std::clamp(1.0 - vessel_last_mm_ / s_.warn_distance_mm, 0.0, 1.0);
  synth_.render(last_, near, block, kBlock);
  if (wav_) wav_->append(block, kBlock);
  ++report_.blocks;
}

void SoundThread::run() {
  float block[kBlock];
  int16_t pcm[kBlock];
  while (!stop_.load(std::memory_order_acquire)) {
    if (out_) {
      // Paced by the device: a block for each buffer it has played.
      for (int n = out_->freeBuffers(); n > 0; --n) {
        renderBlock(block);
        for (size_t i = 0; i < kBlock; ++i) pcm[i] = int16_t(std::lround(double(block[i]) * 32767.0));
        const int queued_ahead = kQueued - out_->freeBuffers();
        (void)out_->queue(pcm, kBlock);
        if (last_.wall_ns > 0 && latencies_ms_.size() < latencies_ms_.capacity())
          latencies_ms_.push_back(double(monotonicNs() - last_.wall_ns) * 1e-6 + double(queued_ahead) * double(kBlockNs) * 1e-6);
      }
    } else {
      // A file alone: paced by the session's clock in the parameters.
      SoundParams p;
      (void)params_.read(p);
      last_ = p;
      while (wav_time_ns_ + kBlockNs <= p.time_ns && !stop_.load(std::memory_order_relaxed)) {
        renderBlock(block);
        wav_time_ns_ += kBlockNs;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!out_) {  // the rest of the session, up to its last tick
    float tail[kBlock];
    (void)params_.read(last_);
    while (wav_time_ns_ + kBlockNs <= last_.time_ns) {
      renderBlock(tail);
      wav_time_ns_ += kBlockNs;
    }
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
  if (wav_) {
    report_.wav_samples = wav_->samples();
    if (!wav_->close()) report_.warning = "writing " + s_.wav_path + " failed (disk full?)";
    wav_.reset();
  }
}

SoundReport SoundThread::report() const { return report_; }

}  // namespace microsim
