#include "rt/audio/wav_file.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "scene/error.h"

namespace microsim {
namespace {

void put16(unsigned char* b, uint16_t v) {
  b[0] = uint8_t(v);
  b[1] = uint8_t(v >> 8);
}
void put32(unsigned char* b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[i] = uint8_t(v >> (8 * i));
}

// The 44-byte header of a PCM WAV: RIFF, then the "fmt " and "data" chunks.
void header(unsigned char h[44], int rate, uint32_t data_bytes) {
  std::memcpy(h, "RIFF", 4);
  put32(h + 4, 36 + data_bytes);
  std::memcpy(h + 8, "WAVEfmt ", 8);
  put32(h + 16, 16);  // fmt chunk size
  put16(h + 20, 1);   // PCM
  put16(h + 22, 1);   // mono
  put32(h + 24, uint32_t(rate));
  put32(h + 28, uint32_t(rate) * 2);  // bytes per second
  put16(h + 32, 2);                    // block align
  put16(h + 34, 16);                   // bits per sample
  std::memcpy(h + 36, "data", 4);
  put32(h + 40, data_bytes);
}

}  // namespace

WavFile::WavFile(const std::string& path, int sample_rate, const std::string& what) : path_(path), rate_(sample_rate) {
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw InputError(what, "cannot write '" + path + "': " + std::strerror(errno));
  unsigned char h[44];
  header(h, rate_, 0);
  failed_ = std::fwrite(h, 1, sizeof h, f_) != sizeof h;
}

WavFile::~WavFile() { (void)close(); }

void WavFile::append(const float* samples, size_t n) noexcept {
  if (!f_) return;
  unsigned char b[2 * 256];
  for (size_t at = 0; at < n;) {
    const size_t m = std::min<size_t>(256, n - at);
    for (size_t i = 0; i < m; ++i) {
      const float s = std::clamp(samples[at + i], -1.0f, 1.0f);
      put16(b + 2 * i, uint16_t(int16_t(std::lround(double(s) * 32767.0))));
    }
    failed_ |= std::fwrite(b, 2, m, f_) != m;
    at += m;
  }
  samples_ += n;
}

bool WavFile::close() noexcept {
  if (!f_) return !failed_;
  unsigned char h[44];
  header(h, rate_, uint32_t(std::min<uint64_t>(samples_ * 2, 0xffffffffu - 36)));
  failed_ |= std::fseek(f_, 0, SEEK_SET) != 0 || std::fwrite(h, 1, sizeof h, f_) != sizeof h;
  failed_ |= std::fclose(f_) != 0;
  f_ = nullptr;
  return !failed_;
}

}  // namespace microsim
