// Search strategies: the fixed strategy's step count grows in proportion to the initial
// misalignment (about |d alpha| + |d beta| over the increment, plus a bounded number of
// trials), the adaptive and Jacobian strategies need far fewer steps, refused motions are
// handled, the Jacobian strategy's Broyden model converges on an analytic problem, and fixed
// and adaptive are one coordinate search whose step laws are values of one type.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/search/CoordinateSearch.h"
#include "control/search/JacobianStrategy.h"
#include "control/search/StepLaw.h"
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
    p.strategy = StrategyName("fixed");
    const double delta = *getParameter(p, "fixed.incrementDeg");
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

// The article's Hybrid fine phase: a few Virtual RCM steps after the coarse alignment (Table I:
// "+2", "+2", "+3"). The fixed search resumes at half the increment with one trial per joint
// toward the side the coarse phase's failed trials showed lower: 2 rotations, 3 when the
// last trial fails and the robot returns. Noise-free on random robots, and the fine phase
// must not leave the needle worse than the coarse one did.
TEST(FixedStrategy, HybridFinePhaseTakesTwoOrThreeRotations) {
    std::mt19937_64 rng(41);
    int improved = 0;
    const int n = 24;
    for (int trial = 0; trial < n; ++trial) {
        ModelRobot w;
        Plan plan;
        randomGeometry(rng, w, plan, 10.0, 60.0);
        RunParameters p;
        p.workflow = WorkflowKind::Hybrid;
        p.strategy = StrategyName("fixed");
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
        int fine = 0, rotationsSeen = 0;
        double coarseAngle = -1.0;
        // Called after every motion with the phase that commanded it.
        const DriveLog log =
            drive(*wf, w, plan, [&](const std::string& phase, const ModelRobot& m) {
                const int r = wf->progress().steps.rotation;
                if (r > rotationsSeen && phase != "coarse") ++fine;
                if (phase == "coarse") coarseAngle = angleBetweenDeg(m.axis(), plan.direction());
                rotationsSeen = r;
            });
        ASSERT_EQ(log.finished.status, RunStatus::Ok) << log.finished.message;
        EXPECT_EQ(fine, wf->progress().steps.rotation - wf->progress().steps.coarseRotation);
        EXPECT_GE(fine, 2) << "trial " << trial;
        EXPECT_LE(fine, 3) << "trial " << trial;
        EXPECT_LE(log.angleAtEndDeg, coarseAngle + 1e-9) << "trial " << trial;
        if (log.angleAtEndDeg < coarseAngle - 1e-9) ++improved;
    }
    // The trial toward the lower side improves more often than not.
    EXPECT_GT(improved, n / 2);
}

