#pragma once
// The operating field: the blood that cuts let out, where it stands, and what the
// instruments do to it. Bleeding sources open where a cut goes through a tissue that
// bleeds (the vessel: a flow set by its lumen; brain, tumour and bone: an ooze that
// grows with what is removed and dies away once the cutting there stops). Each step the
// sources pour into pools that settle in the cavity along gravity
// (scene/fluid/pool_flow.h); the aspirator takes blood up at its tip, the bipolar held
// on a source with the pedal seals it (and chars the spot), and irrigation pours rinse
// at the tip, which dilutes the blood.
//
// It is driven by the same record stream as the LLO's copies, in order (apply()): cuts
// (which it applies to its own LLO copy, to know the cavity), resets, and kField
// records, one every FieldConfig::step_ticks haptic ticks, which carry the tool and its
// pedal at that tick; a step covers the time since the last one (the records' time_ns). So the field's whole state is a function of the stream: a replay
// of a recording reaches the same checksum bit for bit, whichever thread runs it and
// however late. No threads, no GL; apply() allocates as pools and sources grow.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scene/cutting.h"
#include "scene/fluid/field_config.h"
#include "scene/fluid/field_grid.h"
#include "scene/fluid/pool_flow.h"
#include "scene/instruments/wear.h"
#include "scene/llo.h"
#include "scene/tissue.h"

namespace microsim {

struct BleedingSource {
  enum State : uint8_t { kOpen = 0, kCoagulated = 1, kStopped = 2 };  // stopped: an ooze that died away
  uint32_t voxel = 0;        // a cavity voxel where the cut opened it
  float at_mm[3] = {};       // that voxel's centre [mm]
  uint8_t label = 0;         // the tissue that bleeds
  uint8_t state = kOpen;
  bool vessel = false;       // a cut vessel (else an ooze)
  double flow_ml_s = 0.0;    // now
  double opened_s = 0.0, controlled_s = -1.0;  // session time [s]; -1: not yet
  double fed_s = 0.0;        // an ooze: when cutting last fed it
  double coag_s = 0.0;       // the bipolar's pedal time on it so far [s]
  int pool = -1;             // the pool it pours into
  double lost_ml = 0.0;      // what it has let out so far
};

// The field every FieldSample::kEverySteps steps: how the bleeding went.
struct FieldSample {
  static constexpr int kEverySteps = 5;  // a tenth of a second at 50 Hz
  double t_s = 0.0;
  double blood_loss_ml = 0.0, in_field_ml = 0.0, suctioned_ml = 0.0;
  int sources_open = 0;
};

struct FieldMetrics {
  double blood_loss_ml = 0.0;   // all that left the tissue
  double in_field_ml = 0.0;     // blood standing in the cavity now
  double suctioned_ml = 0.0;    // blood the aspirator took up
  double runoff_ml = 0.0;       // blood that ran over the edge of the opening
  double rinse_ml = 0.0;        // irrigation poured
  double tumour_hidden_s = 0.0; // time the tumour's exposed surface was half or more under blood
  int sources_opened = 0, sources_open = 0, coagulated = 0, stopped = 0;
  int vessels_open = 0;         // of sources_open, cut vessels (the rest ooze)
  double mean_control_s = 0.0, max_control_s = 0.0;  // opening to control (coagulated or stopped), over those controlled
  uint64_t steps = 0;
};

// One voxel of the picture: fluid and char (render/fluid_volume.h draws it).
struct FieldVoxel {
  uint32_t index = 0;       // FieldGrid::index
  uint8_t fill = 0;         // 0..255: of the voxel's volume
  uint8_t blood = 0;        // 0..255: the fluid's blood fraction (the rest is rinse)
  uint8_t charred = 0;      // 0..255: coagulated tissue
};

class OperatingField {
 public:
  // `start`: the session's starting LLO (kept by reference: it must outlive this);
  // copies it for its own.
  OperatingField(const Llo& start, const TissueTable& tissues, const FieldConfig& cfg, size_t worn_bricks);

