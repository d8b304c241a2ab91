// The simulated world: forward kinematics against hand-worked values, execution errors and
// limits, lifecycle and stop, tracker noise statistics, rate, latency, dropouts, hand-held
// motions and determinism per seed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

Scenario scenario(const std::string& robot = "{}", const std::string& tracker = R"({"preset": "ideal"})") {
    return parseScenario(R"({"name": "t", "robot": )" + robot + R"(, "tracker": )" + tracker +
                         R"(, "plan": {"entry_mm": [0, 0, -100], "target_mm": [0, 0, -180]}})");
}

Pose read(SimulatedWorld& w) {
    const std::optional<TrackerSample> s = w.tracker().nextSample(1.0);
    EXPECT_TRUE(s.has_value());
    EXPECT_EQ(s->status, ToolStatus::Ok);
    return s->sensorToTracker;
}

void expectNear(const Vector3d& a, const Vector3d& b, double tol = 1e-9) {
    EXPECT_LT((a - b).norm(), tol) << "got (" << a.transpose() << ") expected (" << b.transpose() << ")";
}

const double kS3 = std::sqrt(3.0);

}  // namespace

// ---- kinematics ---------------------------------------------------------------------------

TEST(SimKinematics, SimpleGeometryByHand) {
    SimulatedWorld w(scenario());
    w.connectAndEnable();
    // Start: everything at identity, tip (0,0,-40), base (0,0,60) in the RCM frame.
    expectNear(w.tipInTracker(), Vector3d(0, 0, -40));
    expectNear(w.axisInTracker(), Vector3d(0, 0, -1));
    ASSERT_TRUE(w.robot().moveStage(Vector3d(10, 20, 30)).ok());
    ASSERT_TRUE(w.robot().rotate(90, 0).ok());
    // Rx(90) maps (0,0,-40) to (0,40,0) and (0,0,60) to (0,-60,0).
    expectNear(w.tipInTracker(), Vector3d(10, 60, 30));
    expectNear(w.baseInTracker(), Vector3d(10, -40, 30));
    expectNear(w.axisInTracker(), Vector3d(0, 1, 0));
    const Pose s = read(w);
    expectNear(s.translation(), Vector3d(10, 20, 30));
    EXPECT_TRUE(s.linear().isApprox(rotX(kPi / 2), 1e-12));
    // Rx(90) Ry(90): Ry(90) maps (0,0,-40) to (-40,0,0), which Rx leaves alone.
    ASSERT_TRUE(w.robot().rotate(0, 90).ok());
    expectNear(w.tipInTracker(), Vector3d(-30, 20, 30));
    // Insertion moves tip and base along the needle, not the sensor.
    ASSERT_TRUE(w.robot().insert(10).ok());
    expectNear(w.tipInTracker(), Vector3d(-40, 20, 30));
    expectNear(w.baseInTracker(), Vector3d(60, 20, 30));
    expectNear(w.sensorToTracker().translation(), Vector3d(10, 20, 30));
    const JointValues j = w.joints();
    expectNear(j.stageMm, Vector3d(10, 20, 30));
    EXPECT_DOUBLE_EQ(j.alphaDeg, 90.0);
    EXPECT_DOUBLE_EQ(j.betaDeg, 90.0);
    EXPECT_DOUBLE_EQ(j.depthMm, 10.0);
}

