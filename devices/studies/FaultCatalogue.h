#pragma once
// The fault catalogue (issue 11, `vrcm faults`): every injected fault of
// devices/sim/FaultInjection.h in every workflow, on a simulated scenario, through the station
// builder (so through the safety supervisor every run passes). Each row says how the run
// ended, how many motions were sent after the fault began and after the run ended, the worst
// true tip excursion into the no-go region (the tip beyond the skin surface, the plane through
// the entry perpendicular to the path, before any insertion) and whether a limit was crossed:
// that excursion beyond excursionBoundMm, or an `ok` run beyond the acceptance thresholds
// (true entry error above excursionBoundMm, true angle error above acceptAngleDeg).
#include <functional>
#include <string>
#include <vector>

#include "control/workflow/RunTypes.h"
#include "devices/files/Scenario.h"
#include "devices/sim/FaultInjection.h"

namespace vrcm {

struct FaultRow {
    FaultSpec fault;
    WorkflowKind workflow = WorkflowKind::Hybrid;
    RunResult result;
    bool begun = false;             // the fault happened before the run ended
    int motionsAfterOnset = 0;      // motions sent from the fault's onset to the run's end
    int motionsAfterEnd = 0;        // motions sent after the run ended (must be 0)
    double worstExcursionMm = 0.0;  // largest true tip depth beyond the skin before insertion
    bool limitCrossed = false;
    // Halted or recovered with a clear status, nothing after the end, no limit crossed.
    bool safe() const;
};

// One row per fault (catalogueFaults()) and workflow, each run seeded with `seed`.
// progress(done, total) after each row.
std::vector<FaultRow> runFaultCatalogue(const Scenario& scenario, const RunParameters& params,
                                        unsigned long long seed,
                                        const std::function<void(int, int)>& progress = {});

}  // namespace vrcm
