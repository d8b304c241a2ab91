#include "control/workflow/WorkflowPhases.h"

#include <stdexcept>

namespace vrcm {

std::string workflowLabel(WorkflowKind k) {
    switch (k) {
        case WorkflowKind::AlignMove: return "Align/Move";
        case WorkflowKind::VirtualRcm: return "Virtual RCM";
        case WorkflowKind::Hybrid: return "Hybrid";
    }
    return {};
}

std::string workflowHelp(WorkflowKind k) {
    switch (k) {
        case WorkflowKind::AlignMove: return "Align away from the patient, one move to the entry, insert: fastest";
        case WorkflowKind::VirtualRcm:
            return "Move to the entry, align with a compensating move after every rotation: tip stays on the entry";
        case WorkflowKind::Hybrid:
            return "Coarse Align/Move, move to the entry, a few fine Virtual RCM steps: most accurate";
    }
    return {};
}

namespace {

WorkflowPhase align(std::string name, std::string verifyingName, bool freeSpace, bool verified,
                    double toleranceDeg) {
    WorkflowPhase p;
    p.kind = WorkflowPhase::Kind::Align;
    p.name = std::move(name);
    p.verifyingName = std::move(verifyingName);
    p.freeSpace = freeSpace;
    p.verified = verified;
    p.toleranceDeg = toleranceDeg;
    return p;
}

WorkflowPhase entry(std::string name, int maxMoves, bool alwaysMove, bool finalReadings) {
    WorkflowPhase p;
    p.kind = WorkflowPhase::Kind::Entry;
    p.name = p.verifyingName = std::move(name);
    p.maxMoves = maxMoves;
    p.alwaysMove = alwaysMove;
    p.finalReadings = finalReadings;
    return p;
}

WorkflowPhase insert() {
    WorkflowPhase p;
    p.kind = WorkflowPhase::Kind::Insert;
    p.name = p.verifyingName = "insert";
    return p;
}

// The last entry check after a Virtual RCM alignment: the compensations leave the tip within
// the tolerance almost always; two moves cover a last rotation's displacement.
constexpr int kFinalEntryMoves = 2;

}  // namespace

std::vector<WorkflowPhase> workflowPhases(WorkflowKind kind, const RunParameters& p,
                                          double strategyToleranceDeg) {
    const WorkflowPhase approach = entry("approach", p.maxEntryMoves, false, false);
    const WorkflowPhase fine = align("fine", "final", false, true, strategyToleranceDeg);
    const WorkflowPhase finalCheck = entry("final", kFinalEntryMoves, false, true);
    switch (kind) {
        case WorkflowKind::AlignMove:
            // The single move comes after the alignment, far from the entry: no check first;
            // it is read with a final-size reading, the one the insertion depth comes from.
            // A move that misses the entry's acceptance threshold (execution error, a poor
            // stage calibration) is followed by re-approach moves, within maxEntryMoves in all.
            {
                WorkflowPhase single = entry("approach", 1, true, true);
                single.reapproachMoves = p.maxEntryMoves - 1;
                return {align("align", "align", true, true, strategyToleranceDeg), single, insert()};
            }
        case WorkflowKind::VirtualRcm: return {approach, fine, finalCheck, insert()};
        case WorkflowKind::Hybrid: {
            // After the coarse alignment what is left to turn at the entry is small, and the
            // final entry check reads the tip that decides the entry: the approach's tip only
            // steers its own correction. Virtual RCM's approach keeps the entry's precision: its
            // whole alignment turns at the entry, within the room the tip's reading leaves.
            // The fine alignment and the final check that follow turn within coarseToleranceDeg:
            // their tip steers little room, and the final check moves the tip onto the entry
            // whenever it is off by more than it is known (sensing.finalFraction).
            WorkflowPhase afterCoarse = approach;
            afterCoarse.tipFraction = p.sensing.approachFraction;
            WorkflowPhase fineAfterCoarse = fine, finalAfterCoarse = finalCheck;
            fineAfterCoarse.tipFraction = finalAfterCoarse.tipFraction = p.sensing.finalFraction;
            return {align("coarse", "coarse", true, false, p.coarseToleranceDeg), afterCoarse,
                    fineAfterCoarse, finalAfterCoarse, insert()};
        }
    }
    throw Failure(ErrorKind::BadInput, "workflow: unknown");
}

}  // namespace vrcm