TEST(SimKinematics, SkewedGeometryByHand) {
    // Base: 90 deg about z at (100,0,0); axes a1 = x, a2 at 60 deg from x in the xy plane, a3 = z;
    // scales 2, 1, 0.5; start q = (1, 2, 4); arm: 90 deg about x, at (0,0,-50); sensor at
    // (10,0,0) in the RCM frame.
    SimulatedWorld w(scenario(R"({
        "base": {"translation_mm": [100, 0, 0], "rotation": {"axis": [0, 0, 1], "angle_deg": 90}},
        "stage": {"axes": [[1, 0, 0], [0.5, 0.8660254037844386, 0], [0, 0, 1]], "scale": [2, 1, 0.5],
                  "start_mm": [1, 2, 4]},
        "passive_arm": {"translation_mm": [0, 0, -50], "rotation": {"axis": [1, 0, 0], "angle_deg": 90}},
        "sensor": {"translation_mm": [10, 0, 0]},
        "rotation_stage": {"scale": [1.05, 0.95]}})"));
    w.connectAndEnable();
    // S q = 2*(1,0,0) + 2*(0.5, sqrt3/2, 0) + 2*(0,0,1) = (3, sqrt3, 2).
    // Tip: Rx90 (0,0,-40) = (0,40,0); + (0,0,-50); + S q = (3, 40+sqrt3, -48); Rz90: (-(40+sqrt3), 3, -48) + (100,0,0).
    expectNear(w.tipInTracker(), Vector3d(60 - kS3, 3, -48));
    // Sensor origin: (10,0,0) -> (10,0,-50) -> (13, sqrt3, -48) -> (100 - sqrt3, 13, -48).
    const Pose s = read(w);
    expectNear(s.translation(), Vector3d(100 - kS3, 13, -48));
    const Matrix3d Rz90 = rotationFromAxisAngleDeg(Vector3d::UnitZ(), 90);
    EXPECT_TRUE(s.linear().isApprox(Rz90 * rotX(kPi / 2), 1e-12));
    // Stage matrix R_base * S.
    Matrix3d M;
    M << 0, -kS3 / 2, 0, 2, 0.5, 0, 0, 0, 0.5;
    EXPECT_TRUE(w.stageMatrix().isApprox(M, 1e-12)) << w.stageMatrix();
    // A commanded unit step on axis 1 moves every tracked point by column 1 of M.
    ASSERT_TRUE(w.robot().moveStage(Vector3d(1, 0, 0)).ok());
    expectNear(read(w).translation() - s.translation(), Vector3d(0, 2, 0));
    // Rotation increments are scaled: alpha += 10 * 1.05, beta += 10 * 0.95.
    ASSERT_TRUE(w.robot().rotate(10, 10).ok());
    EXPECT_NEAR(w.joints().alphaDeg, 10.5, 1e-12);
    EXPECT_NEAR(w.joints().betaDeg, 9.5, 1e-12);
    // alpha = 90 (from zero): Rx90 Rx90 (0,0,-40) = (0,0,40); + (0,0,-50) = (0,0,-10);
    // + S q' with q' = (2,2,4): (5, sqrt3, -8); Rz90: (-sqrt3, 5, -8) + (100,0,0).
    ASSERT_TRUE(w.robot().rotate(-10, -10).ok());  // back to zero
    ASSERT_TRUE(w.robot().rotate(90.0 / 1.05, 0).ok());
    EXPECT_NEAR(w.joints().alphaDeg, 90.0, 1e-9);
    EXPECT_NEAR(w.joints().betaDeg, 0.0, 1e-9);
    expectNear(w.tipInTracker(), Vector3d(100 - kS3, 5, -8));
}

TEST(SimKinematics, GroundTruthIsConsistent) {
    const Scenario sc = loadScenario("skewed");
    SimulatedWorld w(sc);
    const ToolCalibration tool = w.trueTool();
    const Pose T = w.sensorToTracker();
    expectNear(T * tool.tipInSensorMm, w.tipInTracker());
    expectNear(T * tool.baseInSensorMm, w.baseInTracker());
    expectNear(T.linear() * tool.axisInSensor(), w.axisInTracker(), 1e-12);
    EXPECT_TRUE(w.stageMatrix().isApprox(simStageMatrix(sc.robot)));
    EXPECT_TRUE(w.rcmToTracker().isApprox(simRcmToTracker(sc.robot, simStartJoints(sc.robot))));
    EXPECT_TRUE((w.rcmToTracker() * sc.robot.sensorToRcm).isApprox(T));
}

