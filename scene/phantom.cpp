#include "scene/phantom.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "scene/error.h"

namespace microsim {

uint32_t voxelHash(uint32_t x, uint32_t y, uint32_t z, uint32_t seed) noexcept {
  uint32_t h = seed ^ 0x9e3779b9u;
  for (uint32_t v : {x, y, z}) {
    h ^= v + 0x7f4a7c15u + (h << 6) + (h >> 2);
    h *= 0x85ebca6bu;
    h ^= h >> 13;
  }
  h *= 0xc2b2ae35u;
  return h ^ (h >> 16);
}

namespace {

double distToSegment(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b) {
  const glm::dvec3 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

// Vessel centrelines in normalised head coordinates [-1, 1]^3.
struct Segment {
  glm::dvec3 a, b;
  double r;
};
const Segment kVessels[] = {
    {{-0.05, -0.55, -0.35}, {0.05, 0.0, -0.30}, 0.035},   // basilar-like trunk
    {{0.05, 0.0, -0.30}, {0.45, 0.10, 0.05}, 0.028},      // right middle cerebral
    {{0.05, 0.0, -0.30}, {-0.45, 0.10, 0.05}, 0.028},     // left middle cerebral
    {{0.45, 0.10, 0.05}, {0.55, 0.25, 0.35}, 0.020},      // right branch towards the tumour
    {{-0.45, 0.10, 0.05}, {-0.50, -0.20, 0.40}, 0.020},
    {{0.05, 0.0, -0.30}, {0.0, 0.55, 0.10}, 0.024},       // anterior
};
const glm::dvec3 kTumourCentre{0.36, 0.18, 0.42};
constexpr double kTumourRadius = 0.13;
const glm::dvec3 kHeadRadii{0.80, 0.94, 0.88};

}  // namespace

Volume makeCraniotomyPhantom(int size) {
  if (size < 8 || size > 1024 || (size & (size - 1)) != 0)
    throw InputError("phantom:" + std::to_string(size), "size must be a power of two in 8..1024");
  Volume v;
  v.source = "phantom:" + std::to_string(size);
  v.dims = glm::ivec3(size);
  v.spacing_mm = glm::dvec3(200.0 / size);
  v.voxel_to_world = glm::dmat4(1.0);
  for (int a = 0; a < 3; ++a) {
    v.voxel_to_world[a][a] = v.spacing_mm[a];
    v.voxel_to_world[3][a] = -100.0;
  }
  const size_t n = v.voxelCount();
  v.samples.assign(n, 0);
  v.labels.assign(n, kLabelNone);
  const double inv = 2.0 / size;
  for (int z = 0; z < size; ++z)
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const glm::dvec3 u = glm::dvec3(x + 0.5, y + 0.5, z + 0.5) * inv - 1.0;
        const double r = glm::length(u / kHeadRadii);
        const uint32_t h = voxelHash(uint32_t(x), uint32_t(y), uint32_t(z), 1);
        const double noise = (double(h & 0xff) / 255.0 - 0.5) * 6.0;  // +-3 grey levels
        uint8_t label = kLabelNone;
        double value = 0.0;
        if (r < 1.0) {
          if (r >= 0.94) { label = kLabelSkin; value = 165; }
          else if (r >= 0.86) {
            label = kLabelSkull;
            value = (r > 0.88 && r < 0.92) ? 115 : 45;  // marrow between two cortical plates
          } else if (r >= 0.82) { label = kLabelCsf; value = 28; }
          else {
            label = kLabelBrain;
            // Grey matter near the surface, white matter deeper, folded by a smooth pattern.
            const double fold = 0.04 * std::sin(u.x * 19.0) * std::sin(u.y * 17.0) * std::sin(u.z * 13.0);
            value = r + fold > 0.70 ? 105 : 150;
            for (const Segment& s : kVessels)
              if (distToSegment(u, s.a, s.b) < s.r) { label = kLabelVessel; value = 235; }
            if (glm::length(u - kTumourCentre) < kTumourRadius) { label = kLabelTumour; value = 205; }
          }
          value += noise;
        } else {
          value = 0.0;  // air
        }
        const size_t i = v.index(x, y, z);
        v.samples[i] = uint8_t(std::clamp(std::lround(value), 0L, 255L));
        v.labels[i] = label;
      }
  return v;
}

void insertTumour(Volume& v, glm::dvec3 centre_mm, double radius_mm) {
  if (!(radius_mm > 0.0)) throw InputError(v.source, "tumour radius must be positive");
  if (v.labels.empty()) v.labels.assign(v.voxelCount(), kLabelNone);
  for (int z = 0; z < v.dims.z; ++z)
    for (int y = 0; y < v.dims.y; ++y)
      for (int x = 0; x < v.dims.x; ++x) {
        const glm::dvec3 p = (glm::dvec3(x, y, z) + 0.5) * v.spacing_mm;
        const double d = glm::length(p - centre_mm) / radius_mm;
        if (d >= 1.0) continue;
        const size_t i = v.index(x, y, z);
        const uint32_t h = voxelHash(uint32_t(x), uint32_t(y), uint32_t(z), 7);
        // Enhancing rim, darker necrotic core, as gadolinium-enhanced gliomas look in T1.
        const double value = (d > 0.6 ? 190.0 : 120.0) + (double(h & 0xff) / 255.0 - 0.5) * 8.0;
        v.samples[i] = uint8_t(std::clamp(std::lround(value), 0L, 255L));
        v.labels[i] = kLabelTumour;
      }
}

void segmentHead(Volume& v, const std::vector<uint8_t>& brain_mask) {
  if (brain_mask.size() != v.voxelCount()) throw InputError(v.source, "brain mask does not match the volume's grid");
  constexpr uint8_t kAirBelow = 12, kCsfBelow = 40, kSkinAbove = 60;
  const size_t n = v.voxelCount();
  v.labels.assign(n, kLabelNone);
  // Air: dark voxels connected to the border (6-connected flood fill).
  std::vector<uint8_t> air(n, 0);
  std::deque<glm::ivec3> q;
  auto seed = [&](int x, int y, int z) {
    const size_t i = v.index(x, y, z);
    if (!air[i] && v.samples[i] < kAirBelow && !brain_mask[i]) { air[i] = 1; q.push_back({x, y, z}); }
  };
  for (int z = 0; z < v.dims.z; ++z)
    for (int y = 0; y < v.dims.y; ++y)
      for (int x = 0; x < v.dims.x; ++x)
        if (x == 0 || y == 0 || z == 0 || x == v.dims.x - 1 || y == v.dims.y - 1 || z == v.dims.z - 1) seed(x, y, z);
  const glm::ivec3 steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!q.empty()) {
    const glm::ivec3 p = q.front();
    q.pop_front();
    for (const glm::ivec3& s : steps) {
      const glm::ivec3 m = p + s;
      if (glm::any(glm::lessThan(m, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(m, v.dims))) continue;
      seed(m.x, m.y, m.z);
    }
  }
  // The head's outer shell is skin whatever its intensity: the partial-volume voxels
  // between air and scalp are darker than the scalp and would otherwise be labelled
  // bone, which speckles the skin's surface with bone colour.
  constexpr uint8_t kShellVoxels = 2;
  std::vector<uint8_t> shell(n, 0);  // 1..kShellVoxels: steps from air (6-connected)
  std::deque<std::pair<glm::ivec3, uint8_t>> front;
  for (int z = 0; z < v.dims.z; ++z)
    for (int y = 0; y < v.dims.y; ++y)
      for (int x = 0; x < v.dims.x; ++x)
        if (air[v.index(x, y, z)]) front.push_back({{x, y, z}, uint8_t(0)});
  while (!front.empty()) {
    const auto [p, d] = front.front();
    front.pop_front();
    if (d == kShellVoxels) continue;
    for (const glm::ivec3& s : steps) {
      const glm::ivec3 m = p + s;
      if (glm::any(glm::lessThan(m, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(m, v.dims))) continue;
      const size_t j = v.index(m.x, m.y, m.z);
      if (air[j] || shell[j] || brain_mask[j]) continue;
      shell[j] = uint8_t(d + 1);
      front.push_back({m, uint8_t(d + 1)});
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (brain_mask[i]) v.labels[i] = v.samples[i] < kCsfBelow ? kLabelCsf : kLabelBrain;
    else if (air[i]) v.labels[i] = kLabelNone;
    else v.labels[i] = shell[i] || v.samples[i] >= kSkinAbove ? kLabelSkin : kLabelSkull;
  }
}

}  // namespace microsim
