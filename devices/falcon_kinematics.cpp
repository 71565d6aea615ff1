#include "devices/falcon_kinematics.h"

#include <algorithm>
#include <cmath>

namespace microsim::falcon {
namespace {

constexpr double kPi = 3.14159265358979323846;
const glm::dvec3 kZ(0.0, 0.0, 1.0);

glm::dvec3 radial(const Geometry& g, int i) noexcept {
  const double p = g.leg_angle_deg[i] * kPi / 180.0;
  return {std::cos(p), std::sin(p), 0.0};
}

// The centre of leg i's lower-arm sphere: the elbow, shifted inwards by the grip
// joint's radius, so that the grip centre lies lower_arm_mm from it.
glm::dvec3 elbow(const Geometry& g, int i, double theta) noexcept {
  const glm::dvec3 u = radial(g, i);
  return (g.radius_offset_mm + g.upper_arm_mm * std::cos(theta)) * u + g.upper_arm_mm * std::sin(theta) * kZ;
}

glm::dvec3 elbowDerivative(const Geometry& g, int i, double theta) noexcept {
  return g.upper_arm_mm * (-std::sin(theta) * radial(g, i) + std::cos(theta) * kZ);
}

}  // namespace

glm::dvec3 anglesFromEncoders(const Geometry& g, const int16_t enc[3]) noexcept {
  glm::dvec3 t;
  for (int i = 0; i < 3; ++i)
    t[i] = (g.angle_at_zero_deg * kPi / 180.0) + 2.0 * kPi * double(enc[i]) / g.counts_per_revolution;
  return t;
}

bool forward(const Geometry& g, const glm::dvec3& theta, glm::dvec3& p) noexcept {
  const glm::dvec3 c0 = elbow(g, 0, theta[0]), c1 = elbow(g, 1, theta[1]), c2 = elbow(g, 2, theta[2]);
  // Three spheres of equal radius: the grip is on the normal of their centres' plane
  // through the triangle's circumcentre.
  const glm::dvec3 e1 = c1 - c0, e2 = c2 - c0;
  const glm::dvec3 n = glm::cross(e1, e2);
  const double n2 = glm::dot(n, n);
  if (!(n2 > 1e-12)) return false;
  const glm::dvec3 cc = c0 + (glm::dot(e1, e1) * glm::cross(e2, n) + glm::dot(e2, e2) * glm::cross(n, e1)) / (2.0 * n2);
  const double rho2 = glm::dot(cc - c0, cc - c0);
  const double h2 = g.lower_arm_mm * g.lower_arm_mm - rho2;
  if (!(h2 >= 0.0)) return false;
  glm::dvec3 nu = n / std::sqrt(n2);
  if (nu.z < 0) nu = -nu;  // the grip is in front of the elbows
  p = cc + std::sqrt(h2) * nu;
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

bool inverse(const Geometry& g, const glm::dvec3& p, glm::dvec3& theta) noexcept {
  for (int i = 0; i < 3; ++i) {
    const glm::dvec3 q = p - g.radius_offset_mm * radial(g, i);
    const double a = glm::dot(q, radial(g, i)), b = q.z;
    const double c = (glm::dot(q, q) + g.upper_arm_mm * g.upper_arm_mm - g.lower_arm_mm * g.lower_arm_mm) / (2.0 * g.upper_arm_mm);
    const double r = std::sqrt(a * a + b * b);
    if (!(r > 1e-9) || std::abs(c) > r) return false;
    theta[i] = std::atan2(b, a) - std::acos(c / r);  // the elbow on the outer side
  }
  return true;
}

bool torquesForForce(const Geometry& g, const glm::dvec3& theta, const glm::dvec3& p, const glm::dvec3& f,
                     glm::dvec3& tau) noexcept {
  // Row i of the inverse Jacobian (dtheta = Ji dp) from leg i's closure constraint.
  glm::dmat3 ji_t;  // columns: the rows of Ji
  for (int i = 0; i < 3; ++i) {
    const glm::dvec3 w = p - elbow(g, i, theta[i]);
    const double s = glm::dot(w, elbowDerivative(g, i, theta[i]));
    if (!(std::abs(s) > 1e-6 * g.upper_arm_mm * g.lower_arm_mm)) return false;
    ji_t[i] = w / s;
  }
  // tau = J^T f with J = Ji^-1, so Ji^T tau = f.
  const double det = glm::determinant(ji_t);
  if (!(std::abs(det) > 1e-15)) return false;
  tau = glm::inverse(ji_t) * f;
  return std::isfinite(tau.x) && std::isfinite(tau.y) && std::isfinite(tau.z);
}

void motorCommands(const Geometry& g, const glm::dvec3& tau, int16_t out[3]) noexcept {
  glm::dvec3 c = tau / g.newton_mm_per_count;
  const double m = std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)});
  if (m > g.max_motor_count) c *= g.max_motor_count / m;
  for (int i = 0; i < 3; ++i) out[i] = int16_t(std::lround(std::isfinite(c[i]) ? c[i] : 0.0));
}

}  // namespace microsim::falcon