// ---- motions, execution errors, limits -----------------------------------------------------

TEST(SimRobot, MotionsTakeStepTimeAndReportCompletionTime) {
    SimulatedWorld w(scenario(R"({"step_time_s": 0.25})"));
    w.connectAndEnable();
    const MotionResult a = w.robot().moveStage(Vector3d(1, 0, 0));
    EXPECT_TRUE(a.ok());
    EXPECT_DOUBLE_EQ(a.completedAtS, 0.25);
    const MotionResult b = w.robot().rotate(1, 1);
    EXPECT_DOUBLE_EQ(b.completedAtS, 0.5);
    EXPECT_DOUBLE_EQ(w.clock().nowS(), 0.5);
}

TEST(SimRobot, ExecutionErrorsFollowTheirSigma) {
    // dq executes as dq (1 + e), e ~ N(0, 0.02^2): over 4000 moves of 10 mm per axis the
    // relative errors have sd 0.02 (sd of the sd estimate 0.02/sqrt(2n) = 0.00013 -> 5% bound).
    // The moves go back and forth (limits and rotation stay within the scenario ranges; the
    // error of a move does not depend on its sign). Execution errors accumulate, so the joints
    // wander a little; the limits leave room for that.
    SimulatedWorld w(scenario(R"({"stage": {"execution_error": 0.02, "limits_mm": [[-5000, 5000], [-5000, 5000], [-5000, 5000]]},
                                  "rotation_stage": {"execution_error": 0.02, "scale": [2, 1],
                                                     "limits_deg": {"alpha": [-360, 360], "beta": [-360, 360]}}})"));
    w.connectAndEnable();
    const int n = 4000;
    double ss = 0, sa = 0, sum = 0;
    for (int k = 0; k < n; ++k) {
        const double sign = k % 2 == 0 ? 1.0 : -1.0;
        const double before = w.joints().stageMm.x();
        const double aBefore = w.joints().alphaDeg;
        ASSERT_TRUE(w.robot().moveStage(Vector3d(10, 10, 10) * sign).ok());
        ASSERT_TRUE(w.robot().rotate(sign, sign).ok());
        const double e = (w.joints().stageMm.x() - before) / (10.0 * sign) - 1.0;
        const double ea = (w.joints().alphaDeg - aBefore) / (2.0 * sign) - 1.0;  // scale 2
        sum += e;
        ss += e * e;
        sa += ea * ea;
    }
    EXPECT_NEAR(std::sqrt(ss / n), 0.02, 0.001);
    EXPECT_NEAR(std::sqrt(sa / n), 0.02, 0.001);
    EXPECT_LT(std::abs(sum / n), 5 * 0.02 / std::sqrt(n));
}

TEST(SimRobot, LimitsAreRefusedNotClipped) {
    SimulatedWorld w(scenario(R"({"stage": {"start_mm": [140, 0, 0]}, "rotation_stage": {"start_deg": {"alpha": 85, "beta": 0}}})"));
    w.connectAndEnable();
    const JointValues before = w.joints();
    const MotionResult m = w.robot().moveStage(Vector3d(20, 1, 1));
    EXPECT_EQ(m.outcome, MotionOutcome::RefusedLimit);
    EXPECT_NE(m.reason.find("stage axis 1"), std::string::npos) << m.reason;
    EXPECT_EQ(w.joints().stageMm, before.stageMm);  // nothing moved, not even axes 2 and 3
    EXPECT_EQ(w.clock().nowS(), 0.0);                // and no time passed
    EXPECT_TRUE(w.robot().moveStage(Vector3d(10, 0, 0)).ok());  // exactly onto the limit
    EXPECT_EQ(w.joints().stageMm.x(), 150.0);
    EXPECT_EQ(w.robot().rotate(6, 0).outcome, MotionOutcome::RefusedLimit);
    EXPECT_EQ(w.joints().alphaDeg, 85.0);
    EXPECT_EQ(w.robot().insert(-1).outcome, MotionOutcome::RefusedLimit);
    EXPECT_EQ(w.robot().insert(151).outcome, MotionOutcome::RefusedLimit);
    EXPECT_TRUE(w.robot().insert(150).ok());
    EXPECT_EQ(w.robot().moveStage(Vector3d(std::nan(""), 0, 0)).outcome, MotionOutcome::RefusedLimit);
}