TEST(FixedStrategy, HalvingRefinesTheSolution) {
    ModelRobot w;
    Plan plan;
    simpleGeometry(w, plan, -10.3, 7.7);
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    p.strategy = StrategyName("fixed");
    double last = 1e9;
    for (int h : {0, 3, 6}) {
        ModelRobot m = w;
        ASSERT_TRUE(setParameter(p, "fixed.halvings", h).ok());
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, m.idealKnowledge(), p);
        const DriveLog log = drive(*wf, m, plan);
        ASSERT_EQ(log.finished.status, RunStatus::Ok);
        EXPECT_LT(log.angleAtEndDeg, std::sqrt(2.0) * *getParameter(p, "fixed.incrementDeg") / std::pow(2.0, h));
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
        for (const char* s : {"fixed", "adaptive", "jacobian"}) {
            ModelRobot w = w0;
            RunParameters p;
            p.workflow = WorkflowKind::AlignMove;
            p.strategy = StrategyName(s);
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
    for (const StrategyName& s : allStrategies()) {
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
    for (const StrategyName& s : allStrategies()) {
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

TEST(CoordinateSearch, AdaptiveIncrementGrowsWhileImprovingAndShrinksOtherwise) {
    // A 1-D valley along alpha: f = |alpha - 40|; beta has no effect.
    auto eval = [](const Joint2& x) {
        Evaluation e;
        e.objective = e.value = degToRad(std::abs(x(0) - 40.0)) + degToRad(std::abs(x(1)));
        e.angleDeg = std::abs(x(0) - 40.0) + std::abs(x(1));
        return e;
    };
    AdaptiveParameters ap;
    CoordinateSearch s(StepLaw::adaptive(ap), 0.0);
    Joint2 x(0, 0);
    s.start(x, eval(x));
    // vpAdaptiveGain's law: lambda(0) = gainNear, lambda(inf) = gainFar, slope at 0 = -gainSlope.
    EXPECT_NEAR(s.law().gain(0.0), ap.gainNear, 1e-12);
    EXPECT_NEAR(s.law().gain(1e6), ap.gainFar, 1e-12);
    EXPECT_NEAR((s.law().gain(1e-6) - s.law().gain(0.0)) / 1e-6, -ap.gainSlope, 1e-5);
    // The first increment: gain times the misalignment (40 deg), capped at initialDeg.
    EXPECT_NEAR(s.incrementDeg(0), std::min(ap.initialDeg, s.law().gain(40.0) * 40.0), 1e-12);
    StrategyDecision d = s.decide();  // alpha +: improves
    x = d.targetDeg;
    s.observe(x, eval(x));
    EXPECT_NEAR(s.law().multiplier(0), ap.growFactor, 1e-12);
    d = s.decide();  // beta +: worse
    x = d.targetDeg;
    s.observe(x, eval(x));
    EXPECT_NEAR(s.law().multiplier(1), ap.shrinkFactor, 1e-12);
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

namespace {

// A 2-D bowl f = |x - x*| (deg as the misalignment) for driving a search directly; the
// misalignment shown may be offset (a reading that never shows the goal reached).
Evaluation bowl(const Joint2& x, const Joint2& xs, double shownOffsetDeg = 0.0) {
    Evaluation e;
    e.angleDeg = (x - xs).norm();
    e.objective = e.value = degToRad(e.angleDeg);
    e.angleDeg += shownOffsetDeg;
    return e;
}

// Drives a search on the bowl; returns the number of trials and leaves x where it ended.
int driveBowl(SearchStrategy& s, Joint2& x, const Joint2& xs, int limit = 1000) {
    s.start(x, bowl(x, xs));
    int n = 0;
    for (; n < limit; ++n) {
        const StrategyDecision d = s.decide();
        if (d.done) break;
        x = d.targetDeg;
        s.observe(x, bowl(x, xs));
    }
    return n;
}

}  // namespace

TEST(StepLaw, TheConstantStepIsTheSpecialCaseFloorEqualsCeiling) {
    const StepLaw c = StepLaw::constant(1.5, 2);
    for (double theta : {0.0, 0.01, 3.0, 80.0})
        for (double noise : {0.0, 0.5, 5.0}) EXPECT_EQ(c.incrementDeg(0, theta, noise), 1.5);
    // The adaptive shape with its floor raised to its ceiling is the same constant step,
    // whatever the gains, the multipliers and the first-step cap say.
    StepLaw::Spec spec = StepLaw::adaptive(AdaptiveParameters{}).spec();
    spec.floorDeg = spec.ceilingDeg = 1.5;
    spec.noiseFloor = false;
    StepLaw a(spec);
    a.improved(0);
    a.improved(0);
    a.worsened(1);
    for (double theta : {0.0, 0.01, 3.0, 80.0}) {
        EXPECT_EQ(a.incrementDeg(0, theta, 0.2), 1.5);
        EXPECT_EQ(a.incrementDeg(1, theta, 0.2), 1.5);
    }
    // With distinct floor and ceiling the same type adapts: large far away, floored near.
    const StepLaw adaptive = StepLaw::adaptive(AdaptiveParameters{});
    EXPECT_GT(adaptive.incrementDeg(0, 30.0, 0.0), adaptive.incrementDeg(0, 3.0, 0.0));
    EXPECT_EQ(adaptive.incrementDeg(0, 1e-9, 0.0), AdaptiveParameters{}.minDeg);
    EXPECT_EQ(adaptive.incrementDeg(0, 1e-9, 0.3), 0.3);  // the noise floor
}

TEST(StepLaw, RefinementsHalveAndANewPhaseResumesAsTheLawSays) {
    StepLaw c = StepLaw::constant(2.0, 2);
    EXPECT_TRUE(c.refine());
    EXPECT_EQ(c.incrementDeg(0, 10.0, 0.0), 1.0);
    EXPECT_TRUE(c.refine());
    EXPECT_EQ(c.incrementDeg(0, 10.0, 0.0), 0.5);
    EXPECT_FALSE(c.refine());
    EXPECT_EQ(c.incrementDeg(0, 10.0, 0.0), 0.5);
    // Hybrid's fine phase: the constant law resumes at half of where it was, for one pass.
    StepLaw fine = StepLaw::constant(2.0, 2);
    EXPECT_EQ(fine.stop(), StepLaw::Stop::NoJointImproves);
    fine.resumeFrom(c);
    EXPECT_EQ(fine.incrementDeg(0, 10.0, 0.0), 0.25);
    EXPECT_FALSE(fine.refine());
    EXPECT_FALSE(fine.keepsDirections());
    EXPECT_EQ(fine.stop(), StepLaw::Stop::OnePass);
    fine.restart();
    EXPECT_EQ(fine.stop(), StepLaw::Stop::NoJointImproves);
    // The adaptive law resumes at full scale without the first-step cap.
    AdaptiveParameters ap;
    ap.initialDeg = 1.0;
    StepLaw a = StepLaw::adaptive(ap);
    EXPECT_EQ(a.incrementDeg(0, 40.0, 0.0), 1.0);
    StepLaw b = StepLaw::adaptive(ap);
    b.resumeFrom(a);
    EXPECT_GT(b.incrementDeg(0, 40.0, 0.0), 1.0);
    EXPECT_TRUE(b.keepsDirections());
    EXPECT_EQ(b.stop(), StepLaw::Stop::AtTolerance);
}

TEST(CoordinateSearch, FixedAndAdaptiveAreOneSearchWithTwoLaws) {
    ModelRobot w;
    Plan plan;
    simpleGeometry(w, plan, -12.0, 8.0);
    for (const StrategyName& k : {StrategyName("fixed"), StrategyName("adaptive")}) {
        RunParameters p;
        p.workflow = WorkflowKind::AlignMove;
        p.strategy = k;
        PlacementWorkflow wf(plan, w.idealKnowledge(), p);
        const auto* search = dynamic_cast<const CoordinateSearch*>(&wf.strategy());
        ASSERT_NE(search, nullptr) << toString(k);
        EXPECT_EQ(search->law().stop(), k == StrategyName("fixed") ? StepLaw::Stop::NoJointImproves
                                                                  : StepLaw::Stop::AtTolerance);
    }
    // The constant law on a bowl: every trial is one increment from the best, and the search
    // ends within one increment per joint of the minimum, back at the best point.
    const Joint2 xs(-27.3, 19.1);
    Joint2 x(0, 0);
    CoordinateSearch fixed(StepLaw::constant(1.0, 0));
    const int n = driveBowl(fixed, x, xs);
    EXPECT_LT(n, 1000);
    EXPECT_LE(std::abs(x(0) - xs(0)), 0.5 + 1e-9);
    EXPECT_LE(std::abs(x(1) - xs(1)), 0.5 + 1e-9);
    // ... and with halvings it refines by 2^-h.
    Joint2 y(0, 0);
    CoordinateSearch refined(StepLaw::constant(1.0, 4));
    driveBowl(refined, y, xs);
    EXPECT_LE((y - xs).norm(), std::sqrt(2.0) * 0.5 / 16.0 + 1e-9);
    // The adaptive law needs fewer trials for the same problem and a finer result.
    Joint2 z(0, 0);
    CoordinateSearch adaptive(StepLaw::adaptive(AdaptiveParameters{}), 0.0);
    const int m = driveBowl(adaptive, z, xs);
    EXPECT_LT(m, n);
    EXPECT_LT((z - xs).norm(), (x - xs).norm());
}

TEST(CoordinateSearch, RefusedReturnEndsWhereTheRobotIs) {
    // Both laws: when the command back to the best point is refused, the search ends at once
    // where the robot is (no further trial, no refinement left). The misalignment shown is
    // offset so that the adaptive law ends by failing trials, away from its best point.
    for (const StepLaw& law : {StepLaw::constant(1.0, 5), StepLaw::adaptive(AdaptiveParameters{})}) {
        CoordinateSearch s(law, 0.0);
        const Joint2 xs(2.2, -1.7);
        Joint2 x(0, 0), best = x;
        s.start(x, bowl(x, xs, 10.0));
        bool refusedReturn = false;
        for (int n = 0; n < 1000 && !refusedReturn; ++n) {
            const StrategyDecision d = s.decide();
            ASSERT_FALSE(d.done) << "the search ends away from its best point: it returns first";
            if (d.targetDeg == best && x != best) {
                // A trial never goes to the best point itself: this is the return. Refuse it.
                s.refused();
                refusedReturn = true;
                break;
            }
            x = d.targetDeg;
            const Evaluation e = bowl(x, xs, 10.0);
            if (e.objective < bowl(best, xs).objective) best = x;
            s.observe(x, e);
        }
        ASSERT_TRUE(refusedReturn);
        const StrategyDecision end = s.decide();
        EXPECT_TRUE(end.done);
        EXPECT_EQ(end.targetDeg, x);
    }
}
