#pragma once
// What an instructor reads from a trainee's sessions: each metric against the expert
// reference set (the sessions of trainees marked as experts, never the trainee's own),
// as a percentile, and learning curves per metric drawn as SVG. Report time, main
// thread; allocates.
#include <string>
#include <vector>

#include "rt/results/results_db.h"

namespace microsim {

struct Metric {
  const char* name;           // as in results --json
  const char* label;          // for people
  bool higher_is_better;
  double (*value)(const SessionRow&);
};
// Tumour removed (%), healthy tissue removed (mm³), safety, efficiency, time over the
// force limits, contacts with critical structures, tool-tip path, score.
const std::vector<Metric>& sessionMetrics();

// The reference for `trainee`: every session of an expert other than the trainee.
std::vector<SessionRow> referenceFor(const std::vector<SessionRow>& all, const std::vector<std::string>& experts,
                                     const std::string& trainee);

// The share of the reference (0..100) that `value` does at least as well as, on the
// metric's own sense (lower healthy tissue removed is better). -1: no reference.
double percentileAgainst(const Metric& m, double value, const std::vector<SessionRow>& reference);

// One panel per metric: the trainee's sessions in order, over the reference's median
// and 10th-90th percentile band. Throws std::runtime_error when it cannot write.
void writeLearningCurvesSvg(const std::string& path, const std::string& trainee, const std::vector<SessionRow>& sessions,
                            const std::vector<SessionRow>& reference);

}  // namespace microsim
