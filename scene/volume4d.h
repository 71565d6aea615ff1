#pragma once
// Time-varying volumes VD1..VDN: a 4D NIfTI, a folder of 3D volumes (sorted by file
// name), or the synthetic contrast-bolus phantom `bolus:SIZE:STEPS`. Every frame is
// windowed with one window for the whole series, so that a voxel that does not change
// keeps its sample. Setup time; allocates; throws InputError.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "scene/volume.h"

namespace microsim {

// Frames are produced on demand (frame(k), k = 0..count-1), so that long or large
// series need not sit in memory all at once.
struct Volume4D {
  int count = 0;
  std::function<Volume(int)> frame;
  double frame_seconds = 0.0;  // scan interval, 0 if unknown
  std::string source;
};

Volume4D loadVolume4D(const std::string& spec, const IntensityWindow* window = nullptr);

// A vessel tree with a microvascular anastomosis (two vessel ends joined by a
// slightly narrowed suture line) in soft tissue; contrast enters at the root and its
// front advances along the tree over `steps` frames, crossing the anastomosis
// halfway. Tissue texture and noise are fixed in space (they do not change between
// frames); the vessels' lumen carries a little temporal noise where contrast flows.
// size: a power of two 16..512; steps: 2..1024. Deterministic.
Volume4D makeBolusPhantom(int size, int steps);

}  // namespace microsim
