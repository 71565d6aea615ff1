#pragma once
// The per-pixel sample phase shared by every renderer: samples along the ray through
// pixel (x, y) (GL window coordinates, y up) lie at t = (k + phase) * step. A constant
// phase (0.5) draws concentric rings on opaque surfaces in a magnified view; a hashed
// one turns them into fine noise. The GLSL twin is samplePhase() in render/shaders/volume_prelude.glsl.
#include <cstdint>

namespace microsim {

constexpr double samplePhase(uint32_t x, uint32_t y) noexcept {
  uint32_t h = x * 747796405u + y * 2891336453u;
  h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
  h = (h >> 22u) ^ h;
  return double(h & 0xffffu) / 65536.0;
}

}  // namespace microsim
