#include "scene/instruments/shape_contact.h"

#include <algorithm>
#include <cmath>

#include "scene/instruments/wear.h"

namespace microsim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kBisections = 5;      // a quarter voxel to 1/128 of a voxel
constexpr int kTurnBisections = 7;  // a turn to 1/128 of itself

// An orthonormal pair perpendicular to unit a.
void basis(glm::dvec3 a, glm::dvec3& u, glm::dvec3& v) noexcept {
  const glm::dvec3 t = std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  u = glm::normalize(glm::cross(a, t));
  v = glm::cross(a, u);
}

}  // namespace

ShapeContact::ShapeContact(const Llo& llo, const TissueTable& tissues, ContactParams params)
    : llo_(llo), tissues_(tissues), field_(llo, tissues), p_(params) {
  const glm::dvec3 sp = llo.meta().spacing_mm;
  inv_spacing_ = 1.0 / sp;
  step_mm_ = 0.25 * std::min(sp.x, std::min(sp.y, sp.z));
  setShape(ContactShape{});
}

void ShapeContact::setShape(const ContactShape& s) noexcept {
  shape_ = s;
  const double h = 4.0 * step_mm_;  // the finest voxel edge
  const double r = std::max(s.tip_radius_mm, 1e-3);
  // A Fibonacci sphere of the most points: a surface can lie in between them by up to
  // r (1 - cos(half their spacing)), 0.012 mm for a 2 mm tip at 256 points.
  tip_n_ = kMaxShellPoints;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < tip_n_; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / tip_n_;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    tip_[size_t(i)] = r * glm::dvec3(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
  }
  shaft_n_ = 0;
  around_ = 0;
  if (s.shaft_radius_mm > 0.0 && s.shaft_length_mm > 0.0) {
    const double rs = s.shaft_radius_mm;
    const double z0 = std::sqrt(std::max(0.0, r * r - rs * rs));  // where the shaft leaves the tip
    around_ = std::clamp(int(std::ceil(2.0 * kPi * rs / h)), 6, kMaxAround);
    const int budget = kMaxShaftPoints / around_ - 4;  // each band may hold a ring more as the tool slides; and the end
    const double top = std::max(z0, s.shaft_length_mm);
    if (rs >= 0.75 * r) {
      // A tube as wide as its tip (the aspirator): nothing but its rings keeps a bone
      // window's rim off its side near the tip, where a tool deep in the window meets the
      // rim. Rings a voxel apart over its first 10 mm (a wider pitch let a rim's lip slip
      // in between), twice that to 30 mm, and what the points left allow up to the
      // handle; on a scan too fine for the points, the first bands' pitch grows to fit.
      const double b1 = std::min(top, z0 + 10.0), b2 = std::min(top, z0 + 30.0);
      const double pitch = std::max(h, ((b1 - z0) + 0.5 * (b2 - b1)) / std::max(1, budget - 3));
      bands_[0] = {z0, b1, pitch};
      bands_[1] = {b1, b2, 2.0 * pitch};
      const int used = int(std::ceil((b1 - z0) / pitch)) + int(std::ceil((b2 - b1) / (2.0 * pitch)));
      bands_[2] = {b2, top, std::max(2.0 * pitch, (top - b2) / std::max(1, budget - used))};
    } else {
      // A shaft much thinner than its tip (the drill's burr, the bipolar's tips) runs in
      // the channel the tip has cleared: its rings evenly along it, as the points allow.
      bands_[0] = {z0, top, std::max(h, (top - z0) / std::max(1, budget - 1))};
      bands_[1] = bands_[2] = Band{top, top, 1.0};
    }
    shaft_top_ = top;
    shaft_n_ = around_;  // the end's ring
    for (const Band& b : bands_)
      if (b.to > b.from) shaft_n_ += around_ * (int(std::floor((b.to - b.from) / b.pitch)) + 1);
  }
  placeShaft(axis_);
}

void ShapeContact::placeShaft(glm::dvec3 axis) noexcept {
  axis_ = axis;
  glm::dvec3 u, v;
  basis(axis, u, v);
  for (int j = 0; j < around_; ++j)
    for (int odd = 0; odd < 2; ++odd) {
      const double a = 2.0 * kPi * (j + 0.5 * odd) / around_;
      radial_[size_t(odd)][size_t(j)] = std::cos(a) * u + std::sin(a) * v;
    }
}

