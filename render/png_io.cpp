#include <png.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "render/image.h"

namespace microsim {

void writePng(const std::string& path, const Image& img) {
  png_image p{};
  p.version = PNG_IMAGE_VERSION;
  p.width = png_uint_32(img.width);
  p.height = png_uint_32(img.height);
  p.format = PNG_FORMAT_RGBA;
  if (!png_image_write_to_file(&p, path.c_str(), 0, img.rgba.data(), 0, nullptr))
    throw std::runtime_error(path + ": cannot write PNG: " + p.message);
}

Image readPng(const std::string& path) {
  png_image p{};
  p.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&p, path.c_str())) throw std::runtime_error(path + ": cannot read PNG: " + p.message);
  p.format = PNG_FORMAT_RGBA;
  Image img(int(p.width), int(p.height));
  if (!png_image_finish_read(&p, nullptr, img.rgba.data(), 0, nullptr))
    throw std::runtime_error(path + ": cannot decode PNG: " + p.message);
  return img;
}

double psnr(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("psnr: image sizes differ");
  double se = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4)
    for (size_t c = 0; c < 3; ++c) {
      const double d = double(a.rgba[i + c]) - double(b.rgba[i + c]);
      se += d * d;
      ++n;
    }
  if (se == 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 / (se / double(n)));
}

Image diffImage(const Image& a, const Image& b, int gain) {
  Image d(a.width, a.height);
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    for (size_t c = 0; c < 3; ++c) d.rgba[i + c] = uint8_t(std::min(255, gain * std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c]))));
    d.rgba[i + 3] = 255;
  }
  return d;
}

}  // namespace microsim
