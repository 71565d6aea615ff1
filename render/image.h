#pragma once
// An RGBA8 image and its PNG file form (libpng). Setup/render thread; allocates.
#include <cstdint>
#include <string>
#include <vector>

namespace microsim {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // row 0 is the top row
  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(size_t(w) * size_t(h) * 4, 0) {}
  uint8_t* pixel(int x, int y) noexcept { return rgba.data() + (size_t(y) * size_t(width) + size_t(x)) * 4; }
  const uint8_t* pixel(int x, int y) const noexcept { return rgba.data() + (size_t(y) * size_t(width) + size_t(x)) * 4; }
};

// Throws std::runtime_error naming the path on failure.
void writePng(const std::string& path, const Image& img);
Image readPng(const std::string& path);

// Peak signal-to-noise ratio over RGB [dB]; infinity for identical images.
double psnr(const Image& a, const Image& b);
// |a - b| per channel, scaled by `gain`, alpha opaque.
Image diffImage(const Image& a, const Image& b, int gain = 4);

}  // namespace microsim
