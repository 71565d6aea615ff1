#include "render/screen_region.h"

#include <algorithm>
#include <cmath>

namespace microsim {

namespace {

// The rectangle covering the 8 corners of a box given in `model` space.
bool projectCorners(const Camera& cam, const glm::dmat4& model, const glm::dvec3& lo, const glm::dvec3& hi, int pad,
                    ScreenRect& out) noexcept {
  const glm::dmat4 vp = cam.proj() * cam.view() * model;
  glm::dvec4 q8[8];
  // Outside one clip plane with every corner (beyond a side of the view, behind the
  // near plane or the eye, past the far plane): it covers no pixel.
  unsigned all_out = 0x3f;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec4 q = q8[c] = vp * glm::dvec4(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z, 1.0);
    all_out &= unsigned(q.x < -q.w) | unsigned(q.x > q.w) << 1 | unsigned(q.y < -q.w) << 2 | unsigned(q.y > q.w) << 3 |
               unsigned(q.z < -q.w) << 4 | unsigned(q.z > q.w) << 5;
  }
  if (all_out != 0) {
    out = ScreenRect{};
    return true;
  }
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const glm::dvec4& q : q8) {
    if (!(q.w > 1e-6)) return false;
    const double sx = (q.x / q.w * 0.5 + 0.5) * cam.width, sy = (q.y / q.w * 0.5 + 0.5) * cam.height;
    x0 = std::min(x0, sx);
    x1 = std::max(x1, sx);
    y0 = std::min(y0, sy);
    y1 = std::max(y1, sy);
  }
  if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(y0) || !std::isfinite(y1)) return false;
  const auto clampi = [](double v, int hi_px) { return int(std::clamp(v, 0.0, double(hi_px))); };
  out.x0 = clampi(std::floor(x0) - pad, cam.width);
  out.y0 = clampi(std::floor(y0) - pad, cam.height);
  out.x1 = clampi(std::ceil(x1) + pad, cam.width);
  out.y1 = clampi(std::ceil(y1) + pad, cam.height);
  return true;
}

}  // namespace

bool projectBox(const Camera& cam, const glm::dvec3& lo, const glm::dvec3& hi, int pad, ScreenRect& out) noexcept {
  return projectCorners(cam, glm::dmat4(1.0), lo, hi, pad, out);
}

ScreenRect unite(const ScreenRect& a, const ScreenRect& b) noexcept {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

namespace {
bool touch(const ScreenRect& a, const ScreenRect& b) noexcept {
  return a.x0 <= b.x1 && b.x0 <= a.x1 && a.y0 <= b.y1 && b.y0 <= a.y1;
}
}  // namespace

void Damage::mergeOverlaps() noexcept {
  for (bool again = true; again;) {
    again = false;
    for (int i = 0; i < n_ && !again; ++i)
      for (int j = i + 1; j < n_; ++j)
        if (touch(rects_[i], rects_[j])) {
          rects_[i] = unite(rects_[i], rects_[j]);
          rects_[j] = rects_[--n_];
          again = true;
          break;
        }
  }
}

void Damage::add(const ScreenRect& r) noexcept {
  if (r.empty() || full_) return;
  if (n_ == kMax) {
    // Merge the pair (the new one included) whose union adds the least area.
    int bi = 0, bj = kMax;
    long long best = -1;
    for (int i = 0; i < kMax; ++i)
      for (int j = i + 1; j <= kMax; ++j) {
        const ScreenRect& b = j == kMax ? r : rects_[j];
        const long long grow = unite(rects_[i], b).area() - rects_[i].area() - b.area();
        if (best < 0 || grow < best) best = grow, bi = i, bj = j;
      }
    if (bj == kMax) {
      rects_[bi] = unite(rects_[bi], r);
    } else {
      rects_[bi] = unite(rects_[bi], rects_[bj]);
      rects_[bj] = r;
    }
  } else {
    rects_[n_++] = r;
  }
  mergeOverlaps();
}

long long Damage::area() const noexcept {
  long long a = 0;
  for (int i = 0; i < n_; ++i) a += rects_[i].area();
  return a;
}

void Damage::addBox(const Camera& cam, const glm::dvec3& lo, const glm::dvec3& hi, int pad) noexcept {
  ScreenRect r;
  if (projectBox(cam, lo, hi, pad, r))
    add(r);
  else
    addFull();
}

}  // namespace microsim

namespace microsim {

void addCutDamage(Damage& d, const Camera& cam, const Llo& llo, const CutRecord& cut) noexcept {
  const glm::dvec3 c(cut.centre_mm[0], cut.centre_mm[1], cut.centre_mm[2]);
  // A voxel changed by the cut moves samples up to a voxel away (trilinear), and the
  // lighting's gradient reads half a voxel further: two voxels cover both.
  const glm::dvec3 reach = glm::dvec3(cut.radius_mm) + 2.0 * llo.meta().spacing_mm;
  d.addBox(cam, c - reach, c + reach, 2);
}

void addConvertedDamage(Damage& d, const Camera& cam, const Llo& llo, const CutChanges& changes) noexcept {
  const glm::dvec3 sp = llo.meta().spacing_mm;
  for (uint32_t i : changes.converted) {
    if (d.full()) return;
    const LloNode& n = llo.node(i);
    const glm::ivec3 o = llo.nodeOrigin(n);
    d.addBox(cam, (glm::dvec3(o) - 2.0) * sp, (glm::dvec3(o + llo.nodeEdge(n)) + 2.0) * sp, 2);  // as above
  }
}

void addInstrumentDamage(Damage& d, const Camera& cam, const std::vector<Instrument>& instruments) noexcept {
  for (const Instrument& in : instruments) {
    if (!in.mesh || in.mesh->positions.empty()) continue;
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const glm::vec3& p : in.mesh->positions) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
    ScreenRect r;
    if (projectCorners(cam, in.model, lo, hi, 3, r))
      d.add(r);
    else
      d.addFull();
  }
}

}  // namespace microsim
