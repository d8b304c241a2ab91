// Search strategies: the fixed strategy's step count grows in proportion to the initial
// misalignment (about |d alpha| + |d beta| over the increment, plus a bounded number of
// trials), the adaptive and Jacobian strategies need far fewer steps, refused motions are
// handled, and the Jacobian strategy's Broyden model converges on an analytic problem.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/search/AdaptiveStrategy.h"
#include "control/search/FixedStrategy.h"
#include "control/search/JacobianStrategy.h"
#include "control/workflow/PlacementWorkflow.h"
#include "tests/control/workflow/test_workflow_model.h"

using namespace vrcm;
using namespace vrcm::test;

namespace {

// A plain robot: the needle along -z of the RCM frame, 40 mm off the fulcrum; the path is the
// needle direction at (a*, b*), so the joint-space distance from the start (0, 0) is known.
void simpleGeometry(ModelRobot& w, Plan& plan, double as, double bs) {
    w = ModelRobot{};
    w.tipRcm = Vector3d(0, 0, -40);
    w.baseRcm = Vector3d(0, 0, 60);
    w.rcmToSensorInv = makePose(Matrix3d::Identity(), Vector3d(20, 0, 30));
    plan.entryMm = w.tipAt(0, 0) + Vector3d(30, 20, -40);
    plan.targetMm = plan.entryMm + 80.0 * w.axisAt(as, bs);
}

}  // namespace

TEST(FixedStrategy, StepsGrowInProportionToTheMisalignment) {
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    p.strategy = StrategyKind::Fixed;
    const double delta = p.fixed.incrementDeg;
    int previous = 0;
    for (double scale : {0.25, 0.5, 1.0, 1.5, 2.0}) {
        const double as = -14.0 * scale, bs = 9.0 * scale;  // same direction, growing distance
        ModelRobot w;
        Plan plan;
        simpleGeometry(w, plan, as, bs);
        const double angle = angleBetweenDeg(w.axisAt(0, 0), plan.direction());
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
        const DriveLog log = drive(*wf, w, plan);
        ASSERT_EQ(log.finished.status, RunStatus::Ok) << log.finished.message;
        // Productive steps cover |d alpha| + |d beta| in increments of delta (the coordinate
        // search's path is up to ~10% longer where the joints are coupled); the rest are at
        // most two first trials in the wrong direction, four failed trials at the end, the
        // return to the best point, and one reopened trial per joint: 2 + 4 + 1 + 2 = 9, plus
        // rounding of each joint's distance to whole increments (2).
        const double productive = (std::abs(as) + std::abs(bs)) / delta;
        EXPECT_GE(log.rotations, std::floor(productive) - 1) << "scale " << scale;
        EXPECT_LE(log.rotations, 1.1 * productive + 11) << "scale " << scale;
        EXPECT_GT(log.rotations, previous) << "scale " << scale;
        previous = log.rotations;
        // Converged to within one increment per joint (the needle turns at most as fast as the
        // joints here).
        EXPECT_LT(log.angleAtEndDeg, std::sqrt(2.0) * delta) << "angle " << angle;
    }
}

TEST(FixedStrategy, HalvingRefinesTheSolution) {
    ModelRobot w;
    Plan plan;
    simpleGeometry(w, plan, -10.3, 7.7);
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    p.strategy = StrategyKind::Fixed;
    double last = 1e9;
    for (int h : {0, 3, 6}) {
        ModelRobot m = w;
        p.fixed.halvings = h;
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, m.idealKnowledge(), p);
        const DriveLog log = drive(*wf, m, plan);
        ASSERT_EQ(log.finished.status, RunStatus::Ok);
        EXPECT_LT(log.angleAtEndDeg, std::sqrt(2.0) * p.fixed.incrementDeg / std::pow(2.0, h));
        EXPECT_LE(log.angleAtEndDeg, last);
        last = log.angleAtEndDeg;
    }
}

TEST(Strategies, AdaptiveAndJacobianNeedFarFewerStepsThanFixed) {
    std::mt19937_64 rng(8);
    double sum[3] = {0, 0, 0};
    for (int trial = 0; trial < 15; ++trial) {
        ModelRobot w0;
        Plan plan;
        randomGeometry(rng, w0, plan, 30.0, 60.0);
        int k = 0;
        for (StrategyKind s : allStrategies()) {
            ModelRobot w = w0;
            RunParameters p;
            p.workflow = WorkflowKind::AlignMove;
            p.strategy = s;
            std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
            const DriveLog log = drive(*wf, w, plan);
            ASSERT_EQ(log.finished.status, RunStatus::Ok);
            sum[k++] += log.rotations;
        }
    }
    EXPECT_LT(sum[1], 0.75 * sum[0]);  // adaptive
    EXPECT_LT(sum[2], 0.2 * sum[0]);   // jacobian
}

