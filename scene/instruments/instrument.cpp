#include "scene/instruments/instrument.h"

#include <algorithm>

#include "scene/config_reader.h"
#include "scene/error.h"

namespace microsim {
namespace {

// The keys of config/instruments.json, of one instrument (InstrumentType and its
// InstrumentSpec), and of one burr.
constexpr std::string_view kFileKeys[]{"instruments"};
constexpr std::string_view kInstrumentKeys[]{"law",         "look",          "radius_mm",       "min_radius_mm",
                                             "max_radius_mm", "shaft_radius_mm", "shaft_length_mm", "rpm",
                                             "spin_up_s",   "spin_down_s",   "stall_force_n",   "vibration_band_hz",
                                             "burrs",       "default_burr",  "suction",         "grasp_slip_n",
                                             "blood_suction_ml_per_s", "coagulate_s"};
constexpr std::string_view kBurrKeys[]{"wear_coefficient", "vibration_scale"};
// The meshes render/instruments.h draws.
constexpr std::string_view kLooks[]{"probe", "sucker", "scalpel", "forceps", "needle"};

InstrumentType readInstrument(const std::string& name, const cfg::Object& o) {
  InstrumentType t;
  t.name = name;
  const std::string law = o.choice("law", {"abrasive", "aspirate", "ablate", "none"}, "");
  if (law.empty()) o.fail("law", "required: \"abrasive\" (a drill), \"aspirate\" (a sucker), \"ablate\" or \"none\"");
  InstrumentSpec& s = t.spec;
  s.law = law == "abrasive"   ? InstrumentLaw::kAbrasive
          : law == "aspirate" ? InstrumentLaw::kAspirate
          : law == "ablate"   ? InstrumentLaw::kAblate
                              : InstrumentLaw::kNone;
  t.look = o.choice("look", cfg::Keys(kLooks), "probe");
  t.min_radius_mm = o.number("min_radius_mm", 0.1, 50, t.min_radius_mm);
  t.max_radius_mm = o.number("max_radius_mm", t.min_radius_mm, 50, t.max_radius_mm);
  s.tip_radius_mm = o.number("radius_mm", t.min_radius_mm, t.max_radius_mm, std::clamp(s.tip_radius_mm, t.min_radius_mm, t.max_radius_mm));
  s.shaft_radius_mm = o.number("shaft_radius_mm", 0, 50, s.shaft_radius_mm);
  s.shaft_length_mm = o.number("shaft_length_mm", 0, 500, s.shaft_length_mm);
  const bool drill = s.law == InstrumentLaw::kAbrasive;
  for (std::string_view k : {"rpm", "spin_up_s", "spin_down_s", "stall_force_n", "vibration_band_hz", "burrs", "default_burr"})
    if (!drill && o.has(k)) o.fail(k, "only a drill (law \"abrasive\") has this");
  if (s.law != InstrumentLaw::kAspirate && o.has("suction")) o.fail("suction", "only an aspirator (law \"aspirate\") has this");
  if (drill) {
    s.rpm = o.requiredNumber("rpm", 100, 200000);
    s.spin_up_s = o.number("spin_up_s", 0.001, 10, s.spin_up_s);
    s.spin_down_s = o.number("spin_down_s", 0.001, 30, s.spin_down_s);
    s.stall_force_n = o.number("stall_force_n", 0, 100, s.stall_force_n);
    if (o.has("vibration_band_hz")) {
      const std::vector<double> b = o.numbers("vibration_band_hz", 2, 1, 5000, "[low_hz, high_hz]");
      if (!(b[1] >= 2.0 * b[0])) o.fail("vibration_band_hz", "the band must span an octave at least (high >= 2 x low)");
      s.vibration_low_hz = b[0];
      s.vibration_high_hz = b[1];
    }
    if (!o.has("burrs")) o.fail("burrs", "required for a drill: {\"cutting\": {\"wear_coefficient\": ...}, ...}");
    const cfg::Json& burrs = o.at("burrs");
    if (!burrs.is_object() || burrs.empty()) o.fail("burrs", "expected a non-empty object of burrs by name");
    for (auto it = burrs.begin(); it != burrs.end(); ++it) {
      const cfg::Object b(it.value(), o.source(), o.field("burrs") + "." + it.key(), kBurrKeys);
      InstrumentType::Burr burr;
      burr.name = it.key();
      burr.wear_coefficient = b.requiredNumber("wear_coefficient", 0, 100);
      burr.vibration_scale = b.number("vibration_scale", 0, 10, burr.vibration_scale);
      t.burrs.push_back(burr);
    }
    const std::string dflt = o.text("default_burr", t.burrs.front().name);
    auto at = std::find_if(t.burrs.begin(), t.burrs.end(), [&](const auto& b) { return b.name == dflt; });
    if (at == t.burrs.end()) o.fail("default_burr", "no burr named \"" + dflt + "\" in burrs");
    std::rotate(t.burrs.begin(), at, at + 1);  // the default first
    s.wear_coefficient = t.burrs.front().wear_coefficient;
    s.vibration_scale = t.burrs.front().vibration_scale;
  }
  if (s.law == InstrumentLaw::kAspirate) s.suction = o.requiredNumber("suction", 0, 1);
  if (s.law != InstrumentLaw::kAspirate && o.has("blood_suction_ml_per_s"))
    o.fail("blood_suction_ml_per_s", "only an aspirator (law \"aspirate\") takes up blood");
  s.blood_suction_ml_per_s = o.number("blood_suction_ml_per_s", 0, 100, s.blood_suction_ml_per_s);
  if (s.law != InstrumentLaw::kNone && o.has("coagulate_s")) o.fail("coagulate_s", "only forceps (law \"none\") coagulate");
  s.coagulate_s = o.number("coagulate_s", 0, 60, s.coagulate_s);
  if (s.law != InstrumentLaw::kNone && o.has("grasp_slip_n")) o.fail("grasp_slip_n", "only forceps (law \"none\") grasp");
  s.grasp_slip_n = o.number("grasp_slip_n", 0, 10, s.grasp_slip_n);
  return t;
}

// The shipped tray, as config/instruments.json writes it (a test holds the two equal).
constexpr std::string_view kShipped = R"({
  "instruments": {
    "drill": {"law": "abrasive", "look": "probe", "radius_mm": 2.0, "min_radius_mm": 0.5, "max_radius_mm": 3.0,
              "shaft_radius_mm": 1.0, "shaft_length_mm": 90, "rpm": 60000, "spin_up_s": 0.15, "spin_down_s": 0.4,
              "stall_force_n": 5.0, "vibration_band_hz": [80, 320], "default_burr": "cutting",
              "burrs": {"cutting": {"wear_coefficient": 0.8, "vibration_scale": 1.0},
                        "diamond": {"wear_coefficient": 0.25, "vibration_scale": 0.5}}},
    "aspirator": {"law": "aspirate", "look": "sucker", "radius_mm": 1.5, "min_radius_mm": 0.5, "max_radius_mm": 3.0,
                  "shaft_radius_mm": 1.5, "shaft_length_mm": 90, "suction": 0.8, "blood_suction_ml_per_s": 3.0},
    "bipolar": {"law": "none", "look": "forceps", "radius_mm": 1.0, "min_radius_mm": 0.3, "max_radius_mm": 2.0,
                "shaft_radius_mm": 1.0, "shaft_length_mm": 90, "grasp_slip_n": 0.5, "coagulate_s": 1.5},
    "probe": {"law": "none", "look": "probe", "radius_mm": 1.0, "min_radius_mm": 0.3, "max_radius_mm": 3.0,
              "shaft_radius_mm": 0.8, "shaft_length_mm": 80}
  }
})";

}  // namespace

