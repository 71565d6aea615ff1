#include "rt/cli/metrics_json.h"

#include <algorithm>
#include <cstdio>
#include <string>

namespace microsim::cli {
namespace {

nlohmann::json perTissue(const std::array<double, kMetricLabels>& v, const std::vector<std::string>& names) {
  nlohmann::json j = nlohmann::json::object();
  for (size_t l = 1; l < v.size(); ++l)
    if (v[l] != 0.0) j[l < names.size() ? names[l] : std::to_string(l)] = v[l];
  return j;
}

// printf into a string of at most `size` - 1 characters.
template <typename... Args>
std::string printed(size_t size, const char* format, Args... args) {
  std::string s(size, '\0');
  const int n = std::snprintf(s.data(), size, format, args...);
  s.resize(n < 0 ? 0 : std::min(size - 1, size_t(n)));
  return s;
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
            {"blood_loss_ml", m.blood_loss_ml},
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

nlohmann::json fieldJson(const FieldMetrics& m, const std::vector<BleedingSource>& sources, const std::string& checksum,
                         const std::vector<std::string>& names, const std::vector<FieldSample>& history) {
  nlohmann::json list = nlohmann::json::array();
  for (const BleedingSource& s : sources) {
    const char* state = s.state == BleedingSource::kOpen         ? "open"
                        : s.state == BleedingSource::kCoagulated ? "coagulated"
                        : s.state == BleedingSource::kStopped    ? "stopped"
                                                                 : "reset";
    list.push_back({{"tissue", s.label < names.size() ? names[s.label] : std::to_string(s.label)},
                    {"kind", s.vessel ? "vessel" : "ooze"},
                    {"at_mm", {s.at_mm[0], s.at_mm[1], s.at_mm[2]}},
                    {"opened_s", s.opened_s},
                    {"state", state},
                    {"controlled_s", s.controlled_s >= 0.0 ? nlohmann::json(s.controlled_s) : nlohmann::json(nullptr)},
                    {"time_to_control_s", s.controlled_s >= 0.0 ? nlohmann::json(s.controlled_s - s.opened_s) : nlohmann::json(nullptr)},
                    {"flow_ml_per_s", s.flow_ml_s},
                    {"lost_ml", s.lost_ml}});
  }
  nlohmann::json t = nlohmann::json::array(), loss = t, standing = t, suctioned = t, open = t;
  for (const FieldSample& h : history) {
    t.push_back(h.t_s);
    loss.push_back(h.blood_loss_ml);
    standing.push_back(h.in_field_ml);
    suctioned.push_back(h.suctioned_ml);
    open.push_back(h.sources_open);
  }
  return {{"blood_loss_ml", m.blood_loss_ml},
          {"in_field_ml", m.in_field_ml},
          {"suctioned_ml", m.suctioned_ml},
          {"runoff_ml", m.runoff_ml},
          {"rinse_ml", m.rinse_ml},
          {"tumour_hidden_s", m.tumour_hidden_s},
          {"sources_opened", m.sources_opened},
          {"sources_open", m.sources_open},
          {"vessels_open", m.vessels_open},
          {"coagulated", m.coagulated},
          {"stopped", m.stopped},
          {"mean_time_to_control_s", m.mean_control_s},
          {"max_time_to_control_s", m.max_control_s},
          {"steps", m.steps},
          {"checksum", checksum},
          {"sources", list},
          {"history", {{"t_s", t}, {"blood_loss_ml", loss}, {"in_field_ml", standing}, {"suctioned_ml", suctioned}, {"sources_open", open}}}};
}

std::string fieldLine(const FieldMetrics& m) {
  return printed(240,
                "blood lost %.2f mL (%.2f standing, %.2f suctioned, %.2f ran off); %d sources opened, %d coagulated, %d "
                "stopped, %d open; control in %.1f s mean; tumour hidden %.1f s",
                m.blood_loss_ml, m.in_field_ml, m.suctioned_ml, m.runoff_ml, m.sources_opened, m.coagulated, m.stopped,
                m.sources_open, m.mean_control_s, m.tumour_hidden_s);
}

std::string metricsLine(const SessionMetrics& m) {
  return printed(320,
                "quality %.1f, safety %.1f, efficiency %.1f: composite %.1f (critical contacts %u for %.2f s, over the "
                "force limits %.2f s, max force %.2f N, tool path %.0f mm, %u cuts)",
                m.quality, m.safety, m.efficiency, m.composite, m.critical_contacts, m.critical_contact_s, m.over_limit_s,
                m.max_force_n, m.path_length_mm, m.cut_activations);
}

}  // namespace microsim::cli
