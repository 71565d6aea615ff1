#pragma once
// What a session's recording says it ran on: the software, the trainee, the scenario,
// tissues, instruments and transfer function (paths and texts), the device and the
// scan. Setup time (main thread); allocates and reads the files it names.
#include <optional>
#include <string>

#include "devices/probe.h"
#include "rt/record/session_file.h"
#include "rt/sim/replay.h"
#include "rt/sim/scenario.h"
#include "rt/sim/simulator.h"
#include "scene/llo.h"

namespace microsim {

// tf: the microscope's transfer function file. A session taken over from a recording
// (branch) keeps that recording's scenario, tissues, instruments and transfer function,
// so that a replay can follow it back, and names it as its origin.
SessionMeta sessionMeta(const SimOptions& o, const Scenario& sc, const std::string& tf, const Probe& probe, const Llo& llo,
                        const std::string& initial_checksum, const BranchPoint* branch);

}  // namespace microsim
