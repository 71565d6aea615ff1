#pragma once
// A small SVG histogram plot: period error of the system against the baseline bare
// loop, log-scaled counts. Setup/report time; allocates.
#include <string>

#include "rt/histogram.h"

namespace microsim {

void writePeriodErrorSvg(const std::string& path, const Histogram& system, const Histogram& baseline,
                         const std::string& title);

}  // namespace microsim
