#pragma once
// Measuring sound in the tests, independently of the code that made it: a WAV file read
// as its format says, and Goertzel's recurrence for the power at any frequency.
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace microsim::test {

inline uint32_t le32(const std::string& b, size_t at) {
  return uint32_t(uint8_t(b[at])) | uint32_t(uint8_t(b[at + 1])) << 8 | uint32_t(uint8_t(b[at + 2])) << 16 |
         uint32_t(uint8_t(b[at + 3])) << 24;
}
inline uint16_t le16(const std::string& b, size_t at) { return uint16_t(uint8_t(b[at]) | uint8_t(b[at + 1]) << 8); }

// A 16-bit mono PCM WAV's samples in [-1, 1] (empty if it is not one); *rate its rate.
inline std::vector<float> readWav(const std::string& path, uint32_t* rate = nullptr) {
  std::ifstream in(path, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), {});
  if (b.size() < 44 || b.compare(0, 4, "RIFF") != 0 || b.compare(8, 8, "WAVEfmt ") != 0 || le16(b, 20) != 1 ||
      le16(b, 22) != 1 || le16(b, 34) != 16 || b.compare(36, 4, "data") != 0)
    return {};
  if (rate) *rate = le32(b, 24);
  const size_t n = std::min<size_t>(le32(b, 40), b.size() - 44) / 2;
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = float(int16_t(le16(b, 44 + 2 * i))) / 32767.0f;
  return x;
}

// The power at f [Hz] of x sampled at fs, over a Hann window: a DFT bin anywhere.
inline double power(const std::vector<float>& x, double f, double fs = 48000.0) {
  const double pi = 3.14159265358979323846;
  const double c = 2.0 * std::cos(2.0 * pi * f / fs);
  double s1 = 0.0, s2 = 0.0;
  const size_t n = x.size();
  for (size_t i = 0; i < n; ++i) {
    const double hann = 0.5 - 0.5 * std::cos(2.0 * pi * double(i) / double(n - 1));
    const double s0 = double(x[i]) * hann + c * s1 - s2;
    s2 = s1;
    s1 = s0;
  }
  return s1 * s1 + s2 * s2 - c * s1 * s2;
}

// The strongest frequency in [lo, hi] on a `step` Hz grid.
inline double peakHz(const std::vector<float>& x, double lo, double hi, double step = 2.0, double fs = 48000.0) {
  double best = lo, best_p = -1.0;
  for (double f = lo; f <= hi; f += step) {
    const double p = power(x, f, fs);
    if (p > best_p) {
      best_p = p;
      best = f;
    }
  }
  return best;
}

inline double rms(const std::vector<float>& x) {
  double s = 0.0;
  for (float v : x) s += double(v) * double(v);
  return x.empty() ? 0.0 : std::sqrt(s / double(x.size()));
}

// Samples [from_s, to_s) of x at fs.
inline std::vector<float> segment(const std::vector<float>& x, double from_s, double to_s, double fs = 48000.0) {
  const size_t a = std::min(x.size(), size_t(from_s * fs)), b = std::min(x.size(), size_t(to_s * fs));
  return std::vector<float>(x.begin() + long(a), x.begin() + long(b));
}

}  // namespace microsim::test
