// Issue 11, defect 2: through a proxy that repeats the last pose with fresh timestamps and
// status OK, the controller kept commanding motions (88 translations, 400 rotations). Every
// run now passes the safety supervisor (control/safety/SafetySupervisor.h): a frozen stream
// halts it with tracker-frozen within a motion or two of the freeze, and nothing moves after
// the halt. Also: a robot that does not move, NaN poses, and the station's safety model.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "devices/DeviceFactory.h"
#include "devices/ForwardingDevices.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/Station.h"

using namespace vrcm;

namespace {

// Once armed, after `after` more samples it repeats the last OK pose for ever, with fresh
// timestamps and status OK (the defect's proxy).
class FrozenTracker : public TrackerWrapper {
  public:
    using TrackerWrapper::TrackerWrapper;
    std::optional<TrackerSample> nextSample(double timeoutS) override {
        std::optional<TrackerSample> s = TrackerWrapper::nextSample(timeoutS);
        if (!s) return s;
        if (armed_ && left_-- <= 0) {
            if (!frozen) frozenAtMotion = motions ? motions->load() : 0;
            frozen = true;
            s->status = ToolStatus::Ok;
            s->sensorToTracker = last_;
            return s;
        }
        if (s->status == ToolStatus::Ok) last_ = s->sensorToTracker;
        return s;
    }
    void arm(int after) {
        armed_ = true;
        left_ = after;
    }
    bool frozen = false;
    int frozenAtMotion = 0;
    const std::atomic<int>* motions = nullptr;

  private:
    bool armed_ = false;
    int left_ = 0;
    Pose last_ = Pose::Identity();
};

// Counts the motions that reach the robot; `stuck` makes a completed stage move do nothing.
class CountingRobot : public RobotWrapper {
  public:
    using RobotWrapper::RobotWrapper;
    MotionResult moveStage(const Vector3d& dq) override {
        ++motions;
        if (stuckAfter >= 0 && motions > stuckAfter) {
            unmoved.push_back({RequestKind::MoveStage, dq.norm()});
            return RobotWrapper::moveStage(Vector3d::Zero());
        }
        return RobotWrapper::moveStage(dq);
    }
    MotionResult rotate(double a, double b) override {
        ++motions;
        if (stuckAfter >= 0 && motions > stuckAfter) {
            unmoved.push_back({RequestKind::Rotate, std::hypot(a, b)});
            return RobotWrapper::rotate(0, 0);
        }
        return RobotWrapper::rotate(a, b);
    }
    // The motions commanded while stuck: kind and size (mm, deg), in order.
    std::vector<std::pair<RequestKind, double>> unmoved;
    MotionResult insert(double d) override {
        ++motions;
        return RobotWrapper::insert(d);
    }
    std::atomic<int> motions{0};
    int stuckAfter = -1;
};

// Returns NaN poses (status OK) from the `at`-th sample after arming.
class NanTracker : public TrackerWrapper {
  public:
    using TrackerWrapper::TrackerWrapper;
    std::optional<TrackerSample> nextSample(double timeoutS) override {
        std::optional<TrackerSample> s = TrackerWrapper::nextSample(timeoutS);
        if (s && armed && n++ == at) s->sensorToTracker.translation().x() = std::numeric_limits<double>::quiet_NaN();
        return s;
    }
    bool armed = false;
    int at = 0;

  private:
    int n = 0;
};

struct Bench {
    std::unique_ptr<DeviceSet> devices;
    StationSetup setup;
};

Bench bench(const std::string& scenario, WorkflowKind w, unsigned long long seed) {
    const Scenario sc = loadScenario(scenario);
    DeviceContext c;
    c.scenario = sc;
    c.seed = seed;
    Bench b;
    b.devices = makeDevices("sim", "sim", c).value();
    RunParameters p;
    p.workflow = w;
    b.setup = StationSetup::forScenario(sc, p);
    b.setup.seed = seed;
    return b;
}

}  // namespace

