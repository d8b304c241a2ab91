// Digitising a point with the tracked tool (devices/session/PointDigitising.h) against the
// simulated person's touch (HandHeldMotion::beginHandHeldTouch): exact without noise, the noise
// model's statistics with it, refusals when the tool drifts, is missing or the tracker is
// silent, cancellation, latency, and the phantom's fiducials digitised and registered.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "control/registration/PointRegistration.h"
#include "devices/DeviceFactory.h"
#include "devices/files/ScenarioFile.h"
#include "devices/phantom/Phantom.h"
#include "devices/session/PointDigitising.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

Scenario quiet(Scenario s) {
    s.tracker.positionRmsMm = 0;
    s.tracker.orientationRmsDeg = 0;
    return s;
}

HandHeldTouchMotion still(const Vector3d& p, double touchError = 0.0, double tremor = 0.0) {
    HandHeldTouchMotion m;
    m.pointMm = p;
    m.touchErrorRmsMm = touchError;
    m.tremorMm = tremor;
    return m;
}

// A tracker that sees no tool: every sample MISSING (or, with silent, no sample at all).
class BlindTracker : public Tracker {
  public:
    explicit BlindTracker(bool silent = false) : silent_(silent) {}
    DeviceState state() const override { return DeviceState::Connected; }
    Status request(DeviceRequest) override { return {}; }
    std::string toolName() const override { return "NeedleToTracker"; }
    std::optional<TrackerSample> nextSample(double) override {
        if (silent_) return std::nullopt;
        TrackerSample s;
        s.acquiredAtS = 0.01 * ++n_;
        s.status = ToolStatus::Missing;
        return s;
    }

  private:
    bool silent_;
    int n_ = 0;
};

}  // namespace

TEST(PointDigitising, NoiseFreeTouchReturnsThePointAndPutsTheToolBack) {
    const Scenario s = quiet(loadScenario("default"));
    SimulatedWorld w(s);
    w.connectAndEnable();
    const Pose mounted = w.sensorToTracker();
    const Vector3d tip = w.trueTool().tipInSensorMm;
    for (const Vector3d& p : {Vector3d(10, 20, -150), Vector3d(-80, 5, -60), Vector3d(0, 0, 0)}) {
        DigitiseOptions o;
        o.touch = still(p);
        const DigitiseResult r = digitisePoint(w.tracker(), &w, tip, o, &s.tracker, &w.clock());
        ASSERT_TRUE(r.ok()) << r.status.message();
        EXPECT_LT((r.point.pointMm - p).norm(), 1e-6);
        EXPECT_EQ(r.point.samplesUsed, 60);
        EXPECT_EQ(r.samples.size(), 60u);
        EXPECT_LT(r.point.rmsSpreadMm, 1e-6);
        EXPECT_FALSE(w.handHeld());
        // The tool was held away from the holder (tilted), and is back on it now.
        const std::optional<TrackerSample> after = w.tracker().nextSample(1.0);
        ASSERT_TRUE(after && after->status == ToolStatus::Ok);
        EXPECT_LT((after->sensorToTracker.matrix() - mounted.matrix()).norm(), 1e-9);
    }
    // The touch error moves where the tip rests; the tracker reports that place.
    DigitiseOptions o;
    o.touch = still(Vector3d(10, 20, -150), 2.0);
    const DigitiseResult r = digitisePoint(w.tracker(), &w, tip, o, &s.tracker, &w.clock());
    ASSERT_TRUE(r.ok()) << r.status.message();
    EXPECT_LT((r.point.pointMm - w.touchTipMm()).norm(), 1e-6);
    EXPECT_GT((w.touchTipMm() - Vector3d(10, 20, -150)).norm(), 0.05);
}

TEST(PointDigitising, TheToolIsTiltedDifferentlyForEachTouch) {
    const Scenario s = quiet(loadScenario("default"));
    SimulatedWorld w(s);
    w.connectAndEnable();
    const Vector3d tip = w.trueTool().tipInSensorMm;
    std::vector<Matrix3d> seen;
    for (int k = 0; k < 3; ++k) {
        w.beginHandHeldTouch(still(Vector3d(0, 0, -100)));
        const std::optional<TrackerSample> a = w.tracker().nextSample(1.0);
        const std::optional<TrackerSample> b = w.tracker().nextSample(1.0);
        w.endHandHeld();
        ASSERT_TRUE(a && b);
        // Held still: the same pose sample after sample, the tip on the point.
        EXPECT_LT((a->sensorToTracker.matrix() - b->sensorToTracker.matrix()).norm(), 1e-12);
        EXPECT_LT((a->sensorToTracker * tip - Vector3d(0, 0, -100)).norm(), 1e-9);
        seen.push_back(a->sensorToTracker.linear());
    }
    EXPECT_GT(angleBetweenDeg(seen[0] * Vector3d::UnitZ(), seen[1] * Vector3d::UnitZ()) +
                  angleBetweenDeg(seen[1] * Vector3d::UnitZ(), seen[2] * Vector3d::UnitZ()),
              1.0);
}