TEST(SimRobot, LimitsApplyToTheTrueJointValue) {
    // From 149 a commanded +1 reaches 150 (inside) as commanded, but its true value 149 + 1 (1 + e)
    // leaves the range whenever e > 0: about half of the seeds are refused.
    int refused = 0, accepted = 0;
    for (unsigned long long seed = 1; seed <= 200; ++seed) {
        SimulatedWorld w(scenario(R"({"stage": {"start_mm": [149, 0, 0], "execution_error": 0.2}})"), seed);
        w.connectAndEnable();
        const MotionResult m = w.robot().moveStage(Vector3d(1, 0, 0));
        if (m.outcome == MotionOutcome::RefusedLimit) {
            ++refused;
            EXPECT_EQ(w.joints().stageMm.x(), 149.0);
        } else {
            ASSERT_TRUE(m.ok());
            ++accepted;
            EXPECT_LE(w.joints().stageMm.x(), 150.0);
        }
    }
    // Binomial(200, 0.5): 100 +- 7; 4.5 sigma bounds.
    EXPECT_GT(refused, 68);
    EXPECT_GT(accepted, 68);
}

// ---- lifecycle -----------------------------------------------------------------------------

TEST(SimLifecycle, CommandsRefusedUnlessEnabled) {
    SimulatedWorld w(scenario());
    SimulatedRobot& r = w.robot();
    EXPECT_EQ(r.state(), DeviceState::Disconnected);
    EXPECT_EQ(r.moveStage(Vector3d(1, 0, 0)).outcome, MotionOutcome::RefusedNotEnabled);
    EXPECT_FALSE(w.tracker().nextSample(1.0).has_value());
    EXPECT_FALSE(r.request(DeviceRequest::Enable).ok());  // not valid from Disconnected
    EXPECT_EQ(r.state(), DeviceState::Disconnected);
    EXPECT_TRUE(r.request(DeviceRequest::Connect).ok());
    EXPECT_TRUE(w.tracker().request(DeviceRequest::Connect).ok());
    EXPECT_TRUE(w.tracker().nextSample(1.0).has_value());  // readable when connected
    EXPECT_EQ(r.rotate(1, 0).outcome, MotionOutcome::RefusedNotEnabled);
    EXPECT_EQ(r.insert(1).outcome, MotionOutcome::RefusedNotEnabled);
    EXPECT_TRUE(r.request(DeviceRequest::Enable).ok());
    EXPECT_TRUE(r.rotate(1, 0).ok());
    EXPECT_TRUE(r.request(DeviceRequest::Fault).ok());
    EXPECT_EQ(r.rotate(1, 0).outcome, MotionOutcome::RefusedFault);
    EXPECT_FALSE(r.request(DeviceRequest::Enable).ok());
    EXPECT_TRUE(r.request(DeviceRequest::Reset).ok());
    EXPECT_EQ(r.state(), DeviceState::Disconnected);
    EXPECT_EQ(w.joints().alphaDeg, 1.0);  // only the accepted motion moved anything
}

