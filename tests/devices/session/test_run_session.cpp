// RunSession against the simulated world: motion accounting checked at the Robot interface,
// the excursion bound checked against ground truth at every step near the patient (with
// tracker noise), dropouts and occlusion ending as tracker-lost, refused motions ending with
// their reason, stop and E-stop from another thread, determinism per seed.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "devices/ForwardingDevices.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/RunSession.h"
#include "devices/sim/CalibrationSimulated.h"
#include "devices/sim/SimulatedWorld.h"
#include "devices/studies/Study.h"

using namespace vrcm;

namespace {

// Forwards to a robot and counts what reaches it.
class CountingRobot : public RobotWrapper {
  public:
    using RobotWrapper::RobotWrapper;
    MotionResult moveStage(const Vector3d& dq) override {
        ++stage;
        return RobotWrapper::moveStage(dq);
    }
    MotionResult rotate(double a, double b) override {
        ++rotations;
        return RobotWrapper::rotate(a, b);
    }
    MotionResult insert(double d) override {
        ++insertions;
        return RobotWrapper::insert(d);
    }
    std::atomic<int> stage{0}, rotations{0}, insertions{0};
};

// A tracker that goes out of view for good after `okSamples` samples (an occlusion).
class OccludedTracker : public TrackerWrapper {
  public:
    OccludedTracker(Tracker& t, int okSamples) : TrackerWrapper(t), left_(okSamples) {}
    std::optional<TrackerSample> nextSample(double timeoutS) override {
        std::optional<TrackerSample> s = TrackerWrapper::nextSample(timeoutS);
        if (s && left_-- <= 0) {
            s->status = ToolStatus::OutOfView;
            s->sensorToTracker = Pose::Identity();
        }
        return s;
    }

  private:
    int left_;
};

Plan planOf(const Scenario& s) {
    Plan p;
    p.entryMm = s.plan.entryMm;
    p.targetMm = s.plan.targetMm;
    return p;
}

}  // namespace

TEST(RunSession, HybridRunIsOkAndEveryMotionIsCounted) {
    const Scenario sc = loadScenario("default");
    for (unsigned long long seed : {1ull, 2ull, 3ull}) {
        SimulatedWorld world(sc, seed);
        world.connectAndEnable();
        const CalibrationSet cal = idealCalibrations(world);
        CountingRobot robot(world.robot());
        RunParameters p;
        RunSession s(world.tracker(), robot, planOf(sc), cal.tool, cal.stage, p, &world, &world.clock(), sc.name);
        int events = 0, lastRot = 0;
        const RunResult r = s.run([&](const StepEvent& e) {
            EXPECT_EQ(e.index, events++);
            EXPECT_GE(e.steps.rotation, lastRot);
            lastRot = e.steps.rotation;
            EXPECT_TRUE(e.haveTruth);
        });
        ASSERT_EQ(r.status, RunStatus::Ok) << r.message;
        EXPECT_TRUE(r.converged);
        EXPECT_EQ(r.steps.rotation, robot.rotations.load());
        EXPECT_EQ(r.steps.translation, robot.stage.load());
        EXPECT_EQ(r.steps.insertion, robot.insertions.load());
        EXPECT_GE(r.steps.insertion, 1);
        // Metrics are the ground truth's.
        EXPECT_NEAR(r.finalAngleErrorDeg, angleErrorDeg(world.axisInTracker(), planOf(sc)), 1e-12);
        EXPECT_NEAR(r.finalTargetDisplacementMm, (world.tipInTracker() - sc.plan.targetMm).norm(), 1e-12);
        EXPECT_NEAR(r.initialAngleErrorDeg, 20.0, 0.01);  // the default scenario's design
        EXPECT_GT(r.simTimeS, 0.0);
        EXPECT_TRUE(s.finished());
        const StepEvent again = s.step();
        EXPECT_TRUE(again.finished);
        EXPECT_EQ(again.status, RunStatus::Ok);
    }
}