TEST(PointDigitising, NoisyTouchesMatchTheNoiseModelAndAreReproducible) {
    const Scenario s = loadScenario("default");  // fob-2004: 2.54 mm, 0.5 deg
    const Vector3d p(10, 20, -150);
    const int trials = 300;
    double err2 = 0.0, touch2 = 0.0, se2 = 0.0, spread2 = 0.0, expected = 0.0;
    for (int k = 0; k < trials; ++k) {
        SimulatedWorld w(s, 1000 + k);
        w.connectAndEnable();
        DigitiseOptions o;
        o.touch = still(p, 0.5, 0.05);
        const DigitiseResult r =
            digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o, &s.tracker, &w.clock());
        ASSERT_TRUE(r.ok()) << k << ": " << r.status.message();
        err2 += (r.point.pointMm - w.touchTipMm()).squaredNorm();  // the tracker's part
        touch2 += (r.point.pointMm - p).squaredNorm();             // with the touch error
        se2 += r.point.standardErrorMm * r.point.standardErrorMm;
        spread2 += r.point.rmsSpreadMm * r.point.rmsSpreadMm;
        expected = r.expectedSpreadMm;
        EXPECT_DOUBLE_EQ(r.averaging.maxRmsSpreadMm, 2.0 * r.expectedSpreadMm);
    }
    const double n = 60.0, s2 = expected * expected;
    // s^2 = sigma_p^2 + (2/3) sigma_r^2 |tip|^2 + tremor^2.
    const double lever = SimulatedWorld(s).trueTool().tipInSensorMm.norm();
    EXPECT_NEAR(s2, 2.54 * 2.54 + (2.0 / 3.0) * std::pow(degToRad(0.5) * lever, 2) + 0.05 * 0.05,
                1e-9);
    // Mean squared error of the mean: s^2 / n (chi-square, 900 degrees of freedom: +-10 % is 3
    // sigma).
    EXPECT_NEAR(err2 / trials / (s2 / n), 1.0, 0.1);
    // The samples' spread: (n - 1)/n s^2; the reported standard error: s^2 / n.
    EXPECT_NEAR(spread2 / trials / s2, (n - 1) / n, 0.03);
    EXPECT_NEAR(se2 / trials / (s2 / n), (n - 1) / n, 0.03);
    // With the touch error of 0.5 mm RMS: 0.25 + s^2 / n.
    EXPECT_NEAR(touch2 / trials / (0.25 + s2 / n), 1.0, 0.1);

    // The same seed and calls give the same point.
    auto once = [&] {
        SimulatedWorld w(s, 77);
        w.connectAndEnable();
        DigitiseOptions o;
        o.touch = still(p, 0.5, 0.05);
        return digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o, &s.tracker, &w.clock())
            .point.pointMm;
    };
    EXPECT_EQ(once(), once());
}

TEST(PointDigitising, OnAQuietTrackerTheTremorIsTheSpread) {
    const Scenario s = quiet(loadScenario("default"));
    double spread2 = 0.0;
    const int trials = 50;
    for (int k = 0; k < trials; ++k) {
        SimulatedWorld w(s, 500 + k);
        w.connectAndEnable();
        DigitiseOptions o;
        o.touch = still(Vector3d(10, 20, -150), 0.0, 0.6);
        const DigitiseResult r =
            digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o, &s.tracker, &w.clock());
        ASSERT_TRUE(r.ok()) << r.status.message();
        EXPECT_NEAR(r.expectedSpreadMm, 0.6, 1e-12);
        EXPECT_DOUBLE_EQ(r.averaging.maxRmsSpreadMm, 1.2);
        spread2 += r.point.rmsSpreadMm * r.point.rmsSpreadMm;
    }
    // 50 x 177 degrees of freedom: +-5 % is more than 3 sigma.
    EXPECT_NEAR(spread2 / trials / (0.6 * 0.6), 59.0 / 60.0, 0.05);
}

