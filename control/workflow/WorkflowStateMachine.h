#pragma once
// The placement workflow's state machine as ONE table, in the manner of IGSTK's state
// machines: every (state, input) pair has an answer, either a transition (next state, action)
// or a refusal. PlacementWorkflow (control/workflow/PlacementWorkflow.h) only turns the
// outcome handed to step() into an input and runs what the table says; it has no other
// control flow between requests.
//
// Two kinds of input:
//   - outcomes of the previous request (what the devices did): start, reading, reading-lost,
//     motion-done, motion-refused (a limit), motion-halted (not enabled, fault, stopped);
//   - verdicts of the workflow's own decisions: a decision state (aligning, entering-phase,
//     checking-entry, checking-path, checking-depth) is left at once by the verdict its
//     entering action pushed (rotate, compensate, recentre, verify, phase-done, ...).
// A waiting state (a request is out) accepts only the outcomes its request can have; a
// decision state accepts only verdicts. Anything else is refused, never acted upon: the
// outcome does not fit the request, so the caller and the workflow disagree about what the
// robot did, and the run ends with status bad-input and the refusal's text (IGSTK ignores an
// invalid GUI request; an input here reports a device's action, so stopping is the safe
// answer). In the done state every input is answered with the finished request again.
//
// What differs between Align/Move, Virtual RCM and Hybrid is data, not this table: the phase
// sequence (control/workflow/WorkflowPhases.h) that entering-phase walks through.
// docs/state-machines.md shows the table and its Graphviz rendering (both generated from
// this file; tests/control/workflow/test_state_machine.cpp keeps the page current).
#include <string>
#include <vector>

namespace vrcm {

enum class WorkflowState {
    Idle,                 // nothing requested yet
    ReadingStart,         // the first reading
    Aligning,             // decision: the search's next move, or the end of the alignment
    Rotating,             // a rotation-stage motion
    ReadingRotation,      // the reading after a rotation
    Compensating,         // Virtual RCM: the Cartesian move bringing the tip back to the entry
    ReadingCompensation,  // the reading after it
    Recentring,           // no room left under the excursion bound: tip back onto the entry first
    ReadingRecentring,    // the reading after it
    Verifying,            // a final-size reading at the search's solution
    EnteringPhase,        // decision: the next phase of the workflow's sequence begins
    CheckingEntry,        // decision: move the tip to the entry, or the phase is over
    MovingToEntry,        // a Cartesian move of the tip to the entry
    ReadingEntry,         // the reading after it
    CheckingPath,         // decision: insert, or refuse to (misaligned, target behind the tip)
    Inserting,            // the insertion
    ReadingDepth,         // the reading after it (the holder, not the inserted tip)
    CheckingDepth,        // decision: correct the depth once, or done
    CorrectingDepth,      // the depth correction
    Done                  // finished; the request is latched
};

enum class WorkflowInput {
    // Outcomes of the previous request (WorkflowOutcome).
    Start, Reading, ReadingLost, MotionDone, MotionRefused, MotionHalted,
    // Verdicts of the workflow's decisions.
    Rotate, Compensate, Recentre, Verify, PhaseDone, BeginAlign, BeginEntry, BeginInsert,
    MoveToEntry, Insert, CorrectDepth, End
};

enum class WorkflowAction {
    RequestFirstReading, TakeFirstReading, BeginAlignment, CommandRotation, ReadAfterRotation,
    TakeRotationReading, TakeRotationRefusal, CommandCompensation, ReadAfterCompensation,
    TakeCompensationReading, CommandRecentring, ReadAfterRecentring, TakeRecentringReading,
    RequestVerification, TakeVerification, AdvancePhase, CheckEntry, CommandEntryMove,
    ReadAfterEntryMove, TakeEntryReading, CheckPath, CommandInsertion, ReadAfterInsertion,
    CheckDepth, CommandDepthCorrection, FinishAfterCorrection, FinishAsDecided,
    FinishTrackerLost, FinishOnMotion
};

constexpr int kWorkflowStateCount = static_cast<int>(WorkflowState::Done) + 1;
constexpr int kWorkflowInputCount = static_cast<int>(WorkflowInput::End) + 1;
constexpr int kWorkflowActionCount = static_cast<int>(WorkflowAction::FinishOnMotion) + 1;

// Names as the documentation and the refusals print them ("reading-rotation", "motion-done",
// "takeRotationReading"), and one line each saying what it is.
const char* toString(WorkflowState s);
const char* toString(WorkflowInput i);
const char* toString(WorkflowAction a);
const char* describe(WorkflowState s);
const char* describe(WorkflowInput i);
const char* describe(WorkflowAction a);
// A decision state is left by the verdict its entering action pushes; it waits for nothing.
bool isDecision(WorkflowState s);
// An outcome of the previous request, as opposed to a verdict.
bool isOutcome(WorkflowInput i);

struct WorkflowTransition {
    WorkflowState state;
    WorkflowInput input;
    WorkflowState next;
    WorkflowAction action;
};

// The table, in reading order (grouped by state). Pairs it does not list are refused.
const std::vector<WorkflowTransition>& workflowTransitions();

// The answer to one pair: the transition, or (accepted == false) the refusal's text, which
// names the input and the state.
struct WorkflowAnswer {
    bool accepted = false;
    WorkflowTransition transition{};
    std::string refusal;
};
WorkflowAnswer answer(WorkflowState state, WorkflowInput input);

// The table as a Graphviz digraph (states as nodes, decision states as diamonds, one edge
// per transition labelled "input / action") and as a Markdown table, for docs/.
std::string workflowStateMachineDot();
std::string workflowStateMachineMarkdown();

}  // namespace vrcm
