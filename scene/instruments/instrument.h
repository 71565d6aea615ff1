#pragma once
// The instruments on the tray and their physics (config/instruments.json). Each one has
// a shape that touches (a tip sphere and a shaft capsule, scene/instruments/
// shape_contact.h) and a law by which it removes tissue (scene/instruments/wear.h):
//
//   drill      abrasive wear (Archard): V' = K * F * v / H, the removed volume per
//              second from the normal force F [N], the burr's surface speed v [mm/s]
//              and the tissue's hardness H [N/mm^2]; K is the burr's wear coefficient
//              (cutting or diamond). It runs only while the cut button or footswitch is
//              held, spins up and down, stalls above its stall force, and vibrates in
//              contact at its rotation frequency folded into the device's band.
//   aspirator  suction: each voxel at the mouth loses suction * aspiration_per_s of
//              its material a second (the tissue's figure; 0 for bone: never).
//   ablate     everything inside the tip's sphere about the device goes at once while
//              the switch is held and the tip touches (a laser; scripted demonstrations
//              and the render tests' exact cuts). Not on the shipped tray.
//   bipolar    removes nothing. With the pedal held on soft tissue its tines grasp it:
//              pulling away stretches the tissue at its stiffness, up to grasp_slip_n,
//              and then it slips between them (scene/instruments/grasp.h). It
//              coagulates: the bleeding model's, later.
//   probe      removes nothing: a blunt dissector for palpation.
//
// Loaded at setup: throws InputError naming the file and the key; read-only afterwards,
// so the haptic thread reads an InstrumentSpec freely (plain numbers only).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace microsim {

enum class InstrumentLaw : uint8_t { kNone = 0, kAbrasive = 1, kAspirate = 2, kAblate = 3 };
const char* instrumentLawName(InstrumentLaw law) noexcept;

// One instrument as the haptic thread uses it: its shape and its law's constants.
struct InstrumentSpec {
  InstrumentLaw law = InstrumentLaw::kNone;
  double tip_radius_mm = 2.0;     // the tip or burr radius: what touches and cuts
  double shaft_radius_mm = 1.0;   // the shaft capsule (touches rigid tissue); 0: no shaft contact
  double shaft_length_mm = 80.0;
  // drill
  double wear_coefficient = 0.0;  // K (dimensionless) of the burr fitted
  double rpm = 0.0;               // the burr's speed when running free
  double spin_up_s = 0.2;         // time constant of spin-up [s]
  double spin_down_s = 0.5;       // time constant of spin-down [s]
  double stall_force_n = 0.0;     // the burr stalls above this normal force (0: never)
  double vibration_low_hz = 80.0, vibration_high_hz = 320.0;  // the device's band the rotation folds into
  double vibration_scale = 1.0;   // the burr's share of the tissue's vibration_n
  // aspirator
  double suction = 0.0;           // 0..1 when the cut button (or pedal) is held
  double blood_suction_ml_per_s = 0.0;  // the blood (and rinse) it takes up at its tip while on [mL/s]
  // forceps (the bipolar): the grasp, scene/instruments/grasp.h
  double grasp_slip_n = 0.0;      // the most the grasped tissue pulls back before it slips [N]; 0: no grasp
  double coagulate_s = 0.0;       // held on a bleeding source with the pedal this long, it seals it [s]; 0: cannot
};

// One entry of config/instruments.json: the spec with its defaults, the range of tip
// sizes the tray holds, and the look drawn ("probe", "sucker", "forceps", ...).
struct InstrumentType {
  std::string name;                // "drill", "aspirator", "bipolar", "probe"
  std::string look;                // the mesh drawn (render/instruments.h)
  InstrumentSpec spec;             // defaults: the burr named by default_burr for a drill
  double min_radius_mm = 0.1, max_radius_mm = 50.0;  // the tip sizes on the tray
  struct Burr {
    std::string name;              // "cutting", "diamond"
    double wear_coefficient = 0.0;
    double vibration_scale = 1.0;
  };
  std::vector<Burr> burrs;         // drill only; the first is the default
};

class InstrumentTable {
 public:
  InstrumentTable();  // the shipped instruments (matches config/instruments.json)
  static InstrumentTable load(const std::string& path);
  static InstrumentTable parse(std::string_view json, const std::string& source);
  // nullptr when there is no such instrument.
  const InstrumentType* find(std::string_view name) const noexcept;
  const std::vector<InstrumentType>& types() const noexcept { return types_; }
  std::string names() const;  // "drill, aspirator, bipolar, probe"
  const std::string& json() const noexcept { return json_; }  // the text it was read from ("" for the built-in one)

 private:
  struct Empty {};
  explicit InstrumentTable(Empty) {}
  std::vector<InstrumentType> types_;
  std::string json_;
};

}  // namespace microsim