double ShapeContact::solidVoxel(int x, int y, int z, bool rigid_only, uint8_t* label) const noexcept {
  const int e = llo_.treeEdge();
  if (unsigned(x) >= unsigned(e) || unsigned(y) >= unsigned(e) || unsigned(z) >= unsigned(e)) return 0.0;
  const uint64_t key = ((uint64_t(z) * uint64_t(e) + uint64_t(y)) * uint64_t(e) + uint64_t(x)) << 1 | (rigid_only ? 1u : 0u);
  CachedVoxel& c = cache_[size_t((key * 0x9e3779b97f4a7c15ull) >> 52) & (kCacheSlots - 1)];
  if (c.generation != generation_ || c.key != key) {
    c.key = key;
    c.generation = generation_;
    c.label = 0;
    c.occupancy = float(lookVoxel(x, y, z, rigid_only, &c.label));
  }
  *label = c.label;
  return c.occupancy;
}

double ShapeContact::lookVoxel(int x, int y, int z, bool rigid_only, uint8_t* label) const noexcept {
  const int e = llo_.treeEdge();
  if (unsigned(x) >= unsigned(e) || unsigned(y) >= unsigned(e) || unsigned(z) >= unsigned(e)) return 0.0;
  const int s = llo_.meta().brick_log2;
  const double loaded = field_.at(x, y, z, rigid_only);
  const auto air = [&] { return loaded < ContactField::kSolidFloor - 0.01 ? loaded : 0.0; };  // air shapes the surface; a voxel taken away is gone
  const uint32_t leaf = llo_.leafAtCell(x >> s, y >> s, z >> s);
  if (leaf == kNoNode) return air();
  const LloNode& n = llo_.node(leaf);
  uint8_t l, v;
  size_t i = 0;
  if (n.kind == NodeKind::kMean) {
    l = n.label;
    v = n.mean;
  } else {
    const int m = llo_.brickEdge() - 1;
    i = ((size_t(z & m) << s) + size_t(y & m)) << s | size_t(x & m);
    l = llo_.brickLabels(n.brick)[i];
    v = llo_.brickSamples(n.brick)[i];
  }
  const TissueProps& t = tissues_[l];
  if (!t.solid() || v == 0 || (rigid_only && !t.rigid)) return air();
  *label = l;
  return loaded * (material_ && n.kind == NodeKind::kBrick ? material_->left(n.brick, uint32_t(i)) : 1.0);
}

double ShapeContact::occupancy(glm::dvec3 p, bool rigid_only, uint8_t* label, Mix* mix) const noexcept {
  const glm::dvec3 v = p * inv_spacing_ - 0.5;  // voxel centres at i + 0.5
  const glm::dvec3 fl = glm::floor(v);
  const glm::dvec3 f = v - fl;
  const int x = int(fl.x), y = int(fl.y), z = int(fl.z);
  double phi = 0.0, best = -1.0;
  for (int k = 0; k < 8; ++k) {
    const int dx = k & 1, dy = (k >> 1) & 1, dz = k >> 2;
    uint8_t l = 0;
    const double c = solidVoxel(x + dx, y + dy, z + dz, rigid_only, &l);
    if (c <= 0.0) continue;
    const double wx = dx ? f.x : 1 - f.x, wy = dy ? f.y : 1 - f.y, wz = dz ? f.z : 1 - f.z;
    const double w = wx * wy * wz;
    phi += w * c;
    if (mix) mix->gradient += c * glm::dvec3((dx ? 1 : -1) * wy * wz, (dy ? 1 : -1) * wx * wz, (dz ? 1 : -1) * wx * wy) * inv_spacing_;
    if (l == 0) continue;  // air about the surface: no properties
    if (label && w > best) {
      best = w;
      *label = l;
    }
    if (mix) {
      const TissueProps& t = tissues_[l];
      mix->weight += w * c;
      mix->stiffness += w * c * t.stiffness_n_per_mm;
      mix->damping += w * c * t.damping_n_s_per_mm;
      mix->friction += w * c * t.friction;
    }
  }
  return phi;
}

