#pragma once
// A WAV file (RIFF, PCM, 16-bit, mono) written as the audio thread renders: opened at
// setup (so that a path that cannot be written is refused before the session starts),
// appended block by block, its sizes patched in at close. Audio thread after open;
// append() writes through a stdio buffer and never allocates.
#include <cstdint>
#include <cstdio>
#include <string>

namespace microsim {

class WavFile {
 public:
  // Throws InputError(what, ...) when `path` cannot be created.
  WavFile(const std::string& path, int sample_rate, const std::string& what);
  ~WavFile();  // closes (patching the header) if close() was not called
  WavFile(const WavFile&) = delete;
  WavFile& operator=(const WavFile&) = delete;

  // Samples in [-1, 1], clamped and written as 16-bit PCM.
  void append(const float* samples, size_t n) noexcept;
  // Patches the RIFF and data sizes; false when a write failed.
  bool close() noexcept;
  uint64_t samples() const noexcept { return samples_; }
  const std::string& path() const noexcept { return path_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  int rate_;
  uint64_t samples_ = 0;
  bool failed_ = false;
};

}  // namespace microsim