TEST(Strategies, RefusedRotationsAreHandled) {
    // The start sits on the alpha limit: the first alpha move in + is refused. Every strategy
    // must turn back and still converge (the solution is inside the limits).
    for (StrategyKind s : allStrategies()) {
        ModelRobot w;
        Plan plan;
        simpleGeometry(w, plan, -12.0, 8.0);
        w.alphaMax = 1e-9;  // alpha may only decrease from 0
        RunParameters p;
        p.workflow = WorkflowKind::AlignMove;
        p.strategy = s;
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
        const DriveLog log = drive(*wf, w, plan);
        EXPECT_EQ(log.finished.status, RunStatus::Ok) << toString(s) << ": " << log.finished.message;
        EXPECT_GE(log.refusals, 1) << toString(s);
        EXPECT_EQ(wf->progress().steps.rotation, log.rotations) << "refused commands count too";
    }
}

TEST(Strategies, UnreachableSolutionEndsWithLimitAndNoInsertion) {
    for (StrategyKind s : allStrategies()) {
        ModelRobot w;
        Plan plan;
        simpleGeometry(w, plan, -30.0, 10.0);
        w.alphaMin = -10.0;  // the solution needs alpha = -30
        RunParameters p;
        p.workflow = WorkflowKind::AlignMove;
        p.strategy = s;
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
        const DriveLog log = drive(*wf, w, plan);
        EXPECT_EQ(log.finished.status, RunStatus::Limit) << toString(s) << ": " << log.finished.message;
        EXPECT_EQ(log.insertions, 0) << toString(s);
    }
}

TEST(JacobianStrategy, BroydenConvergesOnALinearResidual) {
    // r(x) = A (x - x*): two probes identify A exactly, one Gauss-Newton step then lands on x*.
    Eigen::Matrix<double, 3, 2> A;
    A << 0.02, 0.001, -0.003, 0.015, 0.001, 0.002;
    const Joint2 xs(7.0, -4.0);
    auto eval = [&](const Joint2& x) {
        Evaluation e;
        e.residual = A * (x - xs);
        e.objective = e.value = e.residual.norm();
        e.angleDeg = radToDeg(e.objective);
        return e;
    };
    JacobianParameters jp;
    jp.damping = 0.0;
    JacobianStrategy s(jp, 1e-9);
    Joint2 x(0, 0);
    s.start(x, eval(x));
    int steps = 0;
    for (; steps < 10; ++steps) {
        const StrategyDecision d = s.decide();
        if (d.done) break;
        x = d.targetDeg;
        s.observe(x, eval(x));
    }
    EXPECT_EQ(steps, 3);  // probe alpha, probe beta, one exact step
    EXPECT_NEAR((x - xs).norm(), 0.0, 1e-9);
    EXPECT_NEAR((s.jacobian() - A).norm(), 0.0, 1e-12);
}

TEST(AdaptiveStrategy, IncrementGrowsWhileImprovingAndShrinksOtherwise) {
    // A 1-D valley along alpha: f = |alpha - 40|; beta has no effect.
    auto eval = [](const Joint2& x) {
        Evaluation e;
        e.objective = e.value = degToRad(std::abs(x(0) - 40.0)) + degToRad(std::abs(x(1)));
        e.angleDeg = std::abs(x(0) - 40.0) + std::abs(x(1));
        return e;
    };
    AdaptiveParameters ap;
    AdaptiveStrategy s(ap, 0.0);
    Joint2 x(0, 0);
    s.start(x, eval(x));
    // vpAdaptiveGain's law: lambda(0) = gainNear, lambda(inf) = gainFar, slope at 0 = -gainSlope.
    EXPECT_NEAR(s.gain(0.0), ap.gainNear, 1e-12);
    EXPECT_NEAR(s.gain(1e6), ap.gainFar, 1e-12);
    EXPECT_NEAR((s.gain(1e-6) - s.gain(0.0)) / 1e-6, -ap.gainSlope, 1e-5);
    // The first increment: gain times the misalignment (40 deg), capped at initialDeg.
    EXPECT_NEAR(s.incrementDeg(0), std::min(ap.initialDeg, s.gain(40.0) * 40.0), 1e-12);
    StrategyDecision d = s.decide();  // alpha +: improves
    x = d.targetDeg;
    s.observe(x, eval(x));
    EXPECT_NEAR(s.multiplier(0), ap.growFactor, 1e-12);
    d = s.decide();  // beta +: worse
    x = d.targetDeg;
    s.observe(x, eval(x));
    EXPECT_NEAR(s.multiplier(1), ap.shrinkFactor, 1e-12);
    int steps = 2;
    for (; steps < 200; ++steps) {
        d = s.decide();
        if (d.done) break;
        x = d.targetDeg;
        s.observe(x, eval(x));
    }
    EXPECT_LT(std::abs(x(0) - 40.0) + std::abs(x(1)), 2.0 * ap.minDeg + 1e-12);
    EXPECT_LT(steps, 60);
}