  void apply(const CutRecord& r);

  // The picture: every wet or charred voxel, by index; its version grows when it changes.
  const std::vector<FieldVoxel>& picture() const noexcept { return picture_; }
  uint64_t pictureVersion() const noexcept { return version_; }
  FieldMetrics metrics() const;
  const std::vector<BleedingSource>& sources() const noexcept { return sources_; }
  const std::vector<FieldSample>& history() const noexcept { return history_; }
  const std::vector<Pool>& pools() const noexcept { return pools_; }
  // Blood standing in the cavity now [mL], and with rinse.
  double bloodMl() const noexcept;
  double fluidMl() const noexcept;
  // CRC-32 over the whole state (pools, sources, wet voxels, char, metrics): equal
  // streams give equal checksums. As 8 hex digits.
  std::string checksum() const;
  const FieldGrid& grid() const noexcept { return grid_; }
  const FieldConfig& config() const noexcept { return cfg_; }
  double voxelMl() const noexcept { return voxel_ml_; }
  // At the last step: the share of the aspirator's mouth (its tip and reach) in fluid,
  // 0..1; 0 when no aspirator was on.
  double suctionInFluid() const noexcept { return suction_fluid_; }

 private:
  void cut(const CutRecord& r);
  void step(const CutRecord& r);
  void reset();
  void openSources(const CutRecord& r, const RemovalCounts& before, const std::vector<uint32_t>& newly, double t);
  bool besideTissue(uint32_t voxel, uint8_t label) const noexcept;  // face-beside that tissue, still there
  int poolAt(uint32_t voxel) const noexcept;  // the pool voxel is wet in, -1: none
  int poolNear(glm::dvec3 at_mm, double radius_mm) const noexcept;
  double wetShare(glm::dvec3 at_mm, double radius_mm) const noexcept;  // of the open voxels in the sphere, those under fluid
  int pourAt(uint32_t voxel, int pool_hint);  // the pool to pour into at voxel (a new one where none)
  int64_t dropToCavity(glm::dvec3 at_mm) const noexcept;  // the first cavity voxel below, -1: none
  // How far the tip is from where s bleeds, within `reach` [mm] (else > reach), and the
  // point it holds: an ooze's spot, or any part of a cut vessel's open end.
  double holdDistance(const BleedingSource& s, glm::dvec3 tip_mm, double reach_mm, glm::dvec3* held_mm) const noexcept;
  void charAround(glm::dvec3 at_mm, double amount);
  void makePicture();
  glm::dvec3 centreOf(uint32_t i) const noexcept;

  const Llo& start_;
  const TissueTable& tissues_;
  FieldConfig cfg_;
  Llo llo_;
  MaterialField material_;
  RemovalCounts removed_;
  FieldGrid grid_;
  PoolFlow flow_;
  glm::dvec3 spacing_;
  double voxel_ml_ = 0.001;
  std::vector<Pool> pools_;
  std::vector<WetVoxel> wet_;
  std::vector<int> remap_;
  std::vector<BleedingSource> sources_;
  std::vector<std::pair<uint32_t, uint8_t>> char_;  // by index
  std::vector<FieldVoxel> picture_;
  std::vector<FieldSample> history_;
  std::vector<uint32_t> newly_;
  // The session's clock, from the records' times (the haptic tick's time, which a replay
  // repeats exactly): ticks the haptic loop skipped still pass.
  double clock(const CutRecord& r) noexcept;
  uint64_t version_ = 0;
  int64_t clock_origin_ns_ = 0;
  double clock_origin_s_ = 0.0, last_step_s_ = 0.0;
  bool stepped_ = false, clock_set_ = false;
  double suction_fluid_ = 0.0;
  FieldMetrics m_;
};

}  // namespace microsim