TEST(RunSession, SameSeedSameRun) {
    const Scenario sc = loadScenario("table1-set2");
    RunParameters p;
    const RunResult a = runSimulated(sc, p, CalibrationMode::Simulate, 5).result;
    const RunResult b = runSimulated(sc, p, CalibrationMode::Simulate, 5).result;
    const RunResult c = runSimulated(sc, p, CalibrationMode::Simulate, 6).result;
    EXPECT_EQ(a.status, RunStatus::Ok);
    EXPECT_EQ(a.steps.rotation, b.steps.rotation);
    EXPECT_EQ(a.steps.samples, b.steps.samples);
    EXPECT_EQ(a.finalAngleErrorDeg, b.finalAngleErrorDeg);
    EXPECT_EQ(a.finalTargetDisplacementMm, b.finalTargetDisplacementMm);
    EXPECT_EQ(a.simTimeS, b.simTimeS);
    EXPECT_NE(a.finalTargetDisplacementMm, c.finalTargetDisplacementMm);
}

TEST(RunSession, ExcursionBoundHoldsAtEveryStepWithTrackerNoise) {
    // Ground truth after every step of the phases near the patient. The controller estimates
    // the tip's offset and lever from noisy readings with a 2-standard-error margin and a 1.25
    // safety factor, so with these seeds the bound must hold at every step.
    for (const char* name : {"default", "skewed"}) {
        const Scenario sc = loadScenario(name);
        for (WorkflowKind w : {WorkflowKind::VirtualRcm, WorkflowKind::Hybrid}) {
            for (const StrategyName& st : allStrategies()) {
                for (unsigned long long seed : {1ull, 2ull}) {
                    RunParameters p;
                    p.workflow = w;
                    p.strategy = st;
                    double worst = 0.0;
                    bool near = false;
                    const RunResult r = runSimulated(sc, p, CalibrationMode::Ideal, seed, [&](const StepEvent& e) {
                        if (e.phase == "fine" || e.phase == "final") near = true;
                        if (near && e.steps.insertion == 0) worst = std::max(worst, e.trueTipToEntryMm);
                    }).result;
                    SCOPED_TRACE(std::string(name) + " " + toString(w) + " " + toString(st) + " seed " +
                                 std::to_string(seed));
                    ASSERT_EQ(r.status, RunStatus::Ok) << r.message;
                    EXPECT_TRUE(near);
                    EXPECT_LE(worst, p.excursionBoundMm);
                }
            }
        }
    }
}

// The excursion report (RunResult's excursion figures, `vrcm run --json` "safety"). With a
// noise-free tracker and the true tool calibration the controller's tip is the true tip: both
// come from the same pose, so they differ by rounding only (coordinates of a few hundred mm,
// a handful of operations and a 3-sample mean of identical poses: about 1e-13 mm), and the true
// figure (taken at the end of every motion of the fine phase) and the estimated one (taken from
// the reading after each of those motions) see the same poses. 1e-9 mm is far above rounding
// and far below any real difference.
TEST(RunSession, ExcursionReportMatchesTheTruthWithoutNoise) {
    Scenario sc = loadScenario("default");
    sc.tracker.positionRmsMm = 0.0;
    sc.tracker.orientationRmsDeg = 0.0;
    for (WorkflowKind w : {WorkflowKind::VirtualRcm, WorkflowKind::Hybrid}) {
        RunParameters p;
        p.workflow = w;
        // Noise-free, the jacobian strategy's coarse solve lands on the path and Hybrid's fine
        // phase would not rotate at all: the adaptive search's fine steps displace the tip.
        if (w == WorkflowKind::Hybrid) p.strategy = StrategyName("adaptive");
        double worstAfterFine = 0.0;  // ground truth after every step from the fine phase on
        bool near = false;
        const RunResult r = runSimulated(sc, p, CalibrationMode::Ideal, 3, [&](const StepEvent& e) {
                                if (e.phase == "fine") near = true;
                                if (near && e.steps.insertion == 0)
                                    worstAfterFine = std::max(worstAfterFine, e.trueTipToEntryMm);
                            }).result;
        SCOPED_TRACE(toString(w));
        ASSERT_EQ(r.status, RunStatus::Ok) << r.message;
        EXPECT_TRUE(r.haveVirtualRcm);
        EXPECT_EQ(r.excursionBoundMm, p.excursionBoundMm);
        EXPECT_GT(r.maxExcursionMm, 0.0);
        EXPECT_LE(r.maxExcursionMm, p.excursionBoundMm);
        EXPECT_NEAR(r.maxExcursionMm, r.maxEstimatedExcursionMm, 1e-9);
        // The true tool and no field: the tip rests on the entry itself.
        EXPECT_NEAR(r.maxExcursionFromRestMm, r.maxExcursionMm, 1e-9);
        // Its samples are a subset of the steps' (every motion ends a step).
        EXPECT_LE(r.maxExcursionMm, worstAfterFine + 1e-12);
    }
}

