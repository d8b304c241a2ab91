#include "control/workflow/WorkflowStateMachine.h"

#include <algorithm>
#include <array>
#include <sstream>

namespace vrcm {

namespace {

struct Names {
    const char* name;
    const char* what;
};

constexpr std::array<Names, kWorkflowStateCount> kStates{{
    {"idle", "nothing requested yet"},
    {"reading-start", "waiting for the first reading"},
    {"aligning", "deciding the search's next move or the end of the alignment"},
    {"rotating", "waiting for a rotation-stage motion"},
    {"reading-rotation", "waiting for the reading after a rotation"},
    {"compensating", "waiting for the compensating move back onto the entry"},
    {"reading-compensation", "waiting for the reading after the compensating move"},
    {"recentring", "waiting for the move that brings the tip back before rotating on"},
    {"reading-recentring", "waiting for the reading after that move"},
    {"verifying", "waiting for a final-size reading at the search's solution"},
    {"entering-phase", "beginning the next phase of the workflow"},
    {"checking-entry", "deciding whether the tip must move to the entry"},
    {"moving-to-entry", "waiting for a Cartesian move of the tip to the entry"},
    {"reading-entry", "waiting for the reading after the move to the entry"},
    {"checking-path", "deciding whether the needle may be inserted"},
    {"inserting", "waiting for the insertion"},
    {"reading-depth", "waiting for the reading after the insertion"},
    {"checking-depth", "deciding whether the depth needs its one correction"},
    {"correcting-depth", "waiting for the depth correction"},
    {"done", "finished"},
}};

constexpr std::array<Names, kWorkflowInputCount> kInputs{{
    {"start", "the run starts"},
    {"reading", "an averaged tracker reading"},
    {"reading-lost", "no OK tracker sample within the timeout"},
    {"motion-done", "the motion completed"},
    {"motion-refused", "the motion was refused at a limit"},
    {"motion-halted", "the motion was refused (not enabled, fault) or stopped"},
    {"rotate", "verdict: rotate by the search's (safe) increment"},
    {"compensate", "verdict: the rotation moved the tip off the entry; move it back"},
    {"recentre", "verdict: no room under the excursion bound; tip back onto the entry first"},
    {"verify", "verdict: the search is done; confirm with a final-size reading"},
    {"phase-done", "verdict: this phase is over"},
    {"begin-align", "verdict: the new phase is an alignment"},
    {"begin-entry", "verdict: the new phase moves the tip to the entry"},
    {"begin-insert", "verdict: the new phase is the insertion"},
    {"move-to-entry", "verdict: the tip is off the entry; move it there"},
    {"insert", "verdict: aligned; insert to the planned depth"},
    {"correct-depth", "verdict: the depth is off by more than its tolerance; correct it"},
    {"end", "verdict: the run ends (status and reason decided)"},
}};

constexpr std::array<Names, kWorkflowActionCount> kActions{{
    {"requestFirstReading", "read the tracker with the first phase's sample size"},
    {"takeFirstReading", "keep the reading; begin the first phase"},
    {"beginAlignment", "evaluate; start the search (or resume it in the new phase); decide"},
    {"commandRotation", "remember the tip; command the rotation"},
    {"readAfterRotation", "add the increment; read"},
    {"takeRotationReading", "update the excursion levers; compensate if off the entry, else judge the trial and decide"},
    {"takeRotationRefusal", "hand the refusal to the search (three in a row end the run: limit); decide"},
    {"commandCompensation", "command the move back onto the entry"},
    {"readAfterCompensation", "read"},
    {"takeCompensationReading", "average the orientation with the reading before; judge the trial; decide"},
    {"commandRecentring", "command the move back onto the entry"},
    {"readAfterRecentring", "read"},
    {"takeRecentringReading", "average the orientation with the reading before; re-evaluate; decide"},
    {"requestVerification", "read with the final sample size"},
    {"takeVerification", "re-evaluate the solution with the final reading; decide"},
    {"advancePhase", "go to the next phase of the sequence; say which kind it is"},
    {"checkEntry", "decide whether the tip must move to the entry"},
    {"commandEntryMove", "command the Cartesian move to the entry"},
    {"readAfterEntryMove", "read (the phase says with which sample size)"},
    {"takeEntryReading", "keep and evaluate the reading; decide whether to move again"},
    {"checkPath", "alignment over: refuse a misaligned needle or a target behind the tip, else insert"},
    {"commandInsertion", "command the insertion along the measured axis"},
    {"readAfterInsertion", "add the depth; read"},
    {"checkDepth", "decide whether the depth needs its one correction"},
    {"commandDepthCorrection", "command the depth correction"},
    {"finishAfterCorrection", "add the depth; finish"},
    {"finishAsDecided", "finish with the decided status and reason"},
    {"finishTrackerLost", "finish: tracker-lost"},
    {"finishOnMotion", "finish with the motion's status (limit, not-enabled, fault, stopped)"},
}};

using S = WorkflowState;
using I = WorkflowInput;
using A = WorkflowAction;

// The table, grouped by state once built.
std::vector<WorkflowTransition> buildTable() {
    std::vector<WorkflowTransition> t = {
        // state                 input             next                    action
        {S::Idle,                I::Start,         S::ReadingStart,        A::RequestFirstReading},
        {S::ReadingStart,        I::Reading,       S::EnteringPhase,       A::TakeFirstReading},

        {S::Aligning,            I::Rotate,        S::Rotating,            A::CommandRotation},
        {S::Aligning,            I::Compensate,    S::Compensating,        A::CommandCompensation},
        {S::Aligning,            I::Recentre,      S::Recentring,          A::CommandRecentring},
        {S::Aligning,            I::Verify,        S::Verifying,           A::RequestVerification},
        {S::Aligning,            I::PhaseDone,     S::EnteringPhase,       A::AdvancePhase},
        {S::Aligning,            I::End,           S::Done,                A::FinishAsDecided},

        {S::Rotating,            I::MotionDone,    S::ReadingRotation,     A::ReadAfterRotation},
        {S::Rotating,            I::MotionRefused, S::Aligning,            A::TakeRotationRefusal},
        {S::ReadingRotation,     I::Reading,       S::Aligning,            A::TakeRotationReading},
        {S::Compensating,        I::MotionDone,    S::ReadingCompensation, A::ReadAfterCompensation},
        {S::ReadingCompensation, I::Reading,       S::Aligning,            A::TakeCompensationReading},
        {S::Recentring,          I::MotionDone,    S::ReadingRecentring,   A::ReadAfterRecentring},
        {S::ReadingRecentring,   I::Reading,       S::Aligning,            A::TakeRecentringReading},
        {S::Verifying,           I::Reading,       S::Aligning,            A::TakeVerification},

        {S::EnteringPhase,       I::BeginAlign,    S::Aligning,            A::BeginAlignment},
        {S::EnteringPhase,       I::BeginEntry,    S::CheckingEntry,       A::CheckEntry},
        {S::EnteringPhase,       I::BeginInsert,   S::CheckingPath,        A::CheckPath},

        {S::CheckingEntry,       I::MoveToEntry,   S::MovingToEntry,       A::CommandEntryMove},
        {S::CheckingEntry,       I::PhaseDone,     S::EnteringPhase,       A::AdvancePhase},
        {S::MovingToEntry,       I::MotionDone,    S::ReadingEntry,        A::ReadAfterEntryMove},
        {S::ReadingEntry,        I::Reading,       S::CheckingEntry,       A::TakeEntryReading},

        {S::CheckingPath,        I::Insert,        S::Inserting,           A::CommandInsertion},
        {S::CheckingPath,        I::End,           S::Done,                A::FinishAsDecided},
        {S::Inserting,           I::MotionDone,    S::ReadingDepth,        A::ReadAfterInsertion},
        {S::ReadingDepth,        I::Reading,       S::CheckingDepth,       A::CheckDepth},
        {S::CheckingDepth,       I::CorrectDepth,  S::CorrectingDepth,     A::CommandDepthCorrection},
        {S::CheckingDepth,       I::End,           S::Done,                A::FinishAsDecided},
        {S::CorrectingDepth,     I::MotionDone,    S::Done,                A::FinishAfterCorrection},
    };
    // Every reading may be lost and every motion refused or halted: the run ends with that
    // status (a refused rotation is first handed to the search, above).
    for (S s : {S::ReadingStart, S::ReadingRotation, S::ReadingCompensation, S::ReadingRecentring,
                S::Verifying, S::ReadingEntry, S::ReadingDepth})
        t.push_back({s, I::ReadingLost, S::Done, A::FinishTrackerLost});
    for (S s : {S::Rotating, S::Compensating, S::Recentring, S::MovingToEntry, S::Inserting,
                S::CorrectingDepth}) {
        if (s != S::Rotating) t.push_back({s, I::MotionRefused, S::Done, A::FinishOnMotion});
        t.push_back({s, I::MotionHalted, S::Done, A::FinishOnMotion});
    }
    std::stable_sort(t.begin(), t.end(), [](const WorkflowTransition& a, const WorkflowTransition& b) {
        return a.state < b.state;
    });
    return t;
}

// (state, input) -> index into the table, -1 when refused.
struct Index {
    std::vector<WorkflowTransition> table = buildTable();
    std::array<std::array<int, kWorkflowInputCount>, kWorkflowStateCount> at{};
    Index() {
        for (auto& row : at) row.fill(-1);
        for (std::size_t k = 0; k < table.size(); ++k)
            at[static_cast<std::size_t>(table[k].state)][static_cast<std::size_t>(table[k].input)] =
                static_cast<int>(k);
    }
};

const Index& index() {
    static const Index i;
    return i;
}

std::string escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        o += c;
    }
    return o;
}

}  // namespace

