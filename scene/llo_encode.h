#pragma once
// Encodes a volume into an LLO with the paper's two leaf criteria. Setup time:
// allocates the LLO (plus the requested spare pool capacity for later edits).
#include <functional>

#include "scene/llo.h"

namespace microsim {

struct EncodeCounts {
  size_t nodes = 0;          // stored nodes (interior + leaves)
  size_t voxel_leaves = 0;   // brick leaves
  size_t mean_leaves = 0;    // mean-only leaves
  size_t white_dropped = 0;  // white octants not stored (counted where the white region starts)
};

// Throws InputError (naming v.source) for bad parameters: min_edge must be a power of
// two in 1..64 and no larger than the padded cube; variance >= 0; threshold in -1..255.
// on_progress, when given, is called with the fraction done (0..1), at most about a
// hundred times, on the calling thread.
Llo encodeLlo(const Volume& v, const LloParams& params, EncodeCounts* counts = nullptr, size_t spare_nodes = 0,
              size_t spare_bricks = 0, const std::function<void(double)>& on_progress = {});

}  // namespace microsim