namespace {

// A run with the true tool, seed 1, and the worst true tip-to-entry distance the fine phase's
// rotations and translations (before the insertion) left.
RunResult runWatchingTheFinePhase(const Scenario& sc, const RunParameters& p, double& worstMm) {
    worstMm = 0.0;
    bool fine = false;
    return runSimulated(sc, p, CalibrationMode::Ideal, 1,
                        [&](const StepEvent& e) {
                            if (e.phase == "fine") fine = true;
                            if (fine && (e.action == "rotate" || e.action == "translate") &&
                                e.steps.insertion == 0)
                                worstMm = std::max(worstMm, e.trueTipToEntryMm);
                        })
        .result;
}

}  // namespace

// A true excursion the controller cannot see: the figures are reported as they are, the true one
// above the bound included (nothing is clipped to it, and it is not the estimate). A static field
// uniform over the working volume (correlation length 10 m: it varies by about 5 * 300 / 10000 =
// 0.15 mm across the 300 mm volume) reads every point |b| = its RMS = 5 mm off; no calibration sees
// it (a uniform offset cancels in pivot, spin and stage) and no reading averages it away, so while
// the controller holds its estimated tip on the (world) entry the true tip is |b| from it:
// X >= |b| - Y - (tip calibration error, reading noise, the field's variation: under 1 mm), far
// above the 2 mm bound. (Before issue 10's better pivot this test used the simulated calibration's
// tip error against a 0.8 mm bound; that error is now about 0.17 mm and no longer exceeds it.)
// The excursion from the point the tip rested on (the true point read as the entry, |b| off it)
// is what the controller bounds: it stays within the bound.
TEST(RunSession, ExcursionReportIsHonestWhenTheBoundIsExceededUnseen) {
    Scenario sc = loadScenario("default");
    DistortionSpec uniform;
    uniform.positionRmsMm = 5.0;
    uniform.orientationRmsDeg = 0.0;
    uniform.correlationLengthMm = 10000.0;
    uniform.seed = 1;
    sc.tracker.distortion = uniform;
    RunParameters p;
    p.workflow = WorkflowKind::VirtualRcm;
    double worst = 0.0;
    const RunResult r = runWatchingTheFinePhase(sc, p, worst);
    EXPECT_EQ(r.excursionBoundMm, p.excursionBoundMm);
    EXPECT_GT(r.maxExcursionMm, r.excursionBoundMm) << toString(r.status) << ": " << r.message;
    EXPECT_GE(r.maxExcursionMm, uniform.positionRmsMm - r.maxEstimatedExcursionMm - 1.0);
    EXPECT_GT(r.maxEstimatedExcursionMm, 0.0);
    EXPECT_LE(r.maxEstimatedExcursionMm, r.excursionBoundMm);
    EXPECT_GT(r.maxExcursionFromRestMm, 0.0);
    EXPECT_LE(r.maxExcursionFromRestMm, r.excursionBoundMm);
    EXPECT_GE(worst, r.maxExcursionMm - 1e-12);
}

// A controller told a wrong prior (maxLeverMm 1: the tip 1 mm from the rotation axes, where it
// is about 40 mm off) takes its first rotation of each joint at the skin as if it barely moved
// the tip: the true excursion passes the bound and is reported as it is (nothing is clipped to
// it). Noise-free with the true tool, the resting point is the entry: the excursion from it is
// X, and the steps' own truth show it too.
TEST(RunSession, ExcursionReportIsHonestWhenTheBoundIsBroken) {
    Scenario sc = loadScenario("default");
    sc.tracker.positionRmsMm = 0.0;
    sc.tracker.orientationRmsDeg = 0.0;
    RunParameters p;
    p.workflow = WorkflowKind::VirtualRcm;
    p.maxLeverMm = 1.0;
    double worst = 0.0;
    const RunResult r = runWatchingTheFinePhase(sc, p, worst);
    EXPECT_EQ(r.excursionBoundMm, 2.0);
    EXPECT_GT(r.maxExcursionMm, r.excursionBoundMm) << toString(r.status) << ": " << r.message;
    EXPECT_GT(r.maxEstimatedExcursionMm, r.excursionBoundMm);
    EXPECT_NEAR(r.maxExcursionFromRestMm, r.maxExcursionMm, 1e-9);
    EXPECT_GE(worst, r.maxExcursionMm - 1e-12);
}

