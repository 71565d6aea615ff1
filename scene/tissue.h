#pragma once
// Tissue properties per label, from config/tissues.json. Loaded at setup (throws
// InputError naming the file and field); read-only afterwards, so the haptic thread
// may read it freely.
//
//   { "tissues": { "4": {"name": "brain", "stiffness_n_per_mm": 0.15, "damping_n_s_per_mm": 0.001,
//                        "removal_per_s": 3000, "target": false}, ... } }
// removal_per_s: intensity units removed per second of tool contact (0: cannot be cut).
// target: true for what the trainee should remove (the tumour).
// approach: true for what the way in must go through (skin, skull, the dura and CSF):
// scoring reports it apart and counts the rest (brain, vessel) as healthy tissue harmed.
// force_limit_n: the force above which contact harms the tissue (metrics: time over the
// limit); critical: a structure whose every contact the metrics count (the vessel).
#include <array>
#include <string>
#include <string_view>

namespace microsim {

struct TissueProps {
  std::string name;
  double stiffness_n_per_mm = 0.0;
  double damping_n_s_per_mm = 0.0;
  double removal_per_s = 0.0;
  bool target = false;
  bool approach = false;
  double force_limit_n = 0.0;  // metrics: time in contact above this force counts against safety (0: no limit)
  bool critical = false;       // metrics: a critical structure (the vessel): each contact is counted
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
