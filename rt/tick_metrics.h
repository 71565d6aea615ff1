#pragma once
// The tick as the session's metrics take it (scene/metrics.h). A device that renders
// no force is measured by the force the contact computed. Haptic (or replay) thread;
// noexcept, no allocation.
#include "rt/tick_outcome.h"
#include "scene/metrics.h"

namespace microsim {

MetricSample metricSampleOf(const TickOutcome& t) noexcept;

}  // namespace microsim
