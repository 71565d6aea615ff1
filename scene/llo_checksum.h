#pragma once
// A 64-bit fingerprint of an LLO's whole content (FNV-1a over its file sections:
// metadata, nodes, samples, labels), as 16 hex digits. Two LLOs with the same
// checksum hold the same tree and voxels: a replay compares the LLO it ends with
// against the live session's. Setup time: serialises the LLO (allocates).
#include <string>

#include "scene/llo.h"

namespace microsim {

std::string lloChecksum(const Llo& llo);

}  // namespace microsim
