#include "scene/tissue.h"

#include "scene/config_reader.h"
#include "scene/volume.h"

namespace microsim {

TissueTable::TissueTable() {
  for (size_t i = 0; i < t_.size(); ++i) t_[i].name = std::to_string(i);
  // name, stiffness, damping, hardness, aspiration, friction, rigid, vibration, target, approach, force limit, critical
  t_[kLabelNone] = {"none", 0.0, 0.0, 0.0, 0.0, 0.0, false, 0.0, false};
  t_[kLabelSkin] = {"skin", 0.25, 0.001, 0.5, 0.0, 0.4, false, 0.05, false, true};
  t_[kLabelSkull] = {"skull", 1.5, 0.002, 300.0, 0.0, 0.2, true, 0.4, false, true};
  t_[kLabelCsf] = {"csf", 0.0, 0.0005, 0.01, 60.0, 0.0, false, 0.0, false, true};
  t_[kLabelBrain] = {"brain", 0.12, 0.001, 0.05, 6.0, 0.3, false, 0.05, false, false, 0.35};
  t_[kLabelVessel] = {"vessel", 0.2, 0.001, 0.1, 3.0, 0.3, false, 0.05, false, false, 0.2, true};
  t_[kLabelTumour] = {"tumour", 0.18, 0.001, 0.05, 18.0, 0.3, false, 0.05, true, false, 0.6};
  t_[kLabelSkin].yield_n = 3.0;
  t_[kLabelBrain].yield_n = 1.0;
  t_[kLabelVessel].yield_n = 1.0;
  t_[kLabelTumour].yield_n = 1.5;
  // What removing it oozes [mL/s per mm^3 removed], one spot's most [mL/s], and its time
  // constant once cutting there stops [s].
  const auto ooze = [&](uint8_t label, double per_mm3, double max_ml_per_s, double decay_s) {
    t_[label].ooze_ml_per_s_per_mm3 = per_mm3;
    t_[label].ooze_max_ml_per_s = max_ml_per_s;
    t_[label].ooze_decay_s = decay_s;
  };
  ooze(kLabelSkull, 2e-4, 0.02, 3.0);
  ooze(kLabelBrain, 1e-4, 0.01, 20.0);
  ooze(kLabelTumour, 3e-4, 0.03, 20.0);
  t_[kLabelVessel].bleed_velocity_mm_s = 150.0;
}

// The keys of config/tissues.json, beside the struct they fill (TissueProps).
constexpr std::string_view kTissueFileKeys[]{"tissues"};
constexpr std::string_view kTissueKeys[]{"name",     "stiffness_n_per_mm", "damping_n_s_per_mm", "hardness_n_per_mm2",
                                         "aspiration_per_s", "friction", "rigid", "vibration_n", "target",
                                         "approach", "force_limit_n",      "critical",           "yield_n",
                                         "bleed_velocity_mm_s", "ooze_ml_per_s_per_mm3", "ooze_max_ml_per_s", "ooze_decay_s"};

TissueTable TissueTable::parse(std::string_view text, const std::string& source) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object top(j, source, "", kTissueFileKeys);
  TissueTable t;
  top.eachLabel("tissues", kTissueKeys, [&](int label, const cfg::Object& o) {
    TissueProps& p = t.t_[size_t(label)];
    p.name = o.text("name", p.name);
    p.stiffness_n_per_mm = o.number("stiffness_n_per_mm", 0.0, 100.0, p.stiffness_n_per_mm);
    p.damping_n_s_per_mm = o.number("damping_n_s_per_mm", 0.0, 10.0, p.damping_n_s_per_mm);
    p.hardness_n_per_mm2 = o.number("hardness_n_per_mm2", 0.0, 1e5, p.hardness_n_per_mm2);
    p.aspiration_per_s = o.number("aspiration_per_s", 0.0, 1e4, p.aspiration_per_s);
    p.friction = o.number("friction", 0.0, 2.0, p.friction);
    p.rigid = o.flag("rigid", p.rigid);
    p.vibration_n = o.number("vibration_n", 0.0, 10.0, p.vibration_n);
    p.target = o.flag("target", p.target);
    p.approach = o.flag("approach", p.approach);
    if (p.target && p.approach) o.fail("approach", "a tissue cannot be both the target and the approach");
    p.force_limit_n = o.number("force_limit_n", 0.0, 100.0, p.force_limit_n);
    p.critical = o.flag("critical", p.critical);
    p.yield_n = o.number("yield_n", 0.0, 100.0, p.yield_n);
    if (p.rigid && p.yield_n > 0.0) o.fail("yield_n", "rigid tissue never yields (the drill cuts it)");
    p.bleed_velocity_mm_s = o.number("bleed_velocity_mm_s", 0.0, 5000.0, p.bleed_velocity_mm_s);
    p.ooze_ml_per_s_per_mm3 = o.number("ooze_ml_per_s_per_mm3", 0.0, 1.0, p.ooze_ml_per_s_per_mm3);
    p.ooze_max_ml_per_s = o.number("ooze_max_ml_per_s", 0.0, 100.0, p.ooze_max_ml_per_s);
    p.ooze_decay_s = o.number("ooze_decay_s", 0.01, 3600.0, p.ooze_decay_s);
    if (p.ooze_ml_per_s_per_mm3 > 0.0 && !(p.ooze_max_ml_per_s > 0.0))
      o.fail("ooze_max_ml_per_s", "required above 0 where ooze_ml_per_s_per_mm3 is");
  });
  return t;
}

TissueTable TissueTable::load(const std::string& path) { return parse(cfg::readTextFile(path, "tissue table"), path); }

}  // namespace microsim
