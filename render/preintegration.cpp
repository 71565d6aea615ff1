#include "render/preintegration.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace microsim {

const char* classificationName(Classification c) noexcept { return c == Classification::kPre ? "pre" : "post"; }

namespace {

constexpr int kN = PreintegrationTable::kSize;
// Opacity 1 has infinite extinction: a step that opaque stays opaque to 1e-6.
constexpr double kMaxAlpha = 1.0 - 1e-6;

// One label style's integrals over intensity: S(v) of the extinction per step, K(v)
// of the colour times the extinction, at integer v (trapezoids between entries), read
// linearly between.
struct Integrals {
  std::array<double, kN> sigma, s;
  std::array<glm::dvec3, kN> colour, k;
  explicit Integrals(const glm::vec4* row) {
    for (int i = 0; i < kN; ++i) {
      sigma[size_t(i)] = -std::log1p(-std::min(double(row[i].a), kMaxAlpha));
      colour[size_t(i)] = glm::dvec3(row[i]);
    }
    s[0] = 0.0;
    k[0] = glm::dvec3(0.0);
    for (size_t i = 1; i < size_t(kN); ++i) {
      s[i] = s[i - 1] + 0.5 * (sigma[i - 1] + sigma[i]);
      k[i] = k[i - 1] + 0.5 * (colour[i - 1] * sigma[i - 1] + colour[i] * sigma[i]);
    }
  }
  template <class T>
  static T at(const std::array<T, kN>& a, double v) {
    const int i0 = std::min(int(v), kN - 2);
    const double f = v - double(i0);
    return a[size_t(i0)] + (a[size_t(i0) + 1] - a[size_t(i0)]) * f;
  }
  // The piece from intensity a to b over `len` of a step: premultiplied colour, alpha.
  glm::dvec4 piece(double a, double b, double len) const {
    double tau;
    glm::dvec3 c;
    if (std::abs(b - a) < 1e-6) {
      tau = at(sigma, a) * len;
      c = at(colour, a);
    } else {
      const double ds = at(s, b) - at(s, a);
      tau = ds / (b - a) * len;
      c = std::abs(ds) > 1e-12 ? (at(k, b) - at(k, a)) / ds : 0.5 * (at(colour, a) + at(colour, b));
    }
    const double alpha = 1.0 - std::exp(-tau);
    return glm::dvec4(c * alpha, alpha);
  }
};

}  // namespace

PreintegrationTable::PreintegrationTable(const TransferFunction& tf, double step_mm, bool labels,
                                         const PreintegrationTable* previous)
    : step_mm_(step_mm) {
  const TransferFunction c = tf.correctedFor(step_mm);
  const std::vector<glm::vec4>& lut = c.table();
  // Distinct rows of the classification table, in label order.
  std::vector<int> first_label;
  const int n_labels = labels ? TransferFunction::kLabels : 1;
  for (int l = 0; l < n_labels; ++l) {
    const glm::vec4* row = lut.data() + size_t(l) * kN;
    int found = -1;
    for (size_t r = 0; r < first_label.size() && found < 0; ++r)
      if (std::memcmp(lut.data() + size_t(first_label[r]) * kN, row, sizeof(glm::vec4) * kN) == 0) found = int(r);
    if (found < 0) {
      found = int(first_label.size());
      first_label.push_back(l);
    }
    row_of_[size_t(l)] = uint8_t(found);
  }
  rows_ = int(first_label.size());
  data_.resize(size_t(rows_) * kN * kN);
  depth_.resize(data_.size());
  source_.resize(size_t(rows_) * kN);
  const size_t table = size_t(kN) * kN;
  for (int r = 0; r < rows_; ++r) {
    const glm::vec4* src = lut.data() + size_t(first_label[size_t(r)]) * kN;
    std::copy(src, src + kN, source_.begin() + std::ptrdiff_t(r) * kN);
    const auto out = data_.begin() + std::ptrdiff_t(r * table);
    const auto out_depth = depth_.begin() + std::ptrdiff_t(r * table);
    if (std::all_of(src, src + kN, [](const glm::vec4& e) { return e.a <= 0.0f; })) {
      std::fill(out, out + std::ptrdiff_t(table), glm::vec4(0.0f));
      std::fill(out_depth, out_depth + std::ptrdiff_t(table), 1.0f);
      continue;
    }
    int reused = -1;
    if (previous && previous->step_mm_ == step_mm)
      for (int q = 0; q < previous->rows_ && reused < 0; ++q)
        if (std::memcmp(previous->source_.data() + size_t(q) * kN, src, sizeof(glm::vec4) * kN) == 0) reused = q;
    if (reused >= 0) {
      std::copy_n(previous->data_.begin() + std::ptrdiff_t(size_t(reused) * table), table, out);
      std::copy_n(previous->depth_.begin() + std::ptrdiff_t(size_t(reused) * table), table, out_depth);
      continue;
    }
    ++integrated_;
    const Integrals in(src);
    for (int sb = 0; sb < kN; ++sb)
      for (int sf = 0; sf < kN; ++sf) {
        // kParts pieces in depth order, composited front to back.
        glm::dvec4 acc(0.0);
        double depth = 0.0;
        const double len = 1.0 / kParts, dv = double(sb - sf) / kParts;
        for (int p = 0; p < kParts; ++p) {
          const glm::dvec4 piece = in.piece(sf + dv * p, sf + dv * (p + 1), len);
          depth += (1.0 - acc.a) * piece.a * (p + 0.5) * len;
          acc += (1.0 - acc.a) * piece;
        }
        const size_t at = (size_t(r) * kN + size_t(sb)) * kN + size_t(sf);
        data_[at] = glm::vec4(acc);
        depth_[at] = float(acc.a > 0.0 ? depth / acc.a : 1.0);
      }
  }
}