const char* instrumentLawName(InstrumentLaw law) noexcept {
  switch (law) {
    case InstrumentLaw::kAbrasive: return "abrasive";
    case InstrumentLaw::kAspirate: return "aspirate";
    case InstrumentLaw::kAblate: return "ablate";
    case InstrumentLaw::kNone: break;
  }
  return "none";
}

InstrumentTable::InstrumentTable() {
  *this = parse(kShipped, "the built-in instruments");
  json_.clear();
}

InstrumentTable InstrumentTable::parse(std::string_view text, const std::string& source) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object top(j, source, "", kFileKeys);
  if (!top.has("instruments")) top.fail("instruments", "required: an object of instruments by name");
  const cfg::Json& all = top.at("instruments");
  if (!all.is_object() || all.empty()) top.fail("instruments", "expected a non-empty object of instruments by name");
  InstrumentTable t{Empty{}};
  for (auto it = all.begin(); it != all.end(); ++it)
    t.types_.push_back(readInstrument(it.key(), cfg::Object(it.value(), source, "instruments." + it.key(), kInstrumentKeys)));
  t.json_ = std::string(text);
  return t;
}

InstrumentTable InstrumentTable::load(const std::string& path) {
  return parse(cfg::readTextFile(path, "instrument table"), path);
}

const InstrumentType* InstrumentTable::find(std::string_view name) const noexcept {
  for (const InstrumentType& t : types_)
    if (t.name == name) return &t;
  return nullptr;
}

std::string InstrumentTable::names() const {
  std::string s;
  for (const InstrumentType& t : types_) s += (s.empty() ? "" : ", ") + t.name;
  return s;
}

}  // namespace microsim
