#pragma once
// The data-processing stage: VD1..VDN -> LLO1..LLON -> LLO1, dLLO2..dLLON. Each frame
// is encoded, differenced against the working tree (LLO1 with the dLLOs so far, so
// that a tolerance τ never accumulates), then dropped. Setup time.
#include <vector>

#include "scene/dllo_file.h"
#include "scene/llo_encode.h"
#include "scene/volume4d.h"

namespace microsim {

struct Encode4dStats {
  std::vector<size_t> changed_octants;  // per frame from the second
  size_t llo_bytes_total = 0;           // sum of every LLOk's stored bytes
  size_t dllo_bytes = 0;                // LLO1 + all dLLOk
  size_t raw_bytes = 0;                 // frames x voxels
};

// on_frame, when given, is called with the number of frames encoded so far, after each.
DlloSeries encode4d(const Volume4D& v, const LloParams& p, int tolerance, Encode4dStats* stats = nullptr,
                    const std::function<void(int frames_done)>& on_frame = {});

}  // namespace microsim