const char* toString(WorkflowState s) { return kStates[static_cast<std::size_t>(s)].name; }
const char* toString(WorkflowInput i) { return kInputs[static_cast<std::size_t>(i)].name; }
const char* toString(WorkflowAction a) { return kActions[static_cast<std::size_t>(a)].name; }
const char* describe(WorkflowState s) { return kStates[static_cast<std::size_t>(s)].what; }
const char* describe(WorkflowInput i) { return kInputs[static_cast<std::size_t>(i)].what; }
const char* describe(WorkflowAction a) { return kActions[static_cast<std::size_t>(a)].what; }

bool isDecision(WorkflowState s) {
    return s == S::Aligning || s == S::EnteringPhase || s == S::CheckingEntry ||
           s == S::CheckingPath || s == S::CheckingDepth;
}

bool isOutcome(WorkflowInput i) { return static_cast<int>(i) <= static_cast<int>(I::MotionHalted); }

const std::vector<WorkflowTransition>& workflowTransitions() { return index().table; }

WorkflowAnswer answer(WorkflowState state, WorkflowInput input) {
    WorkflowAnswer a;
    const int k = index().at[static_cast<std::size_t>(state)][static_cast<std::size_t>(input)];
    if (k >= 0) {
        a.accepted = true;
        a.transition = index().table[static_cast<std::size_t>(k)];
        return a;
    }
    std::string why;
    if (state == S::Done)
        why = "the run has finished";
    else if (isDecision(state) || !isOutcome(input))
        why = "a verdict is not an outcome of a request and only fits its decision state";
    else
        why = "it is not an outcome of the request that is out";
    a.refusal = std::string("workflow refused input '") + toString(input) + "' (" + describe(input) +
                ") in state '" + toString(state) + "' (" + describe(state) + "): " + why;
    return a;
}