TEST(SimLifecycle, StopDropsToConnected) {
    SimulatedWorld w(scenario());
    w.connectAndEnable();
    w.robot().stop();
    EXPECT_EQ(w.robot().state(), DeviceState::Connected);
    EXPECT_EQ(w.robot().moveStage(Vector3d(1, 0, 0)).outcome, MotionOutcome::RefusedNotEnabled);
    EXPECT_TRUE(w.robot().request(DeviceRequest::Enable).ok());
    EXPECT_TRUE(w.robot().moveStage(Vector3d(1, 0, 0)).ok());
}

TEST(SimLifecycle, StopFromAnotherThreadEndsAPacedMotion) {
    // Real-time pacing: a 20 s motion, stopped from another thread once simulated time moves.
    SimulatedWorld w(scenario(R"({"step_time_s": 20})"));
    w.connectAndEnable();
    w.clock().setRealTimePacing(true, 1.0);
    std::thread stopper([&] {
        while (w.clock().nowS() <= 0.0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        w.robot().stop();
    });
    const MotionResult m = w.robot().moveStage(Vector3d(100, 0, 0));
    stopper.join();
    EXPECT_EQ(m.outcome, MotionOutcome::Stopped);
    EXPECT_EQ(w.robot().state(), DeviceState::Connected);
    const double x = w.joints().stageMm.x();
    EXPECT_GT(x, 0.0);
    EXPECT_LT(x, 100.0);
    EXPECT_LT(m.completedAtS, 20.0);
}

// ---- tracker -------------------------------------------------------------------------------

TEST(SimTracker, IdealTrackerReportsTheTruthAtItsRate) {
    SimulatedWorld w(loadScenario("skewed"));
    Scenario sc = w.scenario();
    sc.tracker.positionRmsMm = 0;
    sc.tracker.orientationRmsDeg = 0;
    SimulatedWorld ideal(sc);
    ideal.connectAndEnable();
    for (int k = 0; k < 5; ++k) {
        const std::optional<TrackerSample> s = ideal.tracker().nextSample(1.0);
        ASSERT_TRUE(s);
        EXPECT_DOUBLE_EQ(s->acquiredAtS, k / sc.tracker.rateHz);
        EXPECT_DOUBLE_EQ(ideal.clock().nowS(), s->acquiredAtS);
        EXPECT_TRUE(s->sensorToTracker.isApprox(ideal.sensorToTracker(), 1e-14));
    }
}

TEST(SimTracker, NoiseMatchesTheContractModel) {
    // fob-2004: translation per-axis sigma = 2.54/sqrt(3); rotation: random axis, RMS angle 0.5 deg.
    SimulatedWorld w(loadScenario("table1-set1"), 11);
    w.connectAndEnable();
    const Pose truth = w.sensorToTracker();
    const int n = 20000;
    Vector3d sum = Vector3d::Zero(), sum2 = Vector3d::Zero(), rot2 = Vector3d::Zero();
    double angle2 = 0;
    for (int k = 0; k < n; ++k) {
        const Pose p = read(w);
        const Vector3d d = p.translation() - truth.translation();
        sum += d;
        sum2 += d.cwiseProduct(d);
        const Eigen::AngleAxisd aa(truth.linear().transpose() * p.linear());
        const Vector3d rv = aa.angle() * aa.axis();
        rot2 += rv.cwiseProduct(rv);
        angle2 += aa.angle() * aa.angle();
    }
    const double sigma = 2.54 / std::sqrt(3.0);
    for (int a = 0; a < 3; ++a) {
        // sd of a sample sd: sigma / sqrt(2n) = 0.5%; 3% is 6 of them.
        EXPECT_NEAR(std::sqrt(sum2[a] / n) / sigma, 1.0, 0.03) << a;
        EXPECT_LT(std::abs(sum[a] / n), 5 * sigma / std::sqrt(n)) << a;
        // Isotropic rotation noise: each component of the rotation vector has variance rms^2 / 3.
        EXPECT_NEAR(std::sqrt(rot2[a] / n) / (degToRad(0.5) / std::sqrt(3.0)), 1.0, 0.03) << a;
    }
    EXPECT_NEAR(std::sqrt(angle2 / n) / degToRad(0.5), 1.0, 0.02);
}

TEST(SimTracker, LatencyDeliversOldPoses) {
    SimulatedWorld w(scenario(R"({"step_time_s": 0.045})", R"({"preset": "ideal", "latency_ms": 50, "rate_hz": 100})"));
    w.connectAndEnable();
    const Pose before = w.sensorToTracker();
    std::optional<TrackerSample> s = w.tracker().nextSample(1.0);
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(s->acquiredAtS, 0.0);
    EXPECT_NEAR(w.clock().nowS(), 0.05, 1e-12);  // delivered after the latency
    const MotionResult m = w.robot().rotate(10, 0);
    ASSERT_TRUE(m.ok());
    const Pose after = w.sensorToTracker();
    int old = 0, fresh = 0;
    double last = s->acquiredAtS;
    while (fresh < 3) {
        s = w.tracker().nextSample(1.0);
        ASSERT_TRUE(s);
        EXPECT_GT(s->acquiredAtS, last);  // never the same sample twice
        last = s->acquiredAtS;
        EXPECT_NEAR(w.clock().nowS(), s->acquiredAtS + 0.05, 1e-12);
        if (s->acquiredAtS < m.completedAtS) {
            EXPECT_TRUE(s->sensorToTracker.isApprox(before, 1e-14));
            ++old;
        } else {
            EXPECT_TRUE(s->sensorToTracker.isApprox(after, 1e-14));
            ++fresh;
        }
    }
    // The motion ran from 0.05 to 0.095 s. Sample 4 (acquired 0.04) was delivered during it
    // (0.09) and is skipped as not new; samples acquired at 0.05 .. 0.09 arrive after it, old.
    EXPECT_EQ(old, 5);
}

TEST(SimTracker, DropoutsAreOutOfViewNeverStale) {
    SimulatedWorld w(scenario("{}", R"({"preset": "fob-2004", "dropout_probability": 0.3})"), 5);
    w.connectAndEnable();
    const int n = 20000;
    int dropped = 0;
    double last = -1;
    for (int k = 0; k < n; ++k) {
        const std::optional<TrackerSample> s = w.tracker().nextSample(1.0);
        ASSERT_TRUE(s);
        EXPECT_GT(s->acquiredAtS, last);
        last = s->acquiredAtS;
        if (s->status == ToolStatus::OutOfView) {
            ++dropped;
            EXPECT_TRUE(s->sensorToTracker.isApprox(Pose::Identity()));
        } else {
            EXPECT_EQ(s->status, ToolStatus::Ok);
        }
    }
    // Binomial: sd = sqrt(0.3 * 0.7 / n) = 0.0032; 4.5 sd.
    EXPECT_NEAR(static_cast<double>(dropped) / n, 0.3, 0.0146);
}

TEST(SimTracker, TimeoutAdvancesTheClockAndReturnsNothing) {
    SimulatedWorld w(scenario("{}", R"({"preset": "ideal", "rate_hz": 1})"));
    w.connectAndEnable();
    ASSERT_TRUE(w.tracker().nextSample(0.1));  // sample 0 at t = 0
    EXPECT_FALSE(w.tracker().nextSample(0.2).has_value());
    EXPECT_NEAR(w.clock().nowS(), 0.2, 1e-12);
    const std::optional<TrackerSample> s = w.tracker().nextSample(1.0);
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(s->acquiredAtS, 1.0);
}

// ---- hand-held motions -----------------------------------------------------------------------

TEST(SimHandHeld, PivotKeepsTheTipInTheDivotAndSpinKeepsTheShaft) {
    Scenario sc = loadScenario("table1-set2");
    sc.tracker.positionRmsMm = 0;
    sc.tracker.orientationRmsDeg = 0;
    SimulatedWorld w(sc);
    w.connectAndEnable();
    const ToolCalibration tool = w.trueTool();
    const Pose mounted = w.sensorToTracker();
    w.beginHandHeldPivot();
    EXPECT_TRUE(w.handHeld());
    const Vector3d divot = w.divotPointMm();
    expectNear(divot, w.tipInTracker());
    double maxAngle = 0;
    for (int k = 0; k < 100; ++k) {
        const Pose p = read(w);
        expectNear(p * tool.tipInSensorMm, divot, 1e-9);
        maxAngle = std::max(maxAngle, radToDeg(Eigen::AngleAxisd(mounted.linear().transpose() * p.linear()).angle()));
    }
    EXPECT_GT(maxAngle, 15.0);
    EXPECT_LE(maxAngle, 30.0 + 1e-9);
    w.beginHandHeldSpin();
    const Vector3d axis = w.axisInTracker();
    for (int k = 0; k < 50; ++k) {
        const Pose p = read(w);
        expectNear(p * tool.tipInSensorMm, w.tipInTracker(), 1e-9);
        expectNear(p.linear() * tool.axisInSensor(), axis, 1e-12);
    }
    w.endHandHeld();
    EXPECT_FALSE(w.handHeld());
    EXPECT_TRUE(read(w).isApprox(mounted, 1e-14));
}

// ---- determinism -------------------------------------------------------------------------------

namespace {
std::vector<double> script(unsigned long long seed) {
    Scenario sc = loadScenario("table1-set1");
    sc.tracker.dropoutProbability = 0.1;
    sc.tracker.latencyMs = 15;
    SimulatedWorld w(sc, seed);
    w.connectAndEnable();
    std::vector<double> out;
    auto sample = [&] {
        const std::optional<TrackerSample> s = w.tracker().nextSample(1.0);
        out.push_back(s->acquiredAtS);
        out.push_back(static_cast<double>(s->status));
        for (int i = 0; i < 16; ++i) out.push_back(s->sensorToTracker.matrix().data()[i]);
    };
    for (int k = 0; k < 5; ++k) sample();
    w.robot().moveStage(Vector3d(5, -3, 2));
    sample();
    w.robot().rotate(2, -1);
    sample();
    w.beginHandHeldPivot();
    for (int k = 0; k < 10; ++k) sample();
    w.endHandHeld();
    w.robot().insert(4);
    sample();
    const JointValues j = w.joints();
    out.insert(out.end(), {j.stageMm.x(), j.stageMm.y(), j.stageMm.z(), j.alphaDeg, j.betaDeg, j.depthMm, w.clock().nowS()});
    return out;
}
}  // namespace

TEST(SimDeterminism, SameSeedBitIdenticalDifferentSeedDifferent) {
    const std::vector<double> a = script(42), b = script(42), c = script(43);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(std::memcmp(&a[i], &b[i], sizeof(double)), 0) << i;
    EXPECT_NE(a, c);
}

TEST(SimDeterminism, SampleNoiseDependsOnlyOnSeedAndIndex) {
    // Skipping samples (here: time passing in a motion that moves nothing) does not change
    // the noise of later samples.
    const Scenario sc = loadScenario("table1-set1");
    SimulatedWorld a(sc), b(sc);
    a.connectAndEnable();
    b.connectAndEnable();
    std::vector<TrackerSample> all;
    for (int k = 0; k < 20; ++k) all.push_back(*a.tracker().nextSample(1.0));
    b.tracker().nextSample(1.0);
    ASSERT_TRUE(b.robot().insert(0.0).ok());  // 40 ms pass: samples 1..3 skipped
    const TrackerSample s = *b.tracker().nextSample(1.0);
    const long long k = std::llround(s.acquiredAtS * sc.tracker.rateHz);
    ASSERT_EQ(k, 4);
    EXPECT_EQ(s.sensorToTracker.matrix(), all[static_cast<std::size_t>(k)].sensorToTracker.matrix());
}