bool ShapeContact::overlaps(glm::dvec3 c, Hit* hit, double inflate, glm::dvec3 lead, bool soft) const noexcept {
  const bool weigh = glm::dot(lead, lead) > 0.0;
  const double r = std::max(shape_.tip_radius_mm, 1e-3);
  bool any = false;
  // One shell point at p whose outward direction is dir (unit): the tip's touch every
  // solid tissue, the shaft's only rigid ones. True when it overlaps tissue.
  const auto touch = [&](glm::dvec3 p, glm::dvec3 dir, bool shaft, bool rigid_only) {
    // (dir: the point's outward direction on the shape, into the tissue it touches)
    if (!hit) return occupancy(p, rigid_only) >= 0.5;
    uint8_t l = 0;
    Mix mix;
    const double phi = occupancy(p, rigid_only, &l, &mix);
    if (shaft) {
      // A shaft point pushes along the surface's own normal (the occupancy's gradient),
      // square to the axis: whatever a cylinder's side touches, their common normal is
      // square to it (a gradient's part along the axis is the voxels' steps, and would
      // hold a shaft drawn out along its own axis).
      const glm::dvec3 g = mix.gradient - glm::dot(mix.gradient, axis_) * axis_;
      if (glm::length(g) > 1e-9) dir = glm::normalize(g);
    }
    const double w = weigh ? std::max(0.0, glm::dot(dir, lead)) : 1.0;
    if (mix.weight <= 0.0 || w <= 0.0) return false;  // no solid voxel about it: not touching
    // The push a touching point takes is along its own inward normal (VOXEL-MAN's point
    // shell): their sum is the constraint's normal, whichever sides the tissue is on.
    if (shaft) {
      hit->shaft.add(dir, phi, mix, w);
      hit->shaft_phi += phi * w;
      hit->lever += phi * w * glm::dot(p - c, axis_);
      hit->shaft.label = l;
    } else {
      if (!hit->tip.touched || phi >= 0.5) hit->tip.label = l;
      hit->tip.add(dir, phi, mix, w);
    }
    any = any || phi >= 0.5;
    return false;
  };
  const double grow = 1.0 + inflate / r;
  // The tip's points inside the shaft (on the handle's side, within its radius) are not
  // on the shape's surface: a tube as wide as its tip is its rings there, not a ball.
  const double rs2 = around_ > 0 ? shape_.shaft_radius_mm * shape_.shaft_radius_mm : -1.0;
  for (int i = 0; i < tip_n_; ++i) {
    const glm::dvec3 o = tip_[size_t(i)];
    const double up = glm::dot(o, axis_);
    if (up > 0.0 && glm::dot(o, o) - up * up < rs2) continue;
    if (touch(c + o * grow, o / r, false, !soft)) return true;
  }
  // The shaft's rings sit at fixed places along its line in the scene, not on the tool:
  // a cylinder slid along its own axis sweeps only itself, so sliding it never changes
  // what its side touches (rings carried with the tool met the voxels' steps along a
  // wall parallel to it, and caught on them). Each band's rings are the points of a
  // lattice along the line, at the band's pitch.
  if (around_ > 0) {
    const double s0 = glm::dot(c, axis_), rs = shape_.shaft_radius_mm + inflate;
    for (const Band& b : bands_) {
      if (!(b.to > b.from)) continue;
      const double k0 = std::ceil((s0 + b.from) / b.pitch);
      for (int k = 0;; ++k) {
        const double z = (k0 + k) * b.pitch - s0;  // up the shaft from the tip's centre
        if (z >= b.to) break;
        const auto& dirs = radial_[size_t(int64_t(k0 + k) & 1)];
        for (int j = 0; j < around_; ++j)
          if (touch(c + z * axis_ + rs * dirs[size_t(j)], dirs[size_t(j)], true, true)) return true;
      }
    }
    // And its end, where the shaft stops (what a turn brings into the wall first).
    for (int j = 0; j < around_; ++j)
      if (touch(c + shaft_top_ * axis_ + rs * radial_[0][size_t(j)], radial_[0][size_t(j)], true, true)) return true;
  }
  return any;
}

