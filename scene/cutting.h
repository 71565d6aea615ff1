#pragma once
// Tool-tissue cutting: removes tissue inside a spherical tool by editing LLO nodes in
// place. Deterministic: the same CutRecord on two identical LLOs gives identical
// results, which is how the render thread's copy follows the haptic thread's.
//
// carveSphere is noexcept and allocation-free when `changes` is null (the haptic
// thread); the render thread passes a CutChanges to learn what to re-upload (its
// vectors may grow). Cost is bounded by the tool's voxel footprint.
#include <cstdint>
#include <vector>

#include "scene/llo.h"
#include "scene/tissue.h"

namespace microsim {

// One edit as it crosses from the haptic to the render thread (trivially copyable).
struct CutRecord {
  uint64_t tick = 0;          // haptic tick that made it
  int64_t time_ns = 0;        // CLOCK_MONOTONIC when it was made [ns]
  float centre_mm[3] = {};    // tool centre, volume coordinates [mm]
  float radius_mm = 0.0f;     // tool radius [mm]
  float dt_s = 0.0f;          // contact time this record stands for [s]
  // What the law removes (scene/instruments/wear.h): kAbrasive: the volume of the whole
  // contact times the hardness it was worked out for, K * F * v * dt [voxels * N/mm^2];
  // kAspirate: suction * dt [s].
  float amount = 0.0f;
  uint32_t sequence = 0;      // 0, 1, 2, ... in the order made
  // kReset: not a cut; every copy goes back to the session's starting LLO here, in the
  // stream's order (a session reset), and its removal counts to zero.
  // kField: not a cut; the operating field (scene/fluid/) steps here, at this tick:
  // centre_mm is the tool tip, radius_mm its radius, tool the instrument in hand, law its
  // FieldFlag bits (scene/fluid/field_config.h). It takes no sequence number (sequence
  // repeats the last cut's): only cuts and resets can be lost.
  enum Kind : uint8_t { kCut = 0, kReset = 1, kField = 2 };
  uint8_t kind = kCut;
  // kRemoveAll: everything inside the sphere goes (a scripted or offline cut);
  // kAbrasive, kAspirate: an instrument's law (InstrumentLaw's values).
  enum Law : uint8_t { kRemoveAll = 0, kAbrasive = 1, kAspirate = 2 };
  uint8_t law = kRemoveAll;
  uint8_t tool = 0;           // the instrument that made it (the tray's index)
};
inline constexpr int kMaxTrayTools = 8;

// Voxel counts removed per original label, for scoring; and the material removed
// (whole and partial voxels, in voxels) per label and per instrument.
struct RemovalCounts {
  uint64_t removed[256] = {};
  uint64_t voxels_touched = 0;
  double material[256] = {};
  double by_tool[kMaxTrayTools] = {};
};

struct CutChanges {
  std::vector<uint32_t> leaves;      // brick leaves whose voxels changed (each once)
  std::vector<CodeKey> split_roots;  // leaves that became interior
  std::vector<uint32_t> converted;   // mean-only leaves that became voxel bricks
};

// Removes every voxel whose centre lies inside the sphere (a kRemoveAll record: the
// instruments' laws are scene/instruments/wear.h's); a removed voxel loses its
// label. Stops with kNodePoolFull/kBrickPoolFull when the spare pools run out (the
// voxels edited so far stay edited, identically on every copy).
[[nodiscard]] EditStatus carveSphere(Llo& llo, const TissueTable& tissues, const CutRecord& cut, RemovalCounts& counts,
                                     CutChanges* changes = nullptr) noexcept;

}  // namespace microsim