std::string workflowStateMachineDot() {
    std::ostringstream os;
    os << "digraph placement_workflow {\n"
       << "  rankdir=TB;\n"
       << "  node [shape=box, style=rounded, fontname=\"Helvetica\", fontsize=10];\n"
       << "  edge [fontname=\"Helvetica\", fontsize=8];\n";
    for (int s = 0; s < kWorkflowStateCount; ++s) {
        const S st = static_cast<S>(s);
        os << "  \"" << toString(st) << "\"";
        if (isDecision(st)) os << " [shape=diamond, style=\"\"]";
        if (st == S::Done) os << " [shape=doublecircle, style=\"\"]";
        os << ";\n";
    }
    for (const WorkflowTransition& t : workflowTransitions())
        os << "  \"" << toString(t.state) << "\" -> \"" << toString(t.next) << "\" [label=\""
           << escape(std::string(toString(t.input)) + " / " + toString(t.action)) << "\"];\n";
    os << "}\n";
    return os.str();
}

std::string workflowStateMachineMarkdown() {
    std::ostringstream os;
    os << "| state | input | next state | action |\n|---|---|---|---|\n";
    for (const WorkflowTransition& t : workflowTransitions())
        os << "| `" << toString(t.state) << "` | `" << toString(t.input) << "` | `"
           << toString(t.next) << "` | `" << toString(t.action) << "`: " << describe(t.action)
           << " |\n";
    return os.str();
}

}  // namespace vrcm