TEST(SafetySession, AFrozenStreamHaltsTheRunWithinTwoMotions) {
    for (const char* scenario : {"default", "table1-set2"}) {
        for (WorkflowKind w : {WorkflowKind::AlignMove, WorkflowKind::VirtualRcm, WorkflowKind::Hybrid}) {
            for (int after : {0, 20, 100}) {
                SCOPED_TRACE(std::string(scenario) + " " + toString(w) + " frozen after " + std::to_string(after) +
                             " samples");
                Bench b = bench(scenario, w, 2);
                FrozenTracker tracker(b.devices->tracker());
                CountingRobot robot(b.devices->robot());
                tracker.motions = &robot.motions;
                b.setup.tracker = &tracker;
                b.setup.robot = &robot;
                Result<PreparedRun> run = prepareRun(*b.devices, b.setup);
                ASSERT_TRUE(run) << run.message();
                ASSERT_NE(run->session(), nullptr);
                tracker.arm(after);  // after the calibrations: the run's own samples
                int motionsAtHalt = -1;
                const RunResult r = run->run([&](const StepEvent& e) {
                    if (e.finished && motionsAtHalt < 0) motionsAtHalt = robot.motions.load();
                });
                ASSERT_TRUE(tracker.frozen);
                // Before: not-converged or ok after 88 translations / 400 rotations on a frozen pose.
                EXPECT_EQ(r.status, RunStatus::TrackerFrozen) << r.message;
                EXPECT_NE(r.message.find("same pose, to the bit"), std::string::npos) << r.message;
                EXPECT_LE(robot.motions.load() - tracker.frozenAtMotion, 2);
                EXPECT_EQ(robot.motions.load(), motionsAtHalt);  // nothing after the halt
                EXPECT_EQ(r.steps.insertion, 0);
            }
        }
    }
}

TEST(SafetySession, ARobotThatStopsMovingHaltsWithMotionMismatch) {
    for (WorkflowKind w : {WorkflowKind::AlignMove, WorkflowKind::VirtualRcm, WorkflowKind::Hybrid}) {
        SCOPED_TRACE(toString(w));
        Bench b = bench("table1-set1", w, 1);
        CountingRobot robot(b.devices->robot());
        b.setup.robot = &robot;
        Result<PreparedRun> run = prepareRun(*b.devices, b.setup);
        ASSERT_TRUE(run) << run.message();
        robot.stuckAfter =
            robot.motions.load() + 3;  // three of the run's motions, then nothing moves
        const RunResult r = run->run();
        EXPECT_EQ(r.status, RunStatus::MotionMismatch) << r.message;
        // Near the patient the first motions may be below what the readings resolve (a fraction
        // of a degree under FOB noise), so how many pass unseen depends on the path; but the
        // motion that halts is the first one as large: no motion of its kind at least as large
        // went unseen before it.
        ASSERT_FALSE(robot.unmoved.empty());
        const auto [kind, size] = robot.unmoved.back();
        for (size_t k = 0; k + 1 < robot.unmoved.size(); ++k) {
            if (robot.unmoved[k].first == kind) {
                EXPECT_LT(robot.unmoved[k].second, size)
                    << "motion " << k << " of the stuck robot went unseen, " << r.message;
            }
        }
    }
}

TEST(SafetySession, ANanPoseReportedOkHaltsWithTrackerInvalid) {
    Bench b = bench("skewed", WorkflowKind::Hybrid, 1);
    NanTracker tracker(b.devices->tracker());
    b.setup.tracker = &tracker;
    Result<PreparedRun> run = prepareRun(*b.devices, b.setup);
    ASSERT_TRUE(run) << run.message();
    tracker.armed = true;
    tracker.at = 50;
    const RunResult r = run->run();
    EXPECT_EQ(r.status, RunStatus::TrackerInvalid) << r.message;
    EXPECT_EQ(std::string(toString(r.status)), "tracker-invalid");
}

TEST(SafetySession, TheStationGivesTheSupervisorTheDevicesModels) {
    Bench b = bench("skewed", WorkflowKind::Hybrid, 1);
    Result<PreparedRun> run = prepareRun(*b.devices, b.setup);
    ASSERT_TRUE(run) << run.message();
    const SafetyModel& m = run->session()->safety().model();
    const Scenario sc = loadScenario("skewed");
    EXPECT_EQ(m.stageExecutionError, sc.robot.stage.executionError);
    EXPECT_EQ(m.rotationExecutionError, sc.robot.rotationStage.executionError);
    EXPECT_EQ(m.stageTravelMm(0), sc.robot.stage.limitsMm[0].max - sc.robot.stage.limitsMm[0].min);
    EXPECT_EQ(m.trackerPositionRmsMm, sc.tracker.positionRmsMm);
    EXPECT_GT(m.stageResidualMm, 0.0);  // simulated calibration: its fit's residual
    EXPECT_EQ(m.boundMm, b.setup.params.excursionBoundMm);
    // A healthy run passes it.
    const RunResult r = run->run();
    EXPECT_EQ(r.status, RunStatus::Ok) << r.message;
}
