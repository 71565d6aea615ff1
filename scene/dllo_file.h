#pragma once
// The versioned .dllo file: LLO1 and dLLO2..dLLON (format in docs/FORMATS.md), with
// checksums; corrupt files are refused as for .llo, naming the file and the problem.
// Loading also replays the whole chain once on a scratch tree, so a dLLO that does not
// fit its predecessor is refused at load, not during playback. Setup time.
#include <span>
#include <string>
#include <vector>

#include "scene/dllo.h"
#include "scene/llo.h"

namespace microsim {

inline constexpr uint32_t kDlloVersion = 1;

struct DlloSeries {
  Llo first;                    // LLO1, with pools big enough for every later frame
  std::vector<Dllo> deltas;     // dLLO2..dLLON (deltas[k-2] turns frame k-1 into frame k)
  double frame_seconds = 0.0;
  int tolerance = 0;
  size_t node_capacity = 0, brick_capacity = 0;
  int frames() const noexcept { return int(deltas.size()) + 1; }
};

void writeDllo(const std::string& path, const DlloSeries& s);
DlloSeries loadDllo(const std::string& path);
DlloSeries loadDlloFromBytes(std::span<const uint8_t> bytes, const std::string& source, bool verify_crc = true);

// The working LLO at frame k (1-based): LLO1 with dLLO2..dLLOk applied.
Llo frameLlo(const DlloSeries& s, int k);

}  // namespace microsim