// The article's own search on Table I's three sets, noise-free (exact tracker, exact motions,
// the true tool and stage): Hybrid's fine phase takes Table I's "+2"/"+3" rotations, and
// Virtual RCM, which turns by the same increments with a compensation after each, needs about
// Align/Move's rotations (Table I: equal); the excursion bound may shorten the first steps
// near the patient while the levers are not yet known, which is all the difference allowed.
TEST(RunSession, FixedSearchOnTable1SetsMatchesTheArticlesStepStructure) {
    for (const char* name : {"table1-set1", "table1-set2", "table1-set3"}) {
        SCOPED_TRACE(name);
        Scenario sc = loadScenario(name);
        sc.tracker.positionRmsMm = 0.0;
        sc.tracker.orientationRmsDeg = 0.0;
        sc.robot.stage.executionError = 0.0;
        sc.robot.rotationStage.executionError = 0.0;
        int rotations[3] = {0, 0, 0};
        for (WorkflowKind w : allWorkflows()) {
            RunParameters p;
            p.workflow = w;
            p.strategy = StrategyName("fixed");
            const RunResult r = runSimulated(sc, p, CalibrationMode::Ideal, 1).result;
            ASSERT_EQ(r.status, RunStatus::Ok) << toString(w) << ": " << r.message;
            rotations[static_cast<int>(w)] = r.steps.rotation;
            if (w == WorkflowKind::Hybrid) {
                const int fine = r.steps.rotation - r.steps.coarseRotation;
                EXPECT_GE(fine, 2);
                EXPECT_LE(fine, 3);
            }
        }
        const int alignMove = rotations[static_cast<int>(WorkflowKind::AlignMove)];
        const int virtualRcm = rotations[static_cast<int>(WorkflowKind::VirtualRcm)];
        EXPECT_LE(virtualRcm, 1.3 * alignMove) << "align/move " << alignMove;
        EXPECT_GE(virtualRcm, alignMove - 2) << "align/move " << alignMove;
    }
}

TEST(RunSession, AlignMoveHasNoExcursionAtTheSkin) {
    const Scenario sc = loadScenario("default");
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    const RunResult r = runSimulated(sc, p, CalibrationMode::Ideal, 1).result;
    ASSERT_EQ(r.status, RunStatus::Ok) << r.message;
    EXPECT_FALSE(r.haveVirtualRcm);
    EXPECT_EQ(r.excursionBoundMm, p.excursionBoundMm);
    EXPECT_EQ(r.maxExcursionMm, 0.0);
    EXPECT_EQ(r.maxExcursionFromRestMm, 0.0);
    EXPECT_EQ(r.maxEstimatedExcursionMm, 0.0);
}

TEST(RunSession, DropoutsAreSkippedAndPermanentLossEndsTheRun) {
    Scenario sc = loadScenario("default");
    RunParameters p;
    sc.tracker.dropoutProbability = 0.3;  // samples out of view are skipped
    EXPECT_EQ(runSimulated(sc, p, CalibrationMode::Ideal, 1).result.status, RunStatus::Ok);

    sc.tracker.dropoutProbability = 1.0;  // never visible
    const RunResult lost = runSimulated(sc, p, CalibrationMode::Ideal, 1).result;
    EXPECT_EQ(lost.status, RunStatus::TrackerLost);
    EXPECT_EQ(lost.message,
              "no OK tracker sample within the timeout");  // the simulator's link has no problem
    EXPECT_EQ(lost.steps.rotation, 0);
    EXPECT_GE(lost.simTimeS, p.sensing.timeoutS);  // it waited for the timeout first

    // Occlusion in the middle of the run.
    sc.tracker.dropoutProbability = 0.0;
    SimulatedWorld world(sc, 1);
    world.connectAndEnable();
    const CalibrationSet cal = idealCalibrations(world);
    OccludedTracker tracker(world.tracker(), 40);
    RunSession s(tracker, world.robot(), planOf(sc), cal.tool, cal.stage, p, &world, &world.clock());
    const RunResult r = s.run();
    EXPECT_EQ(r.status, RunStatus::TrackerLost);
    EXPECT_GT(r.steps.rotation, 0);
    EXPECT_EQ(r.steps.insertion, 0);
}

