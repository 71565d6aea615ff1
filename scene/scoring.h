#pragma once
// What a session removed, from voxel counts: the tumour, the way in, and healthy
// tissue harmed. Pure functions; no allocation.
//
//   tumour_removed_fraction = removed tumour voxels / tumour voxels at start
//   approach_removed_mm3    = removed voxels of the approach tissues (skin, skull, CSF)
//   healthy_removed_mm3     = removed voxels of every other tissue (brain, vessel; label > 0)
// The bone window is the way in, not harm: it is reported, not scored. The score itself
// is the composite of the session's metrics (scene/metrics.h, docs/METRICS.md).
#include <array>
#include <cstdint>

#include "scene/cutting.h"
#include "scene/llo.h"
#include "scene/tissue.h"

namespace microsim {

using LabelCounts = std::array<uint64_t, 256>;

// Voxels per label inside the real extent (setup time: walks the volume).
LabelCounts countLabels(const Llo& llo);

struct Score {
  double tumour_removed_fraction = 0.0;
  double tumour_removed_mm3 = 0.0;
  double healthy_removed_mm3 = 0.0;
  double approach_removed_mm3 = 0.0;
  double score = 0.0;  // the metrics' composite (MetricsAccumulator); computeScore leaves it 0
};

Score computeScore(const RemovalCounts& removed, const LabelCounts& initial, const TissueTable& tissues,
                   double voxel_mm3) noexcept;

}  // namespace microsim