bool ShapeContact::crease(const Hit& h) noexcept {
  // Two surfaces of their own: the tip on one and the shaft on another, both pressed
  // (neither a graze within the other's contact), meeting in a concave corner. Surfaces
  // that face each other (a tool wedged between them) are taken as one plane: split
  // between near-opposite normals, a stretch would be amplified many times.
  if (!h.tip.pushes() || !h.shaft.pushes()) return false;
  const double w = h.weight();
  if (h.tip.weight < 0.1 * w || h.shaft.weight < 0.1 * w) return false;
  const double c = glm::dot(h.tip.normal(), h.shaft.normal());
  return c < 0.95 && c > -0.3;
}

bool ShapeContact::clear(glm::dvec3 c) const noexcept { return !overlaps(c, nullptr, 0.0, glm::dvec3(0.0), !pierced_); }


void ShapeContact::reset(glm::dvec3 position, glm::dvec3 axis) noexcept {
  ++generation_;
  if (axis != axis_) placeShaft(axis);
  proxy_ = position;
  pierced_ = false;
  embedded_ = false;
  if (!clear(position)) {
    // Just inside a surface (within a voxel: a session taken over where the last one's
    // tool rested, on a surface its contact field placed a hair differently): the
    // surface is found along the overlap's outward normal, and the force ramps in
    // from there (the loop's ramp).
    Hit h;
    (void)overlaps(position, &h, 0.0);
    if (glm::length(h.push()) > 1e-12 && h.weight() > 0.0) {
      const glm::dvec3 n = -glm::normalize(h.push());
      for (int k = 1; k <= 4; ++k) {
        const glm::dvec3 out = position + n * (step_mm_ * k);
        if (!clear(out)) continue;
        glm::dvec3 lo = out, hi = position + n * (step_mm_ * (k - 1));  // lo clear, hi inside
        for (int b = 0; b < kBisections; ++b) {
          const glm::dvec3 mid = 0.5 * (lo + hi);
          (clear(mid) ? lo : hi) = mid;
        }
        proxy_ = lo;
        return;
      }
    }
  }
  // Inside soft tissue alone, the tool is as if it had pierced it (no force until it is
  // out, but its tip touches what it is in, and bone still stops it); inside bone, it is
  // embedded: it follows the device with no force until the whole shape is clear.
  pierced_ = false;
  const bool in_any = !clear(position);
  pierced_ = true;
  const bool in_rigid = !clear(position);  // while pierced, only bone is tested
  embedded_ = in_rigid;
  pierced_ = in_any && !in_rigid;
}

