// Noise-free convergence of every workflow x strategy (x heuristic where it applies) on many
// seeded random geometries: non-orthogonal scaled stage axes, a passive arm offset, the needle
// off the fulcrum, rotation-stage scale errors. With exact readings and exact calibrations
// the only error left is the strategies' termination tolerance, so the tolerances here are
// tight and derived from it.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "control/search/JacobianStrategy.h"
#include "control/workflow/PlacementWorkflow.h"
#include "tests/control/workflow/test_workflow_model.h"

using namespace vrcm;
using namespace vrcm::test;

namespace {

void set(RunParameters& p, const char* key, double value) {
    if (const Status s = setParameter(p, key, value); !s) ADD_FAILURE() << s.message();
}

RunParameters tightParameters(WorkflowKind wk, const StrategyName& sk, HeuristicKind hk) {
    RunParameters p;
    p.workflow = wk;
    p.strategy = sk;
    p.heuristic = hk;
    set(p, "fixed.halvings", 20);          // final increment 1 deg / 2^20 ~ 1e-6 deg
    set(p, "adaptive.minDeg", 1e-7);
    set(p, "jacobian.toleranceDeg", 1e-8);
    p.entryToleranceMm = 1e-6;
    p.maxRotationSteps = 5000;
    return p;
}

struct Case {
    WorkflowKind w;
    StrategyName s;
    HeuristicKind h;
};

std::string name(const Case& c) {
    return std::string(toString(c.w)) + "/" + toString(c.s) + "/" + toString(c.h);
}

std::vector<Case> allCases() {
    std::vector<Case> v;
    for (WorkflowKind w : allWorkflows())
        for (const StrategyName& s : allStrategies())
            for (HeuristicKind h : allHeuristics()) {
                if (w == WorkflowKind::AlignMove && h == HeuristicKind::Distance) continue;
                v.push_back({w, s, h});
            }
    return v;
}

}  // namespace

TEST(WorkflowConvergence, EveryWorkflowAndStrategyConvergesNoiseFree) {
    for (const Case& c : allCases()) {
        std::mt19937_64 rng(2024);
        for (int trial = 0; trial < 12; ++trial) {
            ModelRobot w;
            Plan plan;
            const double initial = randomGeometry(rng, w, plan, 5.0, 60.0);
            const RunParameters p = tightParameters(c.w, c.s, c.h);
            std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
            const DriveLog log = drive(*wf, w, plan);
            SCOPED_TRACE(name(c) + " trial " + std::to_string(trial) + " initial " +
                         std::to_string(initial) + " deg");
            ASSERT_EQ(log.finished.status, RunStatus::Ok) << log.finished.message;
            EXPECT_TRUE(log.finished.converged);
            // Strategy tolerances are ~1e-6 deg; allow the coupling of the two joints a
            // factor of 100 (the error left is a few final increments at most).
            EXPECT_LT(log.angleAtEndDeg, 1e-4);
            // Exact stage calibration and exact readings: the tip lands on the entry.
            if (c.w != WorkflowKind::AlignMove) {
                EXPECT_LT(log.entryErrorAtAlignmentEndMm, 1e-6);
            } else {
                EXPECT_LT(log.entryErrorAtAlignmentEndMm, 1e-9);
            }
            // Insertion along the (nearly exact) axis by the measured depth.
            EXPECT_LT(log.targetDisplacementMm, 1e-6 + 1e-4 * kPi / 180.0 * plan.depthMm());
        }
    }
}

TEST(WorkflowConvergence, MotionAccountingMatchesTheRequestsIssued) {
    for (const Case& c : allCases()) {
        std::mt19937_64 rng(77);
        ModelRobot w;
        Plan plan;
        randomGeometry(rng, w, plan, 10.0, 40.0);
        RunParameters p;
        p.workflow = c.w;
        p.strategy = c.s;
        p.heuristic = c.h;
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
        const DriveLog log = drive(*wf, w, plan);
        SCOPED_TRACE(name(c));
        ASSERT_EQ(log.finished.status, RunStatus::Ok) << log.finished.message;
        const StepCounts s = wf->progress().steps;
        EXPECT_EQ(s.rotation, log.rotations);
        EXPECT_EQ(s.translation, log.translations);
        EXPECT_EQ(s.insertion, log.insertions);
        EXPECT_EQ(s.readings, log.readings);
        EXPECT_GE(s.insertion, 1);
        EXPECT_LE(s.insertion, 2);  // one insertion, at most one correction
        if (c.w == WorkflowKind::AlignMove) {
            EXPECT_EQ(s.translation, 1);  // the single move to the entry
            EXPECT_EQ(s.coarseRotation, s.rotation);
        }
        if (c.w == WorkflowKind::VirtualRcm) {
            // One compensation per rotation at most and one move to sweep the tip across the
            // entry before it (sweptCompensation), plus the approach and final checks.
            EXPECT_LE(s.translation, 2 * s.rotation + p.maxEntryMoves + 2 + 3);
            EXPECT_EQ(s.coarseRotation, 0);
        }
        if (c.w == WorkflowKind::Hybrid) {
            EXPECT_GT(s.coarseRotation, 0);
        }
    }
}