TEST(PointDigitising, ADriftingToolIsRefused) {
    for (const bool noisy : {false, true}) {
        const Scenario s = noisy ? loadScenario("default") : quiet(loadScenario("default"));
        SimulatedWorld w(s);
        w.connectAndEnable();
        const Vector3d tip = w.trueTool().tipInSensorMm;
        DigitiseOptions o;
        o.touch = still(Vector3d(10, 20, -150), 0.5, 0.05);
        // Held still: accepted.
        DigitiseResult r = digitisePoint(w.tracker(), &w, tip, o, &s.tracker, &w.clock());
        ASSERT_TRUE(r.ok()) << r.status.message();
        // Sliding: 2 mm/s (0.8 mm over the 0.6 s) on a quiet tracker, 20 mm/s on fob-2004.
        o.touch.driftMmPerS = noisy ? 20.0 : 2.0;
        r = digitisePoint(w.tracker(), &w, tip, o, &s.tracker, &w.clock());
        EXPECT_FALSE(r.ok());
        EXPECT_EQ(r.status.kind(), ErrorKind::Refused);
        EXPECT_NE(r.status.message().find("moved"), std::string::npos) << r.status.message();
        EXPECT_FALSE(w.handHeld());
    }
}

TEST(PointDigitising, AMissingToolOrASilentTrackerIsRefused) {
    BlindTracker blind;
    DigitiseResult r = digitisePoint(blind, nullptr, Vector3d(0, 0, -50));
    EXPECT_EQ(r.status.kind(), ErrorKind::Refused);
    EXPECT_NE(r.status.message().find("saw the tool"), std::string::npos) << r.status.message();
    ASSERT_EQ(r.samples.size(), 60u);
    for (const TipSample& t : r.samples) EXPECT_FALSE(t.valid);

    BlindTracker silent(true);
    r = digitisePoint(silent, nullptr, Vector3d(0, 0, -50));
    EXPECT_EQ(r.status.kind(), ErrorKind::Refused);
    EXPECT_NE(r.status.message().find("no tracker sample"), std::string::npos)
        << r.status.message();

    // A disconnected simulated tracker gives no samples either; the tool is put back.
    const Scenario s = quiet(loadScenario("default"));
    SimulatedWorld w(s);
    DigitiseOptions o;
    o.touch = still(Vector3d(1, 2, 3));
    r = digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o, nullptr, &w.clock());
    EXPECT_EQ(r.status.kind(), ErrorKind::Refused);
    EXPECT_FALSE(w.handHeld());
}

TEST(PointDigitising, DropoutsAreFlaggedNotUsed) {
    Scenario s = quiet(loadScenario("default"));
    s.tracker.dropoutProbability = 0.3;
    SimulatedWorld w(s);
    w.connectAndEnable();
    DigitiseOptions o;
    o.touch = still(Vector3d(10, 20, -150));
    const DigitiseResult r =
        digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o, &s.tracker, &w.clock());
    ASSERT_TRUE(r.ok()) << r.status.message();
    EXPECT_GT(r.point.samplesInvalid, 5);
    EXPECT_EQ(r.point.samplesUsed + r.point.samplesInvalid, 60);
    EXPECT_LT((r.point.pointMm - Vector3d(10, 20, -150)).norm(), 1e-6);
}

TEST(PointDigitising, SamplesAcquiredBeforeTheTouchAreSkipped) {
    Scenario s = quiet(loadScenario("default"));
    s.tracker.latencyMs = 50;  // four samples already on their way when the touch begins
    for (const bool withClock : {true, false}) {
        SimulatedWorld w(s);
        w.connectAndEnable();
        (void)w.tracker().nextSample(1.0);
        DigitiseOptions o;
        o.touch = still(Vector3d(10, 20, -150));
        const DigitiseResult r = digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o,
                                               &s.tracker, withClock ? &w.clock() : nullptr);
        if (withClock) {
            ASSERT_TRUE(r.ok()) << r.status.message();
            EXPECT_LT((r.point.pointMm - Vector3d(10, 20, -150)).norm(), 1e-6);
            EXPECT_EQ(r.samples.size(), 60u);
        } else {
            // Without the clock those samples (the tool still on the holder) spoil the touch.
            EXPECT_FALSE(r.ok() && (r.point.pointMm - Vector3d(10, 20, -150)).norm() < 1e-3);
        }
    }
}

