#pragma once
// The options and the row that put a finished run's results in the results database
// (rt/results/results_db.h). Main thread.
#include <CLI/CLI.hpp>
#include <string>

#include "rt/results/results_db.h"
#include "rt/sim/simulator.h"

namespace microsim::cli {

struct ResultsArgs {
  std::string trainee = "anonymous";
  std::string results;  // empty: ResultsDb::defaultPath()
  void add(CLI::App* cmd);
};

// Now, UTC, as ISO 8601 ("2026-12-15T09:30:00Z").
std::string utcNow();

// Opens (and migrates) the database the options name: before a run, so that a bad
// target stops it at once. Throws as ResultsDb::open does.
ResultsDb openResults(const ResultsArgs& a);
// Stores the run's row; returns it with its id.
SessionRow storeSession(ResultsDb& db, const ResultsArgs& a, const SimOptions& o, const SimResult& r,
                        const std::string& started_at);

}  // namespace microsim::cli
