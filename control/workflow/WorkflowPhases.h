#pragma once
// The three workflows of ../shared/method.md as data: each is a sequence of phases that the
// one state machine (control/workflow/WorkflowStateMachine.h) walks through.
//   align    : the search turns the needle onto the path. In free space (away from the
//              patient) with the spatially invariant cross product, `sensing.samples` per
//              reading and only maxStepDeg capping a step; at the entry (Virtual RCM) with
//              params.heuristic, `sensing.fineSamples`, every increment shortened to the
//              excursion bound and followed by a compensating move back onto the entry.
//              A verified alignment ends with a final-size reading (and more steps with such
//              readings while one shows a correction is still worth making) and is the
//              alignment's result; an unverified one hands over to the next phase.
//   entry    : Cartesian moves of the measured tip to the entry, dq = M^-1 (entry - tip).
//              Align/Move's single move is followed by re-approach moves only when the tip it
//              reached misses the entry's acceptance threshold (the excursion bound).
//   insert   : insertion along the measured axis by (target - tip).u, a depth check, at most
//              one correction; refused when the last reading shows more than acceptAngleDeg,
//              or the tip farther from the entry than excursionBoundMm (two standard errors
//              included).
//
//   align-move : align (free space, verified), entry (ONE move, re-approach if it missed), insert
//   virtual-rcm: entry "approach" (until at the entry), align (at the entry, verified),
//                entry "final" (at most 2 moves), insert
//   hybrid     : align "coarse" (free space to coarseToleranceDeg, unverified), entry
//                "approach", align (at the entry, verified), entry "final", insert
#include <string>
#include <vector>

#include "control/workflow/RunTypes.h"

namespace vrcm {

struct WorkflowPhase {
    enum class Kind { Align, Entry, Insert };
    Kind kind = Kind::Insert;
    std::string name;           // progress().phase while the phase runs
    std::string verifyingName;  // ... once its final verification readings have begun
    // Align
    bool freeSpace = false;     // away from the patient (see above); else at the entry
    bool verified = false;      // ends with final-size readings and decides convergence
    double toleranceDeg = 0.0;  // the search's convergence tolerance in this phase
    // Entry
    int maxMoves = 0;           // Cartesian moves at most
    bool alwaysMove = false;    // moves without checking the entry tolerance first
    // Re-approach: moves beyond maxMoves, made only when the measured tip misses the entry's
    // acceptance threshold (excursionBoundMm, see PlacementWorkflow's insert check); once one is
    // made the phase moves on until the tip is within the entry tolerance, as an approach does.
    int reapproachMoves = 0;
    bool finalReadings = false; // the reading after a move uses sensing.finalSamples
    // The readings at the entry ask the tip for this times sensing.fineStdErrMm, the final
    // readings' floor rule stopping there too (Hybrid's approach: sensing.approachFraction; its
    // fine alignment and final check: sensing.finalFraction).
    double tipFraction = 1.0;
};

// A workflow's name for people ("Align/Move", "Virtual RCM", "Hybrid": the planner's choices
// and log, `vrcm table1`'s rows) and one line saying what it does (the planner's tooltip).
std::string workflowLabel(WorkflowKind kind);
std::string workflowHelp(WorkflowKind kind);

// The phases of workflow `kind` with the numbers of `params` (tolerances, move budgets);
// strategyToleranceDeg is the search's own convergence tolerance (its strategy's rule).
std::vector<WorkflowPhase> workflowPhases(WorkflowKind kind, const RunParameters& params,
                                          double strategyToleranceDeg);

}  // namespace vrcm
