#include "rt/tick_metrics.h"

namespace microsim {

MetricSample metricSampleOf(const TickOutcome& t) noexcept {
  MetricSample m;
  m.time_ns = t.session_ns;
  m.dt_ns = t.in->dt_ns;
  for (int a = 0; a < 3; ++a) m.tool_scene_mm[a] = t.tool_scene_mm[a];
  m.force_n = glm::length(t.device_has_force ? t.force_scene_n : t.contact_force_scene_n);
  m.tissue = t.tissue;
  m.cut_button = t.cut_button;
  m.clutch = t.clutch;
  m.paused = t.paused;
  m.safe = t.safe;
  return m;
}

}  // namespace microsim
