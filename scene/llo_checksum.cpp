#include "scene/llo_checksum.h"

#include <cstdio>

#include "scene/llo_file.h"

namespace microsim {
namespace {

constexpr uint64_t kFnvOffset = 14695981039346656037ull;
constexpr uint64_t kFnvPrime = 1099511628211ull;

uint64_t fnv1a(uint64_t h, const std::vector<uint8_t>& bytes) {
  for (uint8_t b : bytes) h = (h ^ b) * kFnvPrime;
  // The section's length too, so that bytes cannot move between sections unseen.
  for (int i = 0; i < 8; ++i) h = (h ^ ((bytes.size() >> (8 * i)) & 0xff)) * kFnvPrime;
  return h;
}

}  // namespace

std::string lloChecksum(const Llo& llo) {
  const LloSections s = serializeLlo(llo);
  uint64_t h = kFnvOffset;
  for (const std::vector<uint8_t>* part : {&s.meta, &s.nodes, &s.samples, &s.labels}) h = fnv1a(h, *part);
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)h);
  return hex;
}

}  // namespace microsim
