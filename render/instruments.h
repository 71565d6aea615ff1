#pragma once
// Surgical instruments as simple opaque meshes (the paper's "simple geometrical
// objects"): a ball-tipped probe, a sucker, a scalpel, forceps, a needle. Built at
// setup (allocates); the
// CPU intersection is for the reference renderer. Units: mm; each mesh's tip is at
// its local origin and its shaft runs along local +z.
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace microsim {

struct Mesh {
  std::vector<glm::vec3> positions;  // triangle list
  std::vector<glm::vec3> normals;    // one per vertex, equal over each triangle (flat)
};

enum class InstrumentKind { kProbe, kSucker, kScalpel, kForceps, kNeedle };
// Throws InputError for an unknown name ("probe", "sucker", "scalpel", "forceps", "needle").
InstrumentKind instrumentKindFromName(const std::string& name);
const char* instrumentKindName(InstrumentKind kind) noexcept;

// An instrument's size [mm]. The tip radius is the cutting radius (a probe's ball, a
// sucker's outer radius); a shaft radius of 0 means the kind's own proportion of the
// tip radius.
struct InstrumentSize {
  double tip_radius_mm = 2.0;
  double shaft_radius_mm = 0.0;
  double shaft_length_mm = 60.0;
};
Mesh makeInstrumentMesh(InstrumentKind kind, const InstrumentSize& size);
inline Mesh makeInstrumentMesh(InstrumentKind kind, double tip_radius_mm) {
  InstrumentSize s;
  s.tip_radius_mm = tip_radius_mm;
  return makeInstrumentMesh(kind, s);
}

struct Instrument {
  const Mesh* mesh = nullptr;
  glm::dmat4 model{1.0};  // local -> world [mm]
  glm::vec3 color{0.75f, 0.78f, 0.82f};
};

// A tool pose as a model matrix: tip at position_mm, shaft along `axis` (unit).
glm::dmat4 instrumentPose(glm::dvec3 position_mm, glm::dvec3 axis);

// Nearest hit of a ray with any instrument; returns false when none. n is the
// world-space face normal.
bool intersectInstruments(const std::vector<Instrument>& inst, glm::dvec3 origin, glm::dvec3 dir, double t_min,
                          double& t_hit, glm::vec3& color, glm::dvec3& n);

// Headlight shading shared by the GL and CPU renderers.
inline glm::vec3 shadeInstrument(glm::vec3 color, glm::vec3 normal, glm::vec3 view_dir) {
  const float d = glm::abs(glm::dot(glm::normalize(normal), glm::normalize(view_dir)));
  return color * (0.25f + 0.75f * d);
}

}  // namespace microsim
