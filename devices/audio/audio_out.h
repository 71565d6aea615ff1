#pragma once
// Sound out through OpenAL Soft: one streaming source fed with a queue of 16-bit mono
// buffers. OpenAL Soft picks the backend (PulseAudio, ALSA, OSS; ALSOFT_DRIVERS=null
// gives a device that plays into nothing at the real rate, as CI uses).
//
//   constructor       setup thread; opens the device; throws DeviceError when there is none.
//   freeBuffers() / queue() / deviceLatencyS()
//                     the audio thread only; noexcept, no allocation, never block.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace microsim {

class AudioOut {
 public:
  // alsoft_conf: OpenAL Soft settings to read after the system's and the user's (its
  // ALSOFT_CONF), unless ALSOFT_CONF is set already; empty: none.
  AudioOut(int sample_rate, int buffers, const std::string& alsoft_conf = "");
  ~AudioOut();
  AudioOut(const AudioOut&) = delete;
  AudioOut& operator=(const AudioOut&) = delete;

  // Buffers the device has played (or never had), each of which can take a block now.
  int freeBuffers() noexcept;
  // Queues a block and keeps the source playing (restarting it after an underrun);
  // false on an OpenAL error or when no buffer is free.
  bool queue(const int16_t* samples, size_t n) noexcept;
  // The device's own latency after the queue [s] (AL_SOFT_source_latency); 0 unknown.
  double deviceLatencyS() noexcept;
  uint64_t underruns() const noexcept { return underruns_; }
  const std::string& deviceName() const noexcept { return name_; }

 private:
  void* device_ = nullptr;   // ALCdevice
  void* context_ = nullptr;  // ALCcontext
  unsigned source_ = 0;
  std::vector<unsigned> free_;  // buffers not queued (capacity fixed at construction)
  int rate_;
  bool started_ = false;
  uint64_t underruns_ = 0;
  std::string name_;
};

}  // namespace microsim
