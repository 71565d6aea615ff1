#pragma once
// What `microsim timing` reports of the haptic period error, the system against the
// bare-loop baseline measured in the same run: a summary table (p50, p99, p99.9, max
// and ticks over 1 ms) and an SVG with the percentile distribution, as HdrHistogram
// draws latency (period error against percentile on a log scale, to 99.999 % and the
// max), above a histogram with labelled, ticked axes. Report time; allocates.
#include <string>

#include "rt/histogram.h"

namespace microsim {

// The table, one row each for the system and the baseline, and their p99.9 ratio.
std::string periodErrorSummary(const Histogram& system, const Histogram& baseline);

// Throws std::runtime_error when the file cannot be written.
void writePeriodErrorSvg(const std::string& path, const Histogram& system, const Histogram& baseline,
                         const std::string& title);

}  // namespace microsim
