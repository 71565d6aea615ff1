#include "scene/instruments/contact_field.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace microsim {
namespace {

// The normalised 1D taps of the discrete Gaussian.
std::array<float, 2 * ContactField::kRadius + 1> taps() {
  std::array<float, 2 * ContactField::kRadius + 1> w{};
  double sum = 0.0;
  for (int i = -ContactField::kRadius; i <= ContactField::kRadius; ++i) {
    const double g = std::exp(-0.5 * i * i / (ContactField::kSigmaVoxels * ContactField::kSigmaVoxels));
    w[size_t(i + ContactField::kRadius)] = float(g);
    sum += g;
  }
  for (float& x : w) x = float(x / sum);
  return w;
}

// Filters `f` (dims d, x fastest) along one axis in place, zero beyond the volume.
void blurAxis(std::vector<float>& f, glm::ivec3 d, int axis) {
  static const auto w = taps();
  const size_t stride = axis == 0 ? 1 : axis == 1 ? size_t(d.x) : size_t(d.x) * size_t(d.y);
  const int n = d[axis];
  const int a = axis == 0 ? 1 : 0, b = axis == 2 ? 1 : 2;
  std::vector<float> line(static_cast<size_t>(n));
  for (int v = 0; v < d[b]; ++v)
    for (int u = 0; u < d[a]; ++u) {
      glm::ivec3 p(0);
      p[a] = u;
      p[b] = v;
      const size_t base = (size_t(p.z) * size_t(d.y) + size_t(p.y)) * size_t(d.x) + size_t(p.x);
      for (int i = 0; i < n; ++i) line[size_t(i)] = f[base + size_t(i) * stride];
      for (int i = 0; i < n; ++i) {
        float s = 0.0f;
        const int lo = std::max(0, i - ContactField::kRadius), hi = std::min(n - 1, i + ContactField::kRadius);
        for (int j = lo; j <= hi; ++j) s += w[size_t(j - i + ContactField::kRadius)] * line[size_t(j)];
        f[base + size_t(i) * stride] = s;
      }
    }
}

}  // namespace

ContactField::ContactField(const Llo& llo, const TissueTable& tissues) : dims_(llo.meta().dims) {
  const size_t n = size_t(dims_.x) * size_t(dims_.y) * size_t(dims_.z);
  std::vector<uint8_t> is_solid(n), is_rigid(n);
  std::vector<uint8_t> samples(size_t(dims_.x)), labels(size_t(dims_.x));
  for (int z = 0; z < dims_.z; ++z)
    for (int y = 0; y < dims_.y; ++y) {
      llo.copyRowClamped(0, y, z, dims_.x, samples.data(), labels.data());
      const size_t row = (size_t(z) * size_t(dims_.y) + size_t(y)) * size_t(dims_.x);
      for (int x = 0; x < dims_.x; ++x) {
        const TissueProps& t = tissues[labels[size_t(x)]];
        const bool s = samples[size_t(x)] != 0 && t.solid();
        is_solid[row + size_t(x)] = s;
        is_rigid[row + size_t(x)] = s && t.rigid;
      }
    }
  const auto build = [&](const std::vector<uint8_t>& in, std::vector<uint8_t>& out) {
    std::vector<float> f(in.begin(), in.end());
    for (int axis = 0; axis < 3; ++axis) blurAxis(f, dims_, axis);
    out.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const double v = in[i] ? std::max(double(f[i]), kSolidFloor) : std::min(double(f[i]), kEmptyCeiling);
      out[i] = uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
    }
  };
  build(is_solid, solid_);
  build(is_rigid, rigid_);
}

}  // namespace microsim
