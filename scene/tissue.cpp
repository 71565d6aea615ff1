#include "scene/tissue.h"

#include "scene/config_reader.h"
#include "scene/volume.h"

namespace microsim {

TissueTable::TissueTable() {
  for (size_t i = 0; i < t_.size(); ++i) t_[i].name = std::to_string(i);
  t_[kLabelNone] = {"none", 0.0, 0.0, 0.0, false};
  t_[kLabelSkin] = {"skin", 0.25, 0.001, 2500.0, false, true};
  t_[kLabelSkull] = {"skull", 1.5, 0.002, 400.0, false, true};
  t_[kLabelCsf] = {"csf", 0.0, 0.0005, 6000.0, false, true};
  t_[kLabelBrain] = {"brain", 0.12, 0.001, 3000.0, false, false, 0.35};
  t_[kLabelVessel] = {"vessel", 0.2, 0.001, 2500.0, false, false, 0.2, true};
  t_[kLabelTumour] = {"tumour", 0.18, 0.001, 3000.0, true, false, 0.6};
}

// The keys of config/tissues.json, beside the struct they fill (TissueProps).
constexpr std::string_view kTissueFileKeys[]{"tissues"};
constexpr std::string_view kTissueKeys[]{"name",   "stiffness_n_per_mm", "damping_n_s_per_mm", "removal_per_s", "target",
                                         "approach", "force_limit_n",      "critical"};

TissueTable TissueTable::parse(std::string_view text, const std::string& source) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object top(j, source, "", kTissueFileKeys);
  TissueTable t;
  top.eachLabel("tissues", kTissueKeys, [&](int label, const cfg::Object& o) {
    TissueProps& p = t.t_[size_t(label)];
    p.name = o.text("name", p.name);
    p.stiffness_n_per_mm = o.number("stiffness_n_per_mm", 0.0, 100.0, p.stiffness_n_per_mm);
    p.damping_n_s_per_mm = o.number("damping_n_s_per_mm", 0.0, 10.0, p.damping_n_s_per_mm);
    p.removal_per_s = o.number("removal_per_s", 0.0, 1e7, p.removal_per_s);
    p.target = o.flag("target", p.target);
    p.approach = o.flag("approach", p.approach);
    if (p.target && p.approach) o.fail("approach", "a tissue cannot be both the target and the approach");
    p.force_limit_n = o.number("force_limit_n", 0.0, 100.0, p.force_limit_n);
    p.critical = o.flag("critical", p.critical);
  });
  return t;
}

TissueTable TissueTable::load(const std::string& path) { return parse(cfg::readTextFile(path, "tissue table"), path); }

}  // namespace microsim
