#include "rt/cli/metrics_json.h"

#include <cstdio>

namespace microsim::cli {
namespace {

nlohmann::json perTissue(const std::array<double, kMetricLabels>& v, const std::vector<std::string>& names) {
  nlohmann::json j = nlohmann::json::object();
  for (size_t l = 1; l < v.size(); ++l)
    if (v[l] != 0.0) j[l < names.size() ? names[l] : std::to_string(l)] = v[l];
  return j;
}

}  // namespace

nlohmann::json metricsJson(const SessionMetrics& m, const std::vector<std::string>& names, bool force_from_contact_model) {
  return {{"start_s", m.start_s},
          {"seconds", m.seconds},
          {"active_seconds", m.active_seconds},
          {"quality", {{"tumour_removed_fraction", m.tumour_removed_fraction}, {"tumour_removed_mm3", m.tumour_removed_mm3}}},
          {"safety",
           {{"healthy_removed_mm3", m.healthy_removed_mm3},
            {"approach_removed_mm3", m.approach_removed_mm3},
            {"removed_mm3", perTissue(m.removed_mm3, names)},
            {"critical_contacts", m.critical_contacts},
            {"critical_contact_s", m.critical_contact_s},
            {"max_force_n", m.max_force_n},
            {"mean_force_n", m.mean_force_n},
            {"force_integral_n_s", m.force_integral_n_s},
            {"over_limit_s", m.over_limit_s},
            {"over_limit_s_per_tissue", perTissue(m.over_limit_s_per_label, names)},
            {"force_from_contact_model", force_from_contact_model}}},
          {"efficiency",
           {{"path_length_mm", m.path_length_mm},
            {"tumour_per_path_mm3_per_mm", m.tumour_per_path_mm3_per_mm},
            {"cut_activations", m.cut_activations},
            {"clutch_activations", m.clutch_activations}}},
          {"scores", {{"quality", m.quality}, {"safety", m.safety}, {"efficiency", m.efficiency}, {"composite", m.composite}}}};
}

nlohmann::json metricWindowsJson(const std::vector<SessionMetrics>& w, const std::vector<std::string>& names) {
  nlohmann::json j = nlohmann::json::array();
  for (const SessionMetrics& m : w) j.push_back(metricsJson(m, names));
  return j;
}

std::string metricsLine(const SessionMetrics& m) {
  char b[320];
  std::snprintf(b, sizeof b,
                "quality %.1f, safety %.1f, efficiency %.1f: composite %.1f (critical contacts %u for %.2f s, over the "
                "force limits %.2f s, max force %.2f N, tool path %.0f mm, %u cuts)",
                m.quality, m.safety, m.efficiency, m.composite, m.critical_contacts, m.critical_contact_s, m.over_limit_s,
                m.max_force_n, m.path_length_mm, m.cut_activations);
  return b;
}

}  // namespace microsim::cli
