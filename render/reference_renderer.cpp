#include "render/reference_renderer.h"

#include "render/sample_phase.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>

namespace microsim {

ReferenceRenderer::ReferenceRenderer(const Llo& llo) : edge_(llo.treeEdge()), spacing_(llo.meta().spacing_mm) {
  llo.decodeCube(samples_, labels_);
}

float ReferenceRenderer::sample(glm::dvec3 p) const noexcept {
  const double hi = edge_ - 1;
  const glm::dvec3 q = glm::clamp(p - 0.5, glm::dvec3(0.0), glm::dvec3(hi));
  const glm::ivec3 i0 = glm::ivec3(glm::floor(q));
  const glm::ivec3 i1 = glm::min(i0 + 1, glm::ivec3(edge_ - 1));
  const glm::dvec3 f = q - glm::dvec3(i0);
  auto at = [&](int x, int y, int z) {
    return double(samples_[(size_t(z) * size_t(edge_) + size_t(y)) * size_t(edge_) + size_t(x)]);
  };
  double v = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int x = (c & 1) ? i1.x : i0.x, y = (c & 2) ? i1.y : i0.y, z = (c & 4) ? i1.z : i0.z;
    const double w = ((c & 1) ? f.x : 1 - f.x) * ((c & 2) ? f.y : 1 - f.y) * ((c & 4) ? f.z : 1 - f.z);
    v += w * at(x, y, z);
  }
  return float(v);
}

glm::dvec3 ReferenceRenderer::gradientMm(glm::dvec3 p, GradientStencil stencil) const noexcept {
  // The stencils of render/lighting.h, as the shaders take them.
  if (stencil == GradientStencil::kTetrahedral) {
    constexpr double h = kGradientHalfStepVoxels;
    const double a = sample(p + glm::dvec3(h, -h, -h)), b = sample(p + glm::dvec3(-h, -h, h));
    const double e = sample(p + glm::dvec3(-h, h, -h)), f = sample(p + glm::dvec3(h, h, h));
    return glm::dvec3(a - b - e + f, -a - b + e + f, -a + b - e + f) / (4.0 * h * spacing_);
  }
  constexpr double h = kGradientStepVoxels;
  glm::dvec3 g;
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 o(0.0);
    o[a] = h;
    g[a] = double(sample(p + o)) - double(sample(p - o));
  }
  return g / (2.0 * h * spacing_);
}

uint8_t ReferenceRenderer::label(glm::dvec3 p) const noexcept {
  const glm::ivec3 i = glm::clamp(glm::ivec3(glm::floor(p)), glm::ivec3(0), glm::ivec3(edge_ - 1));
  return labels_[(size_t(i.z) * size_t(edge_) + size_t(i.y)) * size_t(edge_) + size_t(i.x)];
}

Image ReferenceRenderer::render(const Camera& cam, const TransferFunction& tf, const std::vector<Instrument>& inst,
                                double step, const Lighting& light, Classification classification,
                                GradientStencil stencil) const {
  Image img(cam.width, cam.height);
  const glm::dvec3 box = glm::dvec3(edge_) * spacing_;
  const TransferFunction ctf = tf.correctedFor(step);
  const bool pre = classification == Classification::kPre;
  const bool labels = std::any_of(labels_.begin(), labels_.end(), [](uint8_t l) { return l != 0; });
  const std::unique_ptr<PreintegrationTable> table = pre ? std::make_unique<PreintegrationTable>(tf, step, labels) : nullptr;
  const glm::dvec3 towards_light = light.towardsLight(cam);
  auto rows = [&](int y0, int y1) {
    for (int py = y0; py < y1; ++py)
      for (int px = 0; px < cam.width; ++px) {
        glm::dvec3 o, d;
        cam.ray(px, py, o, d);
        const double t_near = cam.tNear(d);
        double t_inst = 1e30;
        glm::vec3 inst_color(0.0f), c_inst(0.0f);
        glm::dvec3 n;
        if (intersectInstruments(inst, o, d, t_near, t_inst, inst_color, n))
          c_inst = shadeInstrument(inst_color, glm::vec3(n), glm::vec3(d));
        // Ray against the cube [0, box].
        double ta = t_near, tb = t_inst;
        for (int a = 0; a < 3; ++a) {
          if (std::abs(d[a]) < 1e-15) {
            if (o[a] < 0 || o[a] > box[a]) tb = -1;
            continue;
          }
          double t0 = (0.0 - o[a]) / d[a], t1 = (box[a] - o[a]) / d[a];
          if (t0 > t1) std::swap(t0, t1);
          ta = std::max(ta, t0);
          tb = std::min(tb, t1);
        }
        glm::dvec3 acc(0.0);
        double alpha = 0.0;
        if (tb > ta) {
          const double phase = samplePhase(uint32_t(px), uint32_t(cam.height - 1 - py));
          const double k0 = std::ceil(ta / step - phase);
          // Pre-integrated: the segment ending at each sample starts at the one before.
          const glm::dvec3 dstep = d / spacing_ * step;
          glm::dvec3 p_prev = (o + d * ((k0 - 1.0 + phase) * step)) / spacing_;
          float v_prev = pre ? sample(p_prev) : 0.0f;
          uint8_t l_prev = pre ? label(p_prev) : 0;
          for (double k = k0;; k += 1.0) {
            const double t = (k + phase) * step;
            if (t >= tb) break;
            const glm::dvec3 p = (o + d * t) / spacing_;
            const uint8_t l = label(p);
            const float v = sample(p);
            glm::vec4 c;
            glm::dvec3 pg = p;  // where the sample is shaded, in whose material
            uint8_t shade_label = l;
            if (pre) {
              const PreintegrationTable::Segment sg = table->segment(v_prev, v, l_prev, l, p_prev, dstep, labels);
              c = sg.c;
              pg = p_prev + dstep * sg.depth;  // where the segment deposits its opacity
              shade_label = sg.label;
              v_prev = v;
              p_prev = p;
              l_prev = l;
            } else {
              c = ctf.classify(v, l);
            }
            if (c.a <= 0.0f) continue;
            if (light.on && (1.0 - alpha) * c.a >= kMinShadeWeight) {
              const glm::vec3 lit = shadeSample(glm::vec3(c), gradientMm(pg, stencil), tf.material(shade_label),
                                                light.coaxial ? -d : towards_light, -d);
              c = glm::vec4(lit, c.a);
            }
            const double a = c.a;
            acc += (1.0 - alpha) * a * glm::dvec3(c);
            alpha += (1.0 - alpha) * a;
          }
        }
        const glm::dvec3 out = acc + (1.0 - alpha) * glm::dvec3(c_inst);
        uint8_t* pix = img.pixel(px, py);
        for (int ch = 0; ch < 3; ++ch) pix[ch] = uint8_t(std::clamp(std::lround(out[ch] * 255.0), 0L, 255L));
        pix[3] = 255;
      }
  };
  const int threads = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back(rows, cam.height * t / threads, cam.height * (t + 1) / threads);
  for (std::thread& t : pool) t.join();
  return img;
}

}  // namespace microsim