TEST(WorkflowConvergence, ExcursionBoundHoldsAtEveryStepNearTheEntry) {
    // Ground truth checked after every motion of the Virtual RCM phases, on geometries whose
    // lever (tip distance from the rotation axes) varies, with the default 2 mm bound and a
    // tighter 0.5 mm one.
    for (double bound : {2.0, 0.5}) {
        for (WorkflowKind wk : {WorkflowKind::VirtualRcm, WorkflowKind::Hybrid}) {
            for (const StrategyName& sk : allStrategies()) {
                std::mt19937_64 rng(99);
                for (int trial = 0; trial < 8; ++trial) {
                    ModelRobot w;
                    Plan plan;
                    randomGeometry(rng, w, plan, 5.0, 45.0);
                    RunParameters p;
                    p.workflow = wk;
                    p.strategy = sk;
                    p.excursionBoundMm = bound;
                    p.maxRotationSteps = 5000;  // a tight bound means many small steps
                    std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
                    double worst = 0.0;
                    bool started = false;
                    const DriveLog log = drive(*wf, w, plan, [&](const std::string& phase, const ModelRobot& m) {
                        if (phase == "fine" || phase == "final") started = true;
                        if (started && phase != "insert" && phase != "done")
                            worst = std::max(worst, (m.tip() - plan.entryMm).norm());
                    });
                    SCOPED_TRACE(std::string(toString(wk)) + "/" + toString(sk) + " bound " +
                                 std::to_string(bound) + " trial " + std::to_string(trial));
                    ASSERT_EQ(log.finished.status, RunStatus::Ok) << log.finished.message;
                    EXPECT_LE(worst, bound);
                    // Noise-free, Hybrid/jacobian's coarse solve lands on the path: its fine
                    // phase has nothing to rotate.
                    if (!(wk == WorkflowKind::Hybrid && sk == StrategyName("jacobian"))) {
                        EXPECT_GT(worst, 0.0);
                    }
                }
            }
        }
    }
}

TEST(WorkflowConvergence, JacobianHybridNeedsFewRotationsUpTo60Degrees) {
    std::mt19937_64 rng(5);
    int worst = 0;
    for (int trial = 0; trial < 30; ++trial) {
        ModelRobot w;
        Plan plan;
        randomGeometry(rng, w, plan, 40.0, 60.0);
        RunParameters p;  // defaults: hybrid + jacobian + cross
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
        const DriveLog log = drive(*wf, w, plan);
        ASSERT_EQ(log.finished.status, RunStatus::Ok) << log.finished.message;
        worst = std::max(worst, log.rotations);
        EXPECT_LT(log.angleAtEndDeg, *getParameter(p, "jacobian.toleranceDeg") * 10);
    }
    EXPECT_LE(worst, 10);
}

// ---- the Jacobian strategy's rotation-joint model (issue 10: rotation commands) ------------

namespace {

// A random robot whose path is 75-80 deg from the start axis, reachable within +-85 deg of
// both joints and within 80 commanded degrees of the start (more than 45 deg of joint motion).
void largeMisalignment(std::mt19937_64& rng, ModelRobot& w, Plan& plan) {
    randomGeometry(rng, w, plan, 5.0, 60.0);
    std::uniform_real_distribution<double> u(-85.0, 85.0);
    for (;;) {
        const double a = u(rng), b = u(rng);
        const double angle = angleBetweenDeg(w.axisAt(0, 0), w.axisAt(a, b));
        const double joints = std::hypot(a / w.rotScale(0), b / w.rotScale(1));
        if (angle < 75.0 || angle > 80.0 || joints > 80.0) continue;
        plan.targetMm = plan.entryMm + 80.0 * w.axisAt(a, b);
        return;
    }
}

const JacobianStrategy& jacobianOf(const PlacementWorkflow& wf) {
    return dynamic_cast<const JacobianStrategy&>(wf.strategy());
}

}  // namespace

TEST(JacobianJointModel, NoiseFreeConvergesInTheFloorOfThreeRotations) {
    // Exact readings, exact joints: the two probes identify the joint model exactly and one
    // solve lands on the path (one command: maxStepDeg raised above the joint distance).
    // Hybrid's fine phase starts with the coarse phase's model and needs no rotation.
    std::mt19937_64 rng(21);
    for (int trial = 0; trial < 12; ++trial) {
        ModelRobot w0;
        Plan plan;
        const double angle = randomGeometry(rng, w0, plan, 5.0, 60.0);
        for (WorkflowKind wk : {WorkflowKind::AlignMove, WorkflowKind::Hybrid}) {
            for (HeuristicKind hk : allHeuristics()) {
                if (wk == WorkflowKind::AlignMove && hk == HeuristicKind::Distance) continue;
                ModelRobot w = w0;
                RunParameters p = tightParameters(wk, StrategyName("jacobian"), hk);
                p.maxStepDeg = 90.0;
                PlacementWorkflow wf(plan, w.idealKnowledge(), p);
                const DriveLog log = drive(wf, w, plan);
                const std::string what = std::string(toString(wk)) + "/" + toString(hk) +
                                         " trial " + std::to_string(trial) + " angle " +
                                         std::to_string(angle);
                ASSERT_EQ(log.finished.status, RunStatus::Ok)
                    << what << ": " << log.finished.message;
                EXPECT_EQ(log.rotations, 3) << what;
                EXPECT_EQ(jacobianOf(wf).probesTaken(), 2) << what;
                EXPECT_TRUE(jacobianOf(wf).haveJointModel()) << what;
                EXPECT_LT(log.angleAtEndDeg, 1e-6) << what;
            }
        }
    }
}

