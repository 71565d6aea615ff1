#include "devices/probe.h"

#include <time.h>

#include <cmath>

namespace microsim {

const char* ioStatusName(IoStatus s) noexcept {
  switch (s) {
    case IoStatus::kOk: return "ok";
    case IoStatus::kNoData: return "no-data";
    case IoStatus::kDisconnected: return "disconnected";
    case IoStatus::kTimeout: return "timeout";
    case IoStatus::kMalformed: return "malformed";
    case IoStatus::kDeviceFault: return "device-fault";
  }
  return "unknown";
}

glm::dvec3 clampForce(glm::dvec3 f, double max_force_n) noexcept {
  if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z) || !(max_force_n > 0.0)) return glm::dvec3(0.0);
  const double m = glm::length(f);
  return m > max_force_n ? f * (max_force_n / m) : f;
}

}  // namespace microsim