float PreintegrationTable::lookupDepth(float sf, float sb, uint8_t label) const noexcept {
  const size_t r = row_of_[label];
  const float x = std::clamp(sf, 0.0f, 255.0f), y = std::clamp(sb, 0.0f, 255.0f);
  const int x0 = std::min(int(x), kN - 2), y0 = std::min(int(y), kN - 2);
  const float fx = x - float(x0), fy = y - float(y0);
  auto e = [&](int xx, int yy) { return depth_[(r * kN + size_t(yy)) * kN + size_t(xx)]; };
  const float a = e(x0, y0) + (e(x0 + 1, y0) - e(x0, y0)) * fx;
  const float b = e(x0, y0 + 1) + (e(x0 + 1, y0 + 1) - e(x0, y0 + 1)) * fx;
  return a + (b - a) * fy;
}

PreintegrationTable::Segment PreintegrationTable::segment(float sf, float sb, uint8_t lf, uint8_t lb, glm::dvec3 pf,
                                                           glm::dvec3 dstep, bool labels) const noexcept {
  auto straight = [](glm::vec4 p) { return glm::vec3(p) / std::max(p.a, 1e-30f); };
  if (!labels || lf == lb) {
    const glm::vec4 a = lookup(sf, sb, lb);
    return {glm::vec4(straight(a), a.a), double(lookupDepth(sf, sb, lb)), lb};
  }
  double w = 2.0;
  for (int k = 0; k < 3; ++k)
    if (dstep[k] != 0.0) w = std::min(w, (std::floor(pf[k]) + (dstep[k] > 0.0 ? 1.0 : 0.0) - pf[k]) / dstep[k]);
  const float wf = float(std::clamp(w, 0.0, 1.0));
  const float vm = sf + (sb - sf) * wf;
  const glm::vec4 a = lookup(sf, vm, lf), b = lookup(vm, sb, lb);
  const float aa = 1.0f - std::pow(std::max(1.0f - a.a, 1e-7f), wf);
  const float ba = 1.0f - std::pow(std::max(1.0f - b.a, 1e-7f), 1.0f - wf);
  const float wb = (1.0f - aa) * ba, total = aa + wb, inv = 1.0f / std::max(total, 1e-30f);
  const glm::vec3 c = (straight(a) * aa + straight(b) * wb) * inv;
  const double depth = (double(aa) * wf * lookupDepth(sf, vm, lf) + double(wb) * (wf + (1.0 - wf) * lookupDepth(vm, sb, lb))) * inv;
  return {glm::vec4(c, total), depth, aa >= wb ? lf : lb};
}

glm::vec4 PreintegrationTable::lookup(float sf, float sb, uint8_t label) const noexcept {
  const int r = row_of_[label];
  const float x = std::clamp(sf, 0.0f, 255.0f), y = std::clamp(sb, 0.0f, 255.0f);
  const int x0 = std::min(int(x), kN - 2), y0 = std::min(int(y), kN - 2);
  const float fx = x - float(x0), fy = y - float(y0);
  const glm::vec4 a = entry(r, x0, y0) + (entry(r, x0 + 1, y0) - entry(r, x0, y0)) * fx;
  const glm::vec4 b = entry(r, x0, y0 + 1) + (entry(r, x0 + 1, y0 + 1) - entry(r, x0, y0 + 1)) * fx;
  return a + (b - a) * fy;
}

}  // namespace microsim