TEST(PointDigitising, CancelledBeforeTheNextSample) {
    const Scenario s = quiet(loadScenario("default"));
    SimulatedWorld w(s);
    w.connectAndEnable();
    std::atomic<bool> cancel{true};
    DigitiseOptions o;
    o.touch = still(Vector3d(1, 2, 3));
    o.cancel = &cancel;
    const DigitiseResult r =
        digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o, &s.tracker, &w.clock());
    EXPECT_EQ(r.status.kind(), ErrorKind::Refused);
    EXPECT_NE(r.status.message().find("cancelled"), std::string::npos);
    EXPECT_TRUE(r.samples.empty());
    EXPECT_FALSE(w.handHeld());
}

TEST(PointDigitising, BadOptionsAreRefusedBeforeTheToolIsTaken) {
    const Scenario s = quiet(loadScenario("default"));
    SimulatedWorld w(s);
    w.connectAndEnable();
    DigitiseOptions o;
    o.samples = 5;
    DigitiseResult r = digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o);
    EXPECT_EQ(r.status.kind(), ErrorKind::BadInput);
    EXPECT_EQ(w.samplesDrawn(), 0);
    o = {};
    r = digitisePoint(w.tracker(), &w, Vector3d(NAN, 0, 0), o);
    EXPECT_EQ(r.status.kind(), ErrorKind::BadInput);
    EXPECT_FALSE(w.handHeld());
}

TEST(PointDigitising, PhantomFiducialsDigitisedAndRegisteredGiveItsPlacement) {
    const Scenario s = quiet(loadScenario("default"));
    const PhantomDesign d = designPhantom(s).value();
    const std::vector<Vector3d> truth = fiducialsInTracker(d);
    ASSERT_EQ(truth.size(), d.fiducials.size());
    SimulatedWorld w(s);
    w.connectAndEnable();
    std::vector<Vector3d> image, touched;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        EXPECT_LT((truth[i] - d.imageToTracker * d.fiducials[i].ras).norm(), 1e-12);
        DigitiseOptions o;
        o.touch = still(truth[i]);
        const DigitiseResult r =
            digitisePoint(w.tracker(), &w, w.trueTool().tipInSensorMm, o, &s.tracker, &w.clock());
        ASSERT_TRUE(r.ok()) << r.status.message();
        image.push_back(d.fiducials[i].ras);
        touched.push_back(r.point.pointMm);
    }
    const RigidRegistration reg = registerPointsRigid(image, touched).value();
    EXPECT_LT(reg.freMm, 1e-6);
    EXPECT_LT((reg.movingToFixed.matrix() - d.imageToTracker.matrix()).norm(), 1e-6);
}

TEST(PointDigitising, ThroughADeviceSetAsThePlannerRunsIt) {
    // What a station offers (DeviceSet::handHeld(), trackerModel(), clock(), truth()): the
    // simulation forwards the touch to its present world.
    DeviceContext ctx;
    ctx.scenario = quiet(loadScenario("default"));
    std::unique_ptr<DeviceSet> devices = makeDevices("sim", "sim", ctx).value();
    ASSERT_TRUE(devices->connectTracker().ok());
    ASSERT_NE(devices->handHeld(), nullptr);
    DigitiseOptions o;
    o.touch = still(Vector3d(-20, 30, -120), 1.0);
    const DigitiseResult r = digitisePoint(devices->tracker(), devices->handHeld(),
                                           devices->truth()->trueTool().tipInSensorMm, o,
                                           devices->trackerModel(), devices->clock());
    ASSERT_TRUE(r.ok()) << r.status.message();
    EXPECT_GT((r.point.pointMm - Vector3d(-20, 30, -120)).norm(), 1e-3);  // the touch error
    EXPECT_LT((r.point.pointMm - Vector3d(-20, 30, -120)).norm(), 5.0);
    EXPECT_LT(r.point.rmsSpreadMm, 0.2);  // tremor only
    // Back on the holder: the tracker sees the mounted pose again.
    const std::optional<TrackerSample> after = devices->tracker().nextSample(1.0);
    ASSERT_TRUE(after && after->status == ToolStatus::Ok);
    EXPECT_LT(
        (after->sensorToTracker.matrix() - devices->truth()->sensorToTracker().matrix()).norm(),
        1e-9);
}