// A tracker link that refused what it was sent (a bad CRC, say) and then delivers nothing: the
// run ends tracker-lost and says why, from the link's lastProblem() (issue 12, defect 4).
class BrokenLinkTracker : public TrackerWrapper {
  public:
    BrokenLinkTracker(Tracker& t, int samples) : TrackerWrapper(t), left_(samples) {}
    std::optional<TrackerSample> nextSample(double timeoutS) override {
        if (left_-- > 0) return TrackerWrapper::nextSample(timeoutS);
        broken_ = true;
        (void)TrackerWrapper::nextSample(timeoutS);  // time passes; what came is refused
        return std::nullopt;
    }
    Status lastProblem() const override {
        if (!broken_) return Status::success();
        return Status::failure(ErrorKind::Protocol,
                               "tracker 127.0.0.1:18944: TRANSFORM NeedleToTracker: CRC mismatch");
    }

  private:
    int left_;
    bool broken_ = false;
};

TEST(RunSession, TrackerLostSaysWhatTheLinkMet) {
    const Scenario sc = loadScenario("default");
    RunParameters p;
    SimulatedWorld world(sc, 1);
    world.connectAndEnable();
    const CalibrationSet cal = idealCalibrations(world);
    BrokenLinkTracker tracker(world.tracker(), 40);
    RunSession s(tracker, world.robot(), planOf(sc), cal.tool, cal.stage, p, &world,
                 &world.clock());
    const RunResult r = s.run();
    ASSERT_EQ(r.status, RunStatus::TrackerLost);
    EXPECT_NE(r.message.find("no OK tracker sample within the timeout"), std::string::npos)
        << r.message;
    EXPECT_NE(
        r.message.find(
            "the tracker link: tracker 127.0.0.1:18944: TRANSFORM NeedleToTracker: CRC mismatch"),
        std::string::npos)
        << r.message;
}

TEST(RunSession, RefusedMotionsEndWithTheirReason) {
    Scenario sc = loadScenario("default");
    RunParameters p;
    // A stage that cannot reach the entry: the approach move is refused.
    for (int i = 0; i < 3; ++i) sc.robot.stage.limitsMm[static_cast<size_t>(i)] = Range{sc.robot.stage.startMm(i) - 2.0, sc.robot.stage.startMm(i) + 2.0};
    const RunResult limit = runSimulated(sc, p, CalibrationMode::Ideal, 1).result;
    EXPECT_EQ(limit.status, RunStatus::Limit);
    EXPECT_FALSE(limit.message.empty());
    EXPECT_EQ(limit.steps.insertion, 0);

    // A robot that is connected but not enabled refuses every motion.
    const Scenario good = loadScenario("default");
    SimulatedWorld world(good, 1);
    (void)world.tracker().request(DeviceRequest::Connect);
    (void)world.tracker().request(DeviceRequest::Enable);
    (void)world.robot().request(DeviceRequest::Connect);
    const CalibrationSet cal = idealCalibrations(world);
    RunSession s(world.tracker(), world.robot(), planOf(good), cal.tool, cal.stage, p, &world, &world.clock());
    const RunResult r = s.run();
    EXPECT_EQ(r.status, RunStatus::NotEnabled);
    EXPECT_EQ(r.steps.rotation, 1);  // the refused command is counted, nothing else follows
}

TEST(RunSession, EmergencyStopFromAnotherThreadEndsTheRun) {
    const Scenario sc = loadScenario("default");
    SimulatedWorld world(sc, 1);
    world.connectAndEnable();
    const CalibrationSet cal = idealCalibrations(world);
    CountingRobot robot(world.robot());
    RunSession s(world.tracker(), robot, planOf(sc), cal.tool, cal.stage, RunParameters{}, &world, &world.clock());
    int rotationsAtStop = -1;
    const RunResult r = s.run([&](const StepEvent& e) {
        if (rotationsAtStop < 0 && e.steps.rotation >= 2) {
            rotationsAtStop = robot.rotations.load();
            std::thread t([&] { s.emergencyStop(); });
            t.join();
        }
    });
    EXPECT_EQ(r.status, RunStatus::Estop);
    EXPECT_EQ(robot.rotations.load(), rotationsAtStop);  // no motion after the E-stop
    EXPECT_NE(world.robot().state(), DeviceState::Enabled);  // Robot::stop() was called
}