ContactResult ShapeContact::update(glm::dvec3 device, glm::dvec3 velocity, glm::dvec3 axis) noexcept {
  ContactResult r;
  // The tissue may have changed since the last update (wear, a reset): look again.
  if (++generation_ == 0) {
    cache_.fill(CachedVoxel{});
    generation_ = 1;
  }
  if (!std::isfinite(device.x + device.y + device.z)) {
    r.proxy_mm = proxy_;
    r.proxy_axis = axis_;
    return r;
  }
  const bool axis_ok = std::isfinite(axis.x + axis.y + axis.z) && glm::length(axis) > 0.5;
  const glm::dvec3 device_axis = axis_ok ? glm::normalize(axis) : axis_;
  int tests = 0;
  if (device_axis != axis_) {
    if (embedded_) {
      placeShaft(device_axis);
    } else {
      // The shaft's god-object turns towards the device's axis as far as bone lets it
      // (bisecting the turn), so a shaft turned into the wall of the bone window is held
      // at the wall and pushes back, rather than passing into it.
      const glm::dvec3 from = axis_;
      placeShaft(device_axis);
      ++tests;
      if (!clear(proxy_)) {
        double lo = 0.0, hi = 1.0;
        for (int b = 0; b < kTurnBisections; ++b) {
          const double mid = 0.5 * (lo + hi);
          placeShaft(glm::normalize(from + mid * (device_axis - from)));
          ++tests;
          (clear(proxy_) ? lo : hi) = mid;
        }
        placeShaft(lo > 0.0 ? glm::normalize(from + lo * (device_axis - from)) : from);
      }
    }
  }
  if (embedded_) {
    proxy_ = device;
    embedded_ = !clear(device);
    r.proxy_mm = proxy_;
    r.proxy_axis = axis_;
    r.embedded = embedded_;
    return r;
  }
  glm::dvec3 target = device;
  glm::dvec3 planes[2];
  int np = 0;
  double mu = 0.0;
  bool climbed_once = false;
  for (int iter = 0; iter < 3 && tests < kMaxShapeTests; ++iter) {
    const glm::dvec3 m = target - proxy_;
    const double d = glm::length(m);
    if (d < 1e-9) break;
    const glm::dvec3 before = proxy_;
    // Walk towards the target a quarter voxel at a time; bisect the step that meets tissue.
    bool blocked = false;
    const int steps = int(std::ceil(d / step_mm_));
    glm::dvec3 last = proxy_;
    for (int s = 1; s <= steps && tests < kMaxShapeTests; ++s) {
      const glm::dvec3 cand = proxy_ + m * (std::min(1.0, s * step_mm_ / d));
      ++tests;
      if (clear(cand)) {
        last = cand;
        continue;
      }
      glm::dvec3 lo = last, hi = cand;
      for (int b = 0; b < kBisections; ++b) {
        const glm::dvec3 mid = 0.5 * (lo + hi);
        ++tests;
        (clear(mid) ? lo : hi) = mid;
      }
      last = lo;
      blocked = true;
      break;
    }
    proxy_ = last;
    if (!blocked) break;
    // The contact plane here, and the rest of the motion projected onto it.
    Hit hit;
    ++tests;
    (void)overlaps(proxy_, &hit, step_mm_ * 2.0, glm::dvec3(0.0), !pierced_);
    if (glm::length(hit.push()) < 1e-12 || hit.weight() <= 0.0) break;
    const auto addPlane = [&](glm::dvec3 n) {
      if (np == 0 || glm::dot(n, planes[0]) < 0.999) planes[np < 2 ? np++ : 1] = n;
    };
    // The tip and the shaft stopped on surfaces of their own (the tip on the floor, the
    // shaft on the wall of the bone window): each is a plane, and the motion slides along
    // the crease they make, not along one plane between them.
    const bool facing_t = hit.tip.pushes() && glm::dot(hit.tip.normal(), m) < 0.0;
    const bool facing_s = hit.shaft.pushes() && glm::dot(hit.shaft.normal(), m) < 0.0;
    if (facing_t && facing_s && crease(hit)) {
      addPlane(hit.tip.normal());
      addPlane(hit.shaft.normal());
    } else {
      glm::dvec3 n = -glm::normalize(hit.push());
      if (glm::dot(n, m) >= 0.0) {
        // Tissue on both sides (a tip under an overhang, on a floor): the plane of what
        // stopped this step, from the points that face it, so that the tool slides out.
        Hit ahead;
        ++tests;
        (void)overlaps(proxy_, &ahead, step_mm_ * 2.0, m / d, !pierced_);
        if (glm::length(ahead.push()) < 1e-12 || ahead.weight() <= 0.0) break;
        n = -glm::normalize(ahead.push());
        hit = ahead;
      }
      addPlane(n);
    }
    if (iter > 0 && glm::length(proxy_ - before) < step_mm_ / 64.0) {
      // The slide along the plane met tissue at once. A voxel's step on the surface
      // slid along (a hair high: the trilinear surface's ripple) is climbed: the shape
      // lifted off the plane by at most an eighth of a voxel passes over it, and the
      // walk back to the device presses it onto the surface beyond.
      const glm::dvec3 along = m - glm::dot(m, planes[0]) * planes[0];
      const double slide_mm = glm::length(along);
      // Once a tick, only for a slide worth one, and within the tick's tests.
      if (!climbed_once && slide_mm >= step_mm_ / 16.0 && tests + 3 <= kMaxShapeTests) {
        climbed_once = true;
        const glm::dvec3 ahead_dir = along / slide_mm;
        bool climbed = false;
        for (const double lift : {step_mm_ / 8.0, step_mm_ / 4.0, step_mm_ / 2.0}) {
          const glm::dvec3 over = proxy_ + planes[0] * lift + ahead_dir * std::min(slide_mm, step_mm_ / 4.0);
          ++tests;
          if (clear(over)) {
            proxy_ = over;
            climbed = true;
            break;
          }
        }
        if (climbed) continue;
      }
      // Otherwise (a shaft under a bone ledge, whose plane the shell's sum estimated off
      // the true one) what stopped the slide is a second plane, and the motion goes on
      // along the crease.
      Hit ahead;
      ++tests;
      (void)overlaps(proxy_, &ahead, step_mm_ * 2.0, m / d, !pierced_);
      if (glm::length(ahead.push()) > 1e-12 && ahead.weight() > 0.0) addPlane(-glm::normalize(ahead.push()));
    }
    mu = hit.friction();
    glm::dvec3 rest = device - proxy_;
    if (np == 1) {
      const double into = glm::dot(rest, planes[0]);
      if (into >= 0.0) {
        target = device;  // leaving the surface
        continue;
      }
      const glm::dvec3 t = rest - into * planes[0];
      const double tl = glm::length(t);
      // Coulomb: the proxy stays inside the friction cone about the device.
      const double slide = std::max(0.0, tl - mu * (-into));
      rest = tl > 1e-12 ? t * (slide / tl) : glm::dvec3(0.0);
    } else {
      // The newest plane alone where that also leaves the first one (sliding past an
      // edge); the crease between the two only where the motion goes into both.
      glm::dvec3 along = rest;
      const double into = glm::dot(along, planes[1]);
      if (into < 0.0) along -= into * planes[1];
      if (glm::dot(along, planes[0]) >= 0.0) {
        rest = along;
      } else {
        const glm::dvec3 e = glm::cross(planes[0], planes[1]);
        const double el = glm::length(e);
        rest = el > 1e-9 ? e * (glm::dot(rest, e) / (el * el)) : glm::dvec3(0.0);
      }
    }
    // Slid along the plane a hair off it (1/64 voxel): a plane estimated a little steeper
    // than the surface would otherwise tip the slide into it and hold the tool.
    // Not along a crease: there the walk back to the device could not undo the lift,
    // which would ratchet the tool off the floor a little each tick.
    if (glm::length(rest) < 1e-9) break;  // held by friction (or in a corner)
    target = proxy_ + rest + (np == 1 ? planes[0] * (step_mm_ / 16.0) : glm::dvec3(0.0));
  }
  r.proxy_mm = proxy_;
  r.proxy_axis = axis_;
  if (pierced_) {
    // Still in the soft tissue that gave way? What the tip is in counts as touched.
    Hit in;
    ++tests;
    if (overlaps(proxy_, &in, 0.0)) {
      r.pierced = true;
      r.tip_contact = in.tip.touched;
      r.label = in.tip.label;
    } else {
      pierced_ = false;
    }
  }
  const glm::dvec3 stretch = proxy_ - device;
  const bool turned = glm::length(axis_ - device_axis) > 1e-9;
  if (glm::length(stretch) < 1e-9 && !turned) return r;
  Hit hit;
  (void)overlaps(proxy_, &hit, step_mm_ * 2.0, glm::dvec3(0.0), !pierced_);
  if (!hit.tip.pushes() && !hit.shaft.pushes()) return r;  // lagging in free space (or in soft tissue that gave way): no force
  if (glm::length(stretch) >= 1e-9 && glm::dot(-glm::normalize(hit.push()), stretch) <= 0.0) {
    // Tissue on every side (a burr jammed in the hole it is cutting): the normals of what
    // stands in the device's way, from the points that face it.
    Hit ahead;
    (void)overlaps(proxy_, &ahead, step_mm_ * 2.0, -stretch / glm::length(stretch), !pierced_);
    if (ahead.tip.pushes() || ahead.shaft.pushes()) {
      ahead.shaft_phi = hit.shaft_phi;
      ahead.lever = hit.lever;
      hit = ahead;
    }
  }
  r.in_contact = true;
  r.tip_contact = r.tip_contact || hit.tip.touched;
  r.shaft_contact = hit.shaft.touched;
  if (!r.pierced) r.label = hit.tip.touched ? hit.tip.label : hit.shaft.label;
  // Each part is a spring of its own tissue's stiffness along its own normal, so that a
  // tip in soft tissue is not stiffened by the shaft on bone (nor the other way round):
  // the stretch's normal part is split between the two normals (solving in their span);
  // what is left is the friction's tangential part, at the stiffness of both.
  const double kmax = p_.max_stiffness_n_per_mm;
  const bool tip = hit.tip.pushes(), shaft = hit.shaft.pushes();
  const glm::dvec3 nt = tip ? hit.tip.normal() : glm::dvec3(0.0), ns = shaft ? hit.shaft.normal() : glm::dvec3(0.0);
  const double kt = tip ? std::min(hit.tip.stiffness / hit.tip.weight, kmax) : 0.0;
  const double ks = shaft ? std::min(hit.shaft.stiffness / hit.shaft.weight, kmax) : 0.0;
  const double k_all = std::min((hit.tip.stiffness + hit.shaft.stiffness) / hit.weight(), kmax);
  double at = 0.0, as = 0.0;  // the stretch along each normal
  const double c = glm::dot(nt, ns), det = 1.0 - c * c;
  const bool split = tip && shaft && crease(hit);
  if (split) {
    const double st = glm::dot(stretch, nt), ss = glm::dot(stretch, ns);
    at = (st - c * ss) / det;
    as = (ss - c * st) / det;
  } else if (tip) {  // with the shaft on one plane with it: the two as one, at the blend
    at = glm::dot(stretch, nt);
  } else {
    as = glm::dot(stretch, ns);
  }
  const glm::dvec3 tangential = stretch - at * nt - as * ns;
  at = std::max(0.0, at);
  as = std::max(0.0, as);
  const double kt_eff = (tip && shaft && !split) ? k_all : kt;
  const glm::dvec3 n = tip ? nt : ns;
  const double bt = tip ? hit.tip.damping / hit.tip.weight : 0.0, bs = shaft ? hit.shaft.damping / hit.shaft.weight : 0.0;
  // Damping along each normal, never turning a part's push into the tissue.
  const double ft = tip ? std::max(0.0, kt_eff * at - bt * glm::dot(velocity, nt)) : 0.0;
  const double fs = shaft ? std::max(0.0, ks * as - bs * glm::dot(velocity, ns)) : 0.0;
  // Friction's spring: each part's stiffness by its share of the normal force (the part
  // that presses is the part that rubs).
  const double k_rub = ft + fs > 0.0 ? (ft * kt_eff + fs * ks) / (ft + fs) : k_all;
  glm::dvec3 f = ft * nt + fs * ns + k_rub * tangential;
  // What the tip's tissue bears, friction's share with it: what it must hold or yield to.
  const glm::dvec3 f_tip = ft * nt + (ft + fs > 0.0 ? ft / (ft + fs) : 1.0) * k_rub * tangential;
  if (shaft && hit.shaft_phi > 0.0) {
    // The shaft held off its turn: the spring at the shaft's contact, a lever L up the
    // shaft, stretched by L (proxy axis - device axis); a 3-DoF device renders it at the
    // handle as that force.
    const glm::dvec3 turn = (hit.lever / hit.shaft_phi) * (axis_ - device_axis);
    f += ks * turn;
    r.turn_mm = glm::length(turn);
  }
  const double f_out = glm::dot(f, n);
  if (f_out < 0.0) f -= f_out * n;  // never into the tissue it comes from
  if (!std::isfinite(f.x + f.y + f.z)) return r;
  // The tip's own push: the drill's pressure.
  const double fn = tip ? ft : glm::dot(f, n);
  const TissueProps& touched = tissues_[hit.tip.label];
  if (tip && !pierced_ && !touched.rigid && touched.yield_n > 0.0 && glm::length(f_tip) > touched.yield_n) {
    // Soft tissue loaded harder than it holds (pressed, or pulled against from under
    // an overhang) gives way: from the next tick the tip passes into it, and the loop
    // eases the force off at its give-way rate.
    pierced_ = true;
    r.gave_way = true;
  }
  r.force_n = f;
  r.normal = n;
  r.normal_force_n = std::max(0.0, fn);
  r.penetration_mm = glm::dot(stretch, n);
  return r;
}

}  // namespace microsim
