#pragma once
// The session's metrics (scene/metrics.h) as JSON and as a line of text, for run,
// timing and replay. Main thread.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene/fluid/operating_field.h"
#include "scene/metrics.h"

namespace microsim::cli {

// names: the tissue name of labels 0..kMetricLabels-1 (the per-tissue figures are keyed by them).
// force_from_contact_model: the device rendered no force, so the force metrics are
// those of the force the contact computed (marked so in the JSON).
nlohmann::json metricsJson(const SessionMetrics& m, const std::vector<std::string>& names, bool force_from_contact_model = false);
// The operating field's figures and sources (docs/METRICS.md), and a line of them.
nlohmann::json fieldJson(const FieldMetrics& m, const std::vector<BleedingSource>& sources, const std::string& checksum,
                         const std::vector<std::string>& names, const std::vector<FieldSample>& history = {});
std::string fieldLine(const FieldMetrics& m);
nlohmann::json metricWindowsJson(const std::vector<SessionMetrics>& w, const std::vector<std::string>& names);
std::string metricsLine(const SessionMetrics& m);

}  // namespace microsim::cli
