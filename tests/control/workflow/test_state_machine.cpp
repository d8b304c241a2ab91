// The placement workflow's state machine: the table answers every (state, input) pair, each
// waiting state accepts exactly the outcomes of its request, every state is reachable and
// can end, refused inputs are never acted upon, the three workflows differ by their phase
// sequence only, and docs/state-machines.md shows the table as the code has it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "control/workflow/PlacementWorkflow.h"
#include "control/workflow/WorkflowStateMachine.h"
#include "tests/control/workflow/test_workflow_model.h"

using namespace vrcm;
using namespace vrcm::test;

namespace {

using S = WorkflowState;
using I = WorkflowInput;

std::vector<S> allStates() {
    std::vector<S> v;
    for (int s = 0; s < kWorkflowStateCount; ++s) v.push_back(static_cast<S>(s));
    return v;
}
std::vector<I> allInputs() {
    std::vector<I> v;
    for (int i = 0; i < kWorkflowInputCount; ++i) v.push_back(static_cast<I>(i));
    return v;
}

bool isReadingState(S s) {
    return s == S::ReadingStart || s == S::ReadingRotation || s == S::ReadingCompensation ||
           s == S::ReadingRecentring || s == S::Verifying || s == S::ReadingEntry ||
           s == S::ReadingDepth;
}
bool isMotionState(S s) {
    return s == S::Rotating || s == S::Compensating || s == S::Recentring ||
           s == S::MovingToEntry || s == S::Inserting || s == S::CorrectingDepth;
}

// The inputs each state must accept, from what it waits for.
std::set<I> expectedInputs(S s) {
    if (s == S::Idle) return {I::Start};
    if (s == S::Done) return {};
    if (isReadingState(s)) return {I::Reading, I::ReadingLost};
    if (isMotionState(s)) return {I::MotionDone, I::MotionRefused, I::MotionHalted};
    switch (s) {
        case S::Aligning:
            return {I::Rotate, I::Compensate, I::Recentre, I::Verify, I::PhaseDone, I::End};
        case S::EnteringPhase: return {I::BeginAlign, I::BeginEntry, I::BeginInsert};
        case S::CheckingEntry: return {I::MoveToEntry, I::PhaseDone};
        case S::CheckingPath: return {I::Insert, I::End};
        case S::CheckingDepth: return {I::CorrectDepth, I::End};
        default: break;
    }
    ADD_FAILURE() << "state " << toString(s) << " is neither waiting nor deciding";
    return {};
}

Plan simplePlan(ModelRobot& w) {
    std::mt19937_64 rng(3);
    Plan plan;
    randomGeometry(rng, w, plan, 10.0, 30.0);
    return plan;
}

std::string readFile(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

}  // namespace

TEST(WorkflowStateMachine, EveryStateInputPairHasAnAnswer) {
    for (S s : allStates()) {
        for (I i : allInputs()) {
            const WorkflowAnswer a = answer(s, i);
            if (a.accepted) {
                EXPECT_EQ(a.transition.state, s);
                EXPECT_EQ(a.transition.input, i);
                EXPECT_TRUE(a.refusal.empty());
            } else {
                // A refusal says which input in which state, in words.
                EXPECT_NE(a.refusal.find(std::string("'") + toString(i) + "'"), std::string::npos) << a.refusal;
                EXPECT_NE(a.refusal.find(std::string("'") + toString(s) + "'"), std::string::npos) << a.refusal;
            }
        }
    }
}

TEST(WorkflowStateMachine, EachStateAcceptsExactlyWhatItWaitsFor) {
    for (S s : allStates()) {
        std::set<I> accepted;
        for (I i : allInputs())
            if (answer(s, i).accepted) accepted.insert(i);
        EXPECT_EQ(accepted, expectedInputs(s)) << "state " << toString(s);
        // Decision states take verdicts only, waiting states outcomes only.
        for (I i : accepted) EXPECT_EQ(isOutcome(i), !isDecision(s)) << toString(s) << " / " << toString(i);
    }
}

TEST(WorkflowStateMachine, TableHasNoDuplicatesAndUsesEveryNameOnce) {
    std::set<std::pair<int, int>> pairs;
    std::set<int> actions, inputs;
    for (const WorkflowTransition& t : workflowTransitions()) {
        EXPECT_TRUE(pairs.insert({int(t.state), int(t.input)}).second)
            << "duplicate row " << toString(t.state) << " / " << toString(t.input);
        actions.insert(int(t.action));
        inputs.insert(int(t.input));
        // Every transition that ends the run ends in a finishing action, and only those.
        const std::string name = toString(t.action);
        EXPECT_EQ(t.next == S::Done, name.rfind("finish", 0) == 0) << name;
    }
    EXPECT_EQ(int(actions.size()), kWorkflowActionCount) << "an action no transition uses";
    EXPECT_EQ(int(inputs.size()), kWorkflowInputCount) << "an input no state accepts";
    std::set<std::string> names;
    for (S s : allStates()) EXPECT_TRUE(names.insert(toString(s)).second) << toString(s);
    for (I i : allInputs()) EXPECT_TRUE(names.insert(toString(i)).second) << toString(i);
    for (int a = 0; a < kWorkflowActionCount; ++a) {
        EXPECT_TRUE(names.insert(toString(WorkflowAction(a))).second);
        EXPECT_GT(std::string(describe(WorkflowAction(a))).size(), 3u);
    }
    EXPECT_STREQ(toString(WorkflowAction::RequestFirstReading), "requestFirstReading");
    EXPECT_STREQ(toString(WorkflowAction::FinishOnMotion), "finishOnMotion");
    EXPECT_STREQ(toString(S::Done), "done");
    EXPECT_STREQ(toString(I::End), "end");
}

TEST(WorkflowStateMachine, EveryStateIsReachableAndCanEnd) {
    std::set<S> reached{S::Idle};
    for (bool grew = true; grew;) {
        grew = false;
        for (const WorkflowTransition& t : workflowTransitions())
            if (reached.count(t.state) && reached.insert(t.next).second) grew = true;
    }
    EXPECT_EQ(int(reached.size()), kWorkflowStateCount);
    std::set<S> ending{S::Done};
    for (bool grew = true; grew;) {
        grew = false;
        for (const WorkflowTransition& t : workflowTransitions())
            if (ending.count(t.next) && ending.insert(t.state).second) grew = true;
    }
    EXPECT_EQ(int(ending.size()), kWorkflowStateCount);
}

TEST(WorkflowStateMachine, ARefusedInputIsAnsweredAndNotActedUpon) {
    ModelRobot w;
    const Plan plan = simplePlan(w);
    {
        PlacementWorkflow wf(plan, w.idealKnowledge(), RunParameters{});
        const WorkflowRequest q = wf.step(WorkflowOutcome::of(MotionOutcome::Completed));
        EXPECT_EQ(q.kind, RequestKind::Finished);
        EXPECT_EQ(q.status, RunStatus::BadInput);
        EXPECT_NE(q.message.find("'motion-done'"), std::string::npos) << q.message;
        EXPECT_NE(q.message.find("'idle'"), std::string::npos) << q.message;
        EXPECT_EQ(wf.state(), S::Done);
        EXPECT_EQ(wf.progress().steps.readings, 0);
        // Latched: the same answer again.
        EXPECT_EQ(wf.step(WorkflowOutcome::start()).message, q.message);
    }
    {
        // A reading while a rotation is out: nothing of the reading is used.
        RunParameters p;
        p.workflow = WorkflowKind::AlignMove;
        PlacementWorkflow wf(plan, w.idealKnowledge(), p);
        WorkflowRequest q = wf.step(WorkflowOutcome::start());
        ASSERT_EQ(q.kind, RequestKind::ReadTracker);
        q = wf.step(WorkflowOutcome::of(averagedReading(w, 1)));
        ASSERT_EQ(q.kind, RequestKind::Rotate);
        EXPECT_EQ(wf.state(), S::Rotating);
        const WorkflowProgress before = wf.progress();
        q = wf.step(WorkflowOutcome::of(averagedReading(w, 1)));
        EXPECT_EQ(q.status, RunStatus::BadInput);
        EXPECT_NE(q.message.find("'rotating'"), std::string::npos) << q.message;
        const WorkflowProgress after = wf.progress();
        EXPECT_EQ(after.steps.readings, before.steps.readings);
        EXPECT_EQ(after.alphaCommandedDeg, before.alphaCommandedDeg);
        EXPECT_EQ(after.betaCommandedDeg, before.betaCommandedDeg);
        EXPECT_EQ(after.heuristicValue, before.heuristicValue);
    }
    {
        // Start twice.
        PlacementWorkflow wf(plan, w.idealKnowledge(), RunParameters{});
        ASSERT_EQ(wf.step(WorkflowOutcome::start()).kind, RequestKind::ReadTracker);
        const WorkflowRequest q = wf.step(WorkflowOutcome::start());
        EXPECT_EQ(q.status, RunStatus::BadInput);
        EXPECT_NE(q.message.find("'start'"), std::string::npos) << q.message;
    }
}

TEST(WorkflowStateMachine, BetweenStepsTheMachineWaitsForTheRequestItIssued) {
    for (WorkflowKind wk : allWorkflows()) {
        ModelRobot w;
        const Plan plan = simplePlan(w);
        RunParameters p;
        p.workflow = wk;
        // Noise-free, the jacobian strategy's coarse solve lands on the path and Hybrid's fine
        // phase has nothing to rotate (no compensation): the adaptive search visits every state.
        if (wk == WorkflowKind::Hybrid) p.strategy = StrategyName("adaptive");
        PlacementWorkflow wf(plan, w.idealKnowledge(), p);
        std::set<S> visited;
        std::vector<std::string> phases;
        WorkflowRequest q = wf.step(WorkflowOutcome::start());
        for (int n = 0; n < 10000 && q.kind != RequestKind::Finished; ++n) {
            const S s = wf.state();
            visited.insert(s);
            EXPECT_FALSE(isDecision(s)) << toString(s);
            EXPECT_EQ(isReadingState(s), q.kind == RequestKind::ReadTracker) << toString(s);
            EXPECT_EQ(isMotionState(s), q.kind != RequestKind::ReadTracker) << toString(s);
            const std::string ph = wf.progress().phase;
            if (phases.empty() || phases.back() != ph) phases.push_back(ph);
            const WorkflowOutcome o = answerExactly(w, q);
            q = wf.step(o);
        }
        ASSERT_EQ(q.status, RunStatus::Ok) << q.message;
        EXPECT_EQ(wf.state(), S::Done);
        EXPECT_EQ(wf.progress().phase, "done");
        // The phases shown follow the workflow's sequence (a phase that needs no request,
        // such as an entry check that finds the tip on the entry, is not seen).
        std::vector<std::string> expected;
        for (const WorkflowPhase& ph : wf.phases()) {
            expected.push_back(ph.name);
            if (ph.verifyingName != ph.name) expected.push_back(ph.verifyingName);
        }
        std::size_t k = 0;
        for (const std::string& ph : phases) {
            while (k < expected.size() && expected[k] != ph) ++k;
            EXPECT_LT(k, expected.size()) << toString(wk) << ": phase " << ph << " out of sequence";
        }
        EXPECT_EQ(phases.front(), expected.front()) << toString(wk);
        EXPECT_EQ(phases.back(), "insert") << toString(wk);
        EXPECT_GE(phases.size(), wf.phases().size() - 1) << toString(wk);
        if (wk != WorkflowKind::AlignMove) {
            EXPECT_TRUE(visited.count(S::Compensating)) << toString(wk);
        }
        EXPECT_TRUE(visited.count(S::Inserting));
    }
}

TEST(WorkflowPhases, TheThreeWorkflowsDifferByTheirPhaseSequence) {
    RunParameters p;
    auto names = [&](WorkflowKind k) {
        std::string s;
        for (const WorkflowPhase& ph : workflowPhases(k, p, 0.01)) s += (s.empty() ? "" : " ") + ph.name;
        return s;
    };
    EXPECT_EQ(names(WorkflowKind::AlignMove), "align approach insert");
    EXPECT_EQ(names(WorkflowKind::VirtualRcm), "approach fine final insert");
    EXPECT_EQ(names(WorkflowKind::Hybrid), "coarse approach fine final insert");
    const std::vector<WorkflowPhase> hybrid = workflowPhases(WorkflowKind::Hybrid, p, 0.01);
    EXPECT_TRUE(hybrid[0].freeSpace);
    EXPECT_FALSE(hybrid[0].verified);
    EXPECT_EQ(hybrid[0].toleranceDeg, p.coarseToleranceDeg);
    EXPECT_EQ(hybrid[1].maxMoves, p.maxEntryMoves);
    EXPECT_FALSE(hybrid[2].freeSpace);
    EXPECT_TRUE(hybrid[2].verified);
    EXPECT_EQ(hybrid[2].toleranceDeg, 0.01);
    const std::vector<WorkflowPhase> alignMove = workflowPhases(WorkflowKind::AlignMove, p, 0.01);
    EXPECT_EQ(alignMove[1].maxMoves, 1);
    EXPECT_TRUE(alignMove[1].alwaysMove);
    EXPECT_TRUE(alignMove[1].finalReadings);
}

TEST(WorkflowPhases, EachWorkflowHasItsLabelAndHelp) {
    // The article's names, as the planner offers them and `vrcm table1` prints its rows.
    EXPECT_EQ(workflowLabel(WorkflowKind::AlignMove), "Align/Move");
    EXPECT_EQ(workflowLabel(WorkflowKind::VirtualRcm), "Virtual RCM");
    EXPECT_EQ(workflowLabel(WorkflowKind::Hybrid), "Hybrid");
    std::set<std::string> help;
    for (WorkflowKind k : allWorkflows()) help.insert(workflowHelp(k));
    EXPECT_EQ(help.size(), allWorkflows().size());
    EXPECT_EQ(help.count(""), 0u);
}

TEST(WorkflowStateMachine, DocsShowTheTableAsTheCodeHasIt) {
    // docs/state-machines.md holds the generated table and Graphviz source between markers;
    // VRCM_UPDATE_DOCS=1 rewrites them.
    const std::string path = std::string(VRCM_RESOURCE_DIR) + "/../docs/state-machines.md";
    std::string doc = readFile(path);
    ASSERT_FALSE(doc.empty()) << path;
    const std::string dot = "```dot\n" + workflowStateMachineDot() + "```\n";
    const std::string table = workflowStateMachineMarkdown();
    auto section = [&](const std::string& name, const std::string& body, bool update) {
        const std::string begin = "<!-- generated: " + name + " (tests/control/workflow/test_state_machine.cpp) -->\n";
        const std::string end = "<!-- end of generated: " + name + " -->\n";
        const std::size_t a = doc.find(begin), b = doc.find(end);
        if (a == std::string::npos || b == std::string::npos || b < a) {
            ADD_FAILURE() << path << ": markers for " << name << " missing";
            return;
        }
        const std::string now = doc.substr(a + begin.size(), b - a - begin.size());
        if (update) {
            doc.replace(a + begin.size(), now.size(), body);
        } else {
            EXPECT_EQ(now, body) << path << " is out of date: run test_control with VRCM_UPDATE_DOCS=1";
        }
    };
    const bool update = std::getenv("VRCM_UPDATE_DOCS") != nullptr;
    section("workflow table", table, update);
    section("workflow dot", dot, update);
    if (update) std::ofstream(path) << doc;
}
