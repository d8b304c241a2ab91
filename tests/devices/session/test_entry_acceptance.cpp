// Issue 11, defect 3: Align/Move inserted after its single approach move without checking the
// measured entry error, and reported ok with the true tip 17.6 mm from the entry (stage
// execution_error 0.1, jacobian, seed 1). The workflow now re-approaches a move that missed
// the entry's acceptance threshold (excursionBoundMm) and refuses to insert when the tip is
// still beyond it; every workflow checks the entry and the alignment before insertion.
#include <gtest/gtest.h>

#include "devices/DeviceFactory.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/Station.h"

using namespace vrcm;

namespace {

RunResult runOn(const Scenario& sc, const RunParameters& p, unsigned long long seed) {
    DeviceContext c;
    c.scenario = sc;
    c.seed = seed;
    std::unique_ptr<DeviceSet> devices = makeDevices("sim", "sim", c).value();
    StationSetup setup = StationSetup::forScenario(sc, p);
    setup.seed = seed;
    Result<StationRun> run = runStation(*devices, setup);
    EXPECT_TRUE(run) << run.message();
    return run ? run->result : RunResult{};
}

Scenario withExecutionError(double e) {
    Scenario sc = loadScenario("default");
    sc.robot.stage.executionError = e;
    return sc;
}

}  // namespace

TEST(EntryAcceptance, AlignMoveReapproachesAMoveThatMissedTheEntry) {
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    p.strategy = StrategyName("jacobian");
    const RunResult r = runOn(withExecutionError(0.1), p, 1);
    ASSERT_TRUE(r.haveTruth);
    // Before: status ok with the true tip 17.6 mm from the entry after ONE move.
    EXPECT_EQ(r.status, RunStatus::Ok) << r.message;
    EXPECT_GT(r.steps.translation, 1);
    EXPECT_LE(r.steps.translation, p.maxEntryMoves);
    EXPECT_LT(r.finalEntryErrorMm, p.excursionBoundMm);
}

TEST(EntryAcceptance, NoInsertionWhenTheTipStaysBeyondTheBound) {
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    p.strategy = StrategyName("jacobian");
    p.maxEntryMoves = 1;  // no re-approach allowed: the one move misses by ~17 mm
    const RunResult r = runOn(withExecutionError(0.1), p, 1);
    EXPECT_EQ(r.status, RunStatus::NotConverged);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.steps.insertion, 0);
    EXPECT_EQ(r.steps.translation, 1);
    EXPECT_NE(r.message.find("from the entry"), std::string::npos) << r.message;
}

TEST(EntryAcceptance, NoWorkflowReportsOkBeyondTheThresholds) {
    // Larger execution errors in every workflow: a run either ends ok within the thresholds
    // (true tip within the bound, plus the tool calibration's error the tracker cannot see)
    // or stops with a non-ok status before inserting.
    for (double e : {0.1, 0.3, 1.0}) {
        for (WorkflowKind w : {WorkflowKind::AlignMove, WorkflowKind::VirtualRcm, WorkflowKind::Hybrid}) {
            for (unsigned long long seed : {1ull, 2ull}) {
                RunParameters p;
                p.workflow = w;
                p.strategy = StrategyName("jacobian");
                const RunResult r = runOn(withExecutionError(e), p, seed);
                SCOPED_TRACE(std::string(toString(w)) + " execution_error " + std::to_string(e) + " seed " +
                             std::to_string(seed) + ": " + toString(r.status) + " " + r.message);
                if (r.status == RunStatus::Ok) {
                    EXPECT_LT(r.finalEntryErrorMm, p.excursionBoundMm + 1.0);
                    EXPECT_LT(r.finalAngleErrorDeg, p.acceptAngleDeg + 1.0);
                } else {
                    EXPECT_EQ(r.steps.insertion, 0);
                }
            }
        }
    }
}
