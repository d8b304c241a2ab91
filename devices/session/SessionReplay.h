#pragma once
// Replaying a session log (devices/session/SessionLog.h) against today's controller.
//
// replayDecisions: the workflow stepper (control/workflow/Workflow.h) is rebuilt from the log's
// plan, calibrations and parameters and fed, in log order, exactly the outcomes the recorded
// session fed it: the first start, then each recorded reading (the averaged pose and its
// standard errors, bit for bit) or motion outcome (completed, refused with its reason,
// stopped). After each, the request it returns is compared with the recorded decision: same
// kind, same increments (within `tolerance`, absolute plus relative, 1e-9 by default: a
// rearranged sum is the same decision, a changed step law is not), same reading sizes, same
// finish status and convergence. The first difference is the divergence; nothing after it is
// compared (the recorded outcomes answered the recorded requests, not the new ones). A run
// that an operator stopped simply has no decision after the stop. No device is touched: this
// is how a controller change is checked against runs on the real robot.
//
// whatIf: a recorded SIMULATED run (the log holds the scenario) is run again in the in-process
// simulator from the scenario's start, with the recorded seed, plan, calibration source and
// parameters (the re-run) and with the changes applied (the what-if), through the station
// builder; both results are returned beside the recorded one.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"
#include "control/workflow/Workflow.h"
#include "devices/session/SessionLog.h"

namespace vrcm {

// "rotate d_alpha 1.25 deg, d_beta -0.5 deg", "read 8 samples (min 3)", "finish ok (converged)".
std::string describeRequest(const WorkflowRequest& q);
// Equal as decisions (see above); `what` names the first field that differs.
bool sameDecision(const WorkflowRequest& a, const WorkflowRequest& b, double tolerance, std::string* what = nullptr);

struct ReplayDivergence {
    int event = 0;            // the recorded decision's event index (its "seq", 0-based line)
    int decision = 0;         // its decision number
    std::string phase;        // the recorded phase
    std::string actualPhase;  // the phase today's controller is in
    WorkflowRequest expected, actual;
    std::string field;        // what differs
};

struct ReplayReport {
    int decisions = 0;  // decisions in the log
    int checked = 0;    // decisions compared (all of them unless there is a divergence)
    std::optional<ReplayDivergence> divergence;
    bool truncated = false;          // the log ends early (a crash); what it holds was checked
    std::vector<std::string> notes;  // e.g. recorded parameters today's controller lacks
    bool identical() const { return !divergence; }
};

// BadInput when the log lacks what a replay needs (plan, parameters, calibrations before the
// first decision), when the controller refuses the recorded parameters, or when a decision has
// no outcome before it.
Result<ReplayReport> replayDecisions(const SessionLog& log, double tolerance = 1e-9);

struct WhatIfReport {
    RunResult recorded;
    RunResult rerun;              // recorded settings, today's controller and simulator
    RunResult whatIf;             // the changes applied
    RunParameters recordedParams, whatIfParams;
    std::string calibration;      // the calibration source both runs used
    unsigned long long seed = 0;
    std::vector<std::pair<std::string, std::string>> changes;
    std::vector<std::string> notes;
};

// `changes`: KEY=VALUE pairs. Keys: workflow, strategy, heuristic, insert (true|false), seed,
// calibration (simulate|ideal|recorded), and every `--param` key (runParameterInfo()).
// BadInput for a log of real devices (no scenario), an unknown key or an unusable value.
Result<WhatIfReport> whatIf(const SessionLog& log, const std::vector<std::pair<std::string, std::string>>& changes);

}  // namespace vrcm
