#include "render/instruments.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/constants.hpp>

#include "scene/error.h"

namespace microsim {
namespace {

void tri(Mesh& m, glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
  m.positions.insert(m.positions.end(), {a, b, c});
  m.normals.insert(m.normals.end(), {n, n, n});
}

// A closed surface of revolution about +z: profile (radius, z) pairs from bottom to top.
void lathe(Mesh& m, const std::vector<glm::vec2>& profile, int segments, glm::vec2 scale = {1, 1}) {
  for (size_t i = 0; i + 1 < profile.size(); ++i)
    for (int s = 0; s < segments; ++s) {
      const float a0 = glm::two_pi<float>() * float(s) / float(segments);
      const float a1 = glm::two_pi<float>() * float(s + 1) / float(segments);
      auto p = [&](size_t k, float a) {
        return glm::vec3(profile[k].x * std::cos(a) * scale.x, profile[k].x * std::sin(a) * scale.y, profile[k].y);
      };
      const glm::vec3 p00 = p(i, a0), p01 = p(i, a1), p10 = p(i + 1, a0), p11 = p(i + 1, a1);
      if (profile[i].x > 0) tri(m, p00, p01, p11);
      if (profile[i + 1].x > 0) tri(m, p00, p11, p10);
    }
}

}  // namespace

InstrumentKind instrumentKindFromName(const std::string& name) {
  if (name == "probe") return InstrumentKind::kProbe;
  if (name == "sucker") return InstrumentKind::kSucker;
  if (name == "scalpel") return InstrumentKind::kScalpel;
  if (name == "forceps") return InstrumentKind::kForceps;
  if (name == "needle") return InstrumentKind::kNeedle;
  throw InputError("instrument", "unknown instrument '" + name + "' (probe, sucker, scalpel, forceps, needle)");
}

const char* instrumentKindName(InstrumentKind kind) noexcept {
  switch (kind) {
    case InstrumentKind::kProbe: return "probe";
    case InstrumentKind::kSucker: return "sucker";
    case InstrumentKind::kScalpel: return "scalpel";
    case InstrumentKind::kForceps: return "forceps";
    case InstrumentKind::kNeedle: return "needle";
  }
  return "?";
}

Mesh makeInstrumentMesh(InstrumentKind kind, const InstrumentSize& size) {
  Mesh m;
  const float r = float(size.tip_radius_mm);
  const float len = float(size.shaft_length_mm);
  // The shaft's radius: the size's, or the kind's own proportion of the tip.
  auto shaft = [&](float proportion) { return size.shaft_radius_mm > 0.0 ? float(size.shaft_radius_mm) : proportion * r; };
  switch (kind) {
    case InstrumentKind::kProbe: {
      // A ball tip of radius r on a shaft (r/2 by default).
      std::vector<glm::vec2> prof;
      const int rings = 8;
      for (int i = 0; i <= rings; ++i) {
        const float a = glm::pi<float>() * (float(i) / rings - 0.5f);
        prof.push_back({r * std::cos(a), r * std::sin(a)});
      }
      prof.push_back({std::min(shaft(0.5f), r), r});
      prof.push_back({std::min(shaft(0.5f), r), len});
      prof.push_back({0.0f, len});
      lathe(m, prof, 16);
      break;
    }
    case InstrumentKind::kSucker: {
      // A suction tube: an open mouth of outer radius r (its wall a third of r thick,
      // the bore visible 3r deep), meeting the shaft's radius between 4r and 6r up.
      const float bore = 0.66f * r;
      lathe(m, {{bore, 3.0f * r}, {bore, 0.0f}, {r, 0.0f}, {r, 4.0f * r}, {shaft(1.0f), 6.0f * r},
                {shaft(1.0f), len}, {0.0f, len}},
            16);
      break;
    }
    case InstrumentKind::kNeedle:
      lathe(m, {{0.0f, 0.0f}, {shaft(0.3f), 4.0f * r}, {shaft(0.3f), len}, {0.0f, len}}, 10);
      break;
    case InstrumentKind::kScalpel:
      // A flattened cone blade on a handle.
      lathe(m, {{0.0f, 0.0f}, {2.0f * r, 6.0f * r}, {shaft(0.6f), 8.0f * r}, {shaft(0.6f), len}, {0.0f, len}}, 12,
            {1.0f, 0.25f});
      break;
    case InstrumentKind::kForceps: {
      // Two slender jaws, slightly apart.
      Mesh jaw;
      lathe(jaw, {{0.0f, 0.0f}, {shaft(0.4f), 2.0f * r}, {shaft(0.4f), len}, {0.0f, len}}, 8);
      for (float side : {-1.0f, 1.0f})
        for (size_t i = 0; i < jaw.positions.size(); ++i) {
          glm::vec3 p = jaw.positions[i];
          p.x += side * (0.6f * r + p.z * 0.02f);
          m.positions.push_back(p);
          m.normals.push_back(jaw.normals[i]);
        }
      break;
    }
  }
  return m;
}

glm::dmat4 instrumentPose(glm::dvec3 position_mm, glm::dvec3 axis) {
  const glm::dvec3 z = glm::normalize(axis);
  const glm::dvec3 helper = std::abs(z.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const glm::dvec3 x = glm::normalize(glm::cross(helper, z));
  const glm::dvec3 y = glm::cross(z, x);
  return glm::dmat4(glm::dvec4(x, 0), glm::dvec4(y, 0), glm::dvec4(z, 0), glm::dvec4(position_mm, 1));
}

bool intersectInstruments(const std::vector<Instrument>& inst, glm::dvec3 o, glm::dvec3 d, double t_min, double& t_hit,
                          glm::vec3& color, glm::dvec3& n_out) {
  bool hit = false;
  t_hit = 1e30;
  for (const Instrument& in : inst) {
    if (!in.mesh) continue;
    const std::vector<glm::vec3>& p = in.mesh->positions;
    for (size_t i = 0; i + 2 < p.size(); i += 3) {
      const glm::dvec3 a = glm::dvec3(in.model * glm::dvec4(glm::dvec3(p[i]), 1.0));
      const glm::dvec3 b = glm::dvec3(in.model * glm::dvec4(glm::dvec3(p[i + 1]), 1.0));
      const glm::dvec3 c = glm::dvec3(in.model * glm::dvec4(glm::dvec3(p[i + 2]), 1.0));
      // Möller-Trumbore.
      const glm::dvec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
      const double det = glm::dot(e1, pv);
      if (std::abs(det) < 1e-12) continue;
      const double inv = 1.0 / det;
      const glm::dvec3 tv = o - a;
      const double u = glm::dot(tv, pv) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const glm::dvec3 qv = glm::cross(tv, e1);
      const double v = glm::dot(d, qv) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      const double t = glm::dot(e2, qv) * inv;
      if (t > t_min && t < t_hit) {
        t_hit = t;
        hit = true;
        color = in.color;
        n_out = glm::normalize(glm::cross(e1, e2));
      }
    }
  }
  return hit;
}

}  // namespace microsim