TEST(JacobianJointModel, HybridFineStartsWithTheCoarseModel) {
    // Noisy readings, execution errors: the fine phase (either heuristic) never probes again;
    // every probe is taken in the coarse phase.
    std::mt19937_64 rng(22);
    for (int trial = 0; trial < 10; ++trial) {
        ModelRobot w0;
        Plan plan;
        randomGeometry(rng, w0, plan, 10.0, 50.0);
        w0.execError = 0.01;
        w0.positionRmsMm = 0.25;
        w0.orientationRmsDeg = 0.15;
        for (HeuristicKind hk : allHeuristics()) {
            ModelRobot w = w0;
            w.rng.seed(100 + trial);
            RunParameters p;
            p.heuristic = hk;
            PlacementWorkflow wf(plan, w.idealKnowledge(), p);
            int fineProbes = -1;
            const DriveLog log =
                drive(wf, w, plan, [&](const std::string& phase, const ModelRobot&) {
                    if (phase == "approach" && fineProbes < 0)
                        fineProbes = jacobianOf(wf).probesTaken();
                });
            ASSERT_EQ(log.finished.status, RunStatus::Ok) << log.finished.message;
            EXPECT_EQ(fineProbes, 2) << "trial " << trial;
            EXPECT_EQ(jacobianOf(wf).probesTaken(), 2) << "trial " << trial << " " << toString(hk);
            EXPECT_LE(log.rotations, 5) << "trial " << trial << " " << toString(hk);
        }
    }
}

TEST(JacobianJointModel, EightyDegreesInAtMostFiveRotations) {
    // 75-80 deg from the start: two probes and one solve (maxStepDeg 90 per joint does not
    // split it) land exactly when noise-free; with 1 % execution error corrections follow.
    std::mt19937_64 rng(23);
    for (int trial = 0; trial < 10; ++trial) {
        ModelRobot w0;
        Plan plan;
        largeMisalignment(rng, w0, plan);
        for (double exec : {0.0, 0.01}) {
            for (WorkflowKind wk : {WorkflowKind::AlignMove, WorkflowKind::Hybrid}) {
                ModelRobot w = w0;
                w.execError = exec;
                w.rng.seed(200 + trial);
                RunParameters p;
                p.workflow = wk;
                if (exec == 0.0) set(p, "jacobian.toleranceDeg", 1e-8);
                PlacementWorkflow wf(plan, w.idealKnowledge(), p);
                const DriveLog log = drive(wf, w, plan);
                const std::string what = std::string(toString(wk)) + " exec " +
                                         std::to_string(exec) + " trial " + std::to_string(trial);
                ASSERT_EQ(log.finished.status, RunStatus::Ok)
                    << what << ": " << log.finished.message;
                EXPECT_LE(log.rotations, exec == 0.0 ? 4 : 5) << what;
                EXPECT_LT(log.angleAtEndDeg, exec == 0.0 ? 1e-6 : 0.05) << what;
            }
        }
    }
}

TEST(JacobianJointModel, NoisyPathsAboveFortyFiveDegreesInAtMostFiveRotations) {
    // 75-80 deg from the start (more than 45 deg of joint motion), tracker noise and 1 %
    // execution error: two probes, one solve, at most two corrections. The last correction
    // is not followed by another one within the noise of the readings. The end is within
    // what the readings resolve: the final reading (400 samples of 0.15 deg RMS) has a
    // standard error of 0.0075 deg; convergence allows noiseFactor (4) times that of two
    // readings (0.042 deg) plus three of the reading's own (0.023 deg).
    std::mt19937_64 rng(24);
    for (int trial = 0; trial < 12; ++trial) {
        ModelRobot w0;
        Plan plan;
        largeMisalignment(rng, w0, plan);
        w0.execError = 0.01;
        w0.positionRmsMm = 0.25;
        w0.orientationRmsDeg = 0.15;
        for (WorkflowKind wk : {WorkflowKind::AlignMove, WorkflowKind::Hybrid}) {
            ModelRobot w = w0;
            w.rng.seed(300 + trial);
            RunParameters p;
            p.workflow = wk;
            PlacementWorkflow wf(plan, w.idealKnowledge(), p);
            const DriveLog log = drive(wf, w, plan);
            const std::string what = std::string(toString(wk)) + " trial " + std::to_string(trial);
            ASSERT_EQ(log.finished.status, RunStatus::Ok) << what << ": " << log.finished.message;
            EXPECT_LE(log.rotations, 5) << what;
            EXPECT_LT(log.angleAtEndDeg, 0.065) << what;
        }
    }
}