TEST(RunSession, EmergencyStopDuringARealTimeRunDoesNotWaitForTheRun) {
    // Real-time pacing: the run would take many seconds; the E-stop from the main thread
    // reaches Robot::stop() at once and the worker's run ends with status estop.
    const Scenario sc = loadScenario("default");
    SimulatedWorld world(sc, 1);
    world.connectAndEnable();
    world.clock().setRealTimePacing(true, 1.0);
    const CalibrationSet cal = idealCalibrations(world);
    RunSession s(world.tracker(), world.robot(), planOf(sc), cal.tool, cal.stage, RunParameters{}, &world, &world.clock());
    std::atomic<int> steps{0};
    RunResult r;
    std::thread worker([&] { r = s.run([&](const StepEvent&) { ++steps; }); });
    while (steps.load() < 3) std::this_thread::yield();
    s.emergencyStop();
    worker.join();
    EXPECT_EQ(r.status, RunStatus::Estop);
    EXPECT_EQ(r.steps.insertion, 0);
    EXPECT_NE(world.robot().state(), DeviceState::Enabled);
}

TEST(RunSession, RequestStopEndsAsStopped) {
    const Scenario sc = loadScenario("default");
    SimulatedWorld world(sc, 1);
    world.connectAndEnable();
    const CalibrationSet cal = idealCalibrations(world);
    RunSession s(world.tracker(), world.robot(), planOf(sc), cal.tool, cal.stage, RunParameters{}, &world, &world.clock());
    s.step();
    s.requestStop();
    const StepEvent e = s.step();
    EXPECT_TRUE(e.finished);
    EXPECT_EQ(e.status, RunStatus::Stopped);
    EXPECT_EQ(s.result().status, RunStatus::Stopped);
}

TEST(RunSession, BadParametersAreRefusedBeforeAnythingMoves) {
    const Scenario sc = loadScenario("default");
    SimulatedWorld world(sc, 1);
    world.connectAndEnable();
    const CalibrationSet cal = idealCalibrations(world);
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    p.heuristic = HeuristicKind::Distance;
    EXPECT_THROW(RunSession(world.tracker(), world.robot(), planOf(sc), cal.tool, cal.stage, p, &world),
                 Failure);
    Plan same = planOf(sc);
    same.targetMm = same.entryMm;
    EXPECT_THROW(RunSession(world.tracker(), world.robot(), same, cal.tool, cal.stage, RunParameters{}, &world),
                 Failure);
    EXPECT_EQ(world.joints().alphaDeg, simStartJoints(sc.robot).alphaDeg);
}

TEST(Study, MonteCarloStatisticsAndTable1Layout) {
    const Scenario sc = loadScenario("table1-set1");
    RunParameters p;
    const MonteCarloResult m = runMonteCarlo(sc, p, CalibrationMode::Ideal, 8, 1, 2);
    EXPECT_EQ(m.runs.size(), 8u);
    EXPECT_EQ(m.ok, 8);
    EXPECT_EQ(m.angleErrorDeg.n, 8);
    EXPECT_LE(m.angleErrorDeg.median, m.angleErrorDeg.p95);
    // Trial i uses seed 1 + i: the same as a single run with that seed.
    const RunResult third = runSimulated(sc, p, CalibrationMode::Ideal, 3).result;
    EXPECT_EQ(m.runs[2].finalTargetDisplacementMm, third.finalTargetDisplacementMm);
    const Statistic s = summarize({4, 1, 3, 2});
    EXPECT_DOUBLE_EQ(s.mean, 2.5);
    EXPECT_DOUBLE_EQ(s.median, 2.5);
    EXPECT_NEAR(s.sd, std::sqrt(5.0 / 3.0), 1e-12);
    EXPECT_DOUBLE_EQ(s.p95, 3.85);
    EXPECT_EQ(articleTable1(3, WorkflowKind::Hybrid).fineRotation, 3);
    EXPECT_EQ(articleTable1(2, WorkflowKind::AlignMove).rotation, 35);
}
