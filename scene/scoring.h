#pragma once
// The instructor's score: tumour removed against healthy tissue harmed. Pure
// functions of voxel counts; no allocation.
//
//   tumour_removed_fraction = removed tumour voxels / tumour voxels at start
//   approach_removed_mm3    = removed voxels of the approach tissues (skin, skull, CSF)
//   healthy_removed_mm3     = removed voxels of every other tissue (brain, vessel; label > 0)
//   score = 100 x max(0, tumour_removed_fraction - healthy_removed_mm3 / tumour_mm3_at_start)
// so removing all of the tumour and no brain scores 100, and each mm³ of healthy
// tissue costs as much as a mm³ of tumour left behind. The bone window is the way in,
// not harm: it is reported, not scored.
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
  double score = 0.0;
};

Score computeScore(const RemovalCounts& removed, const LabelCounts& initial, const TissueTable& tissues,
                   double voxel_mm3) noexcept;

}  // namespace microsim
