#pragma once
// Tissue properties per label, from config/tissues.json. Loaded at setup (throws
// InputError naming the file and field); read-only afterwards, so the haptic thread
// may read it freely.
//
//   { "tissues": { "4": {"name": "brain", "stiffness_n_per_mm": 0.12, "damping_n_s_per_mm": 0.001,
//                        "hardness_n_per_mm2": 0.05, "aspiration_per_s": 1.0, "friction": 0.3}, ... } }
// How a tissue goes depends on the instrument (scene/instruments/), never on the scan's
// intensity: the drill wears it by Archard's law at its hardness (0: the drill leaves
// it), the aspirator takes aspiration_per_s of a voxel's material a second at full
// suction (0: never, as bone). friction: the Coulomb coefficient the tool slides with;
// rigid: the instrument's shaft cannot pass it (bone); soft tissue yields to the shaft.
// vibration_n: the drill's vibration amplitude felt in contact with it.
// target: true for what the trainee should remove (the tumour).
// approach: true for what the way in must go through (skin, skull, the dura and CSF):
// scoring reports it apart and counts the rest (brain, vessel) as healthy tissue harmed.
// force_limit_n: the force above which contact harms the tissue (metrics: time over the
// limit); critical: a structure whose every contact the metrics count (the vessel).
// yield_n: soft tissue holds a blunt tool up to this force; pressed (or pulled) harder,
// it gives way: the tip pierces it or pushes it aside, and passes through it with no
// force until it is out (bone still stops it). 0: never; rigid tissue never yields.
// Bleeding (scene/fluid/): bleed_velocity_mm_s: a cut through it opens a source whose
// flow is that mean velocity through the vessel's lumen, v * pi * r^2 (r: the
// scenario's vessel radius); ooze_ml_per_s_per_mm3: removing it oozes this much per
// mm^3 removed, up to ooze_max_ml_per_s per source, dying away with time constant
// ooze_decay_s once the cutting there stops (brain and tumour slowly, bone's marrow fast).
#include <array>
#include <string>
#include <string_view>

namespace microsim {

struct TissueProps {
  std::string name;
  double stiffness_n_per_mm = 0.0;
  double damping_n_s_per_mm = 0.0;
  double hardness_n_per_mm2 = 0.0;  // drill: Archard hardness H (0: the drill cannot remove it)
  double aspiration_per_s = 0.0;    // aspirator: fraction of a voxel per second at full suction (0: never)
  double friction = 0.0;            // Coulomb coefficient of the tool sliding on it
  bool rigid = false;               // the shaft collides with it (bone)
  double vibration_n = 0.0;         // drill vibration amplitude in contact [N]
  bool target = false;
  bool approach = false;
  double force_limit_n = 0.0;  // metrics: time in contact above this force counts against safety (0: no limit)
  bool critical = false;       // metrics: a critical structure (the vessel): each contact is counted
  double yield_n = 0.0;        // soft tissue gives way to a tool pressed on it harder than this [N] (0: never)
  double bleed_velocity_mm_s = 0.0;    // a cut vessel's outflow: its mean velocity through the lumen [mm/s] (0: none)
  double ooze_ml_per_s_per_mm3 = 0.0;  // ooze per volume removed [mL/s per mm^3] (0: none)
  double ooze_max_ml_per_s = 0.0;      // one oozing spot's most [mL/s]
  double ooze_decay_s = 10.0;          // an ooze's time constant once cutting there stops [s]
  bool bleeds() const noexcept { return bleed_velocity_mm_s > 0.0 || ooze_ml_per_s_per_mm3 > 0.0; }
  bool solid() const noexcept { return stiffness_n_per_mm > 0.0; }
};

class TissueTable {
 public:
  TissueTable();  // the craniotomy defaults (matches config/tissues.json)
  static TissueTable load(const std::string& path);
  static TissueTable parse(std::string_view json, const std::string& source);
  const TissueProps& operator[](uint8_t label) const noexcept { return t_[label]; }
  TissueProps& operator[](uint8_t label) noexcept { return t_[label]; }

 private:
  std::array<TissueProps, 256> t_;
};

}  // namespace microsim
