// The tracker error models beyond white noise (devices/sim/TrackerDistortion.h, the AR(1)
// jitter of SimulatedWorld): the field is seeded and smooth, its RMS over the working volume is
// the preset's, metal grows as 1/r^3, AR(1) jitter has the stated correlation, and with the
// new features off (or present at zero) every sample is exactly what it was without them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/search/SearchSafety.h"
#include "control/sensing/PoseAverage.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/RunSession.h"
#include "devices/sim/CalibrationSimulated.h"
#include "devices/sim/SimulatedWorld.h"
#include "devices/sim/TrackerDistortion.h"
#include "devices/studies/Study.h"

using namespace vrcm;

namespace {

Scenario scenario(const std::string& tracker) {
    return parseScenario(R"({"name": "t", "tracker": )" + tracker +
                         R"(, "plan": {"entry_mm": [0, 0, -100], "target_mm": [0, 0, -180]}})");
}

std::mt19937_64 stream(unsigned long long seed) { return std::mt19937_64(seed); }

TrackerSpec fieldSpec(double posRms, double rotRmsDeg, double lengthMm) {
    TrackerSpec t = trackerPreset("ideal");
    DistortionSpec d;
    d.positionRmsMm = posRms;
    d.orientationRmsDeg = rotRmsDeg;
    d.correlationLengthMm = lengthMm;
    t.distortion = d;
    return t;
}

// Random motions at the skin through a field like `d`: the sensor posed anywhere in the field's
// volume, the tip 40-160 mm from it, a rotation about the tip, then the tip moved by what
// `move` draws. Each gives the change of the measured tip's static error over the motion, that
// error before it, and the excursion margin for the field (the bound at the tip's move).
struct FieldStep {
    Vector3d change;
    Vector3d before;
    ExcursionMargin margin;
};

class FieldMotions {
  public:
    FieldMotions(const DistortionSpec& d, unsigned long long seed)
        : rng(seed), d_(d), u_(-0.4 * d.volumeSizeMm, 0.4 * d.volumeSizeMm), lever_(40.0, 160.0) {}
    Vector3d unit() { return Vector3d(n_(rng), n_(rng), n_(rng)).normalized(); }
    template <class Move>
    FieldStep step(const TrackerDistortion& f, double stepDeg, Move move) {
        const Vector3d p = lever_(rng) * unit();  // the tip in the sensor frame
        const Pose before = makePose(Eigen::AngleAxisd(3.0 * n_(rng), unit()).toRotationMatrix(),
                                     d_.volumeCenterMm + Vector3d(u_(rng), u_(rng), u_(rng)));
        const Vector3d tip = before * p;
        const Matrix3d turn = Eigen::AngleAxisd(degToRad(stepDeg), unit()).toRotationMatrix();
        const Vector3d moved = move();
        const Pose after =
            makePose(turn * before.linear(), tip + moved - turn * before.linear() * p);
        const auto s = [&](const Pose& truth) -> Vector3d {
            return f.apply(truth) * p - truth * p;
        };
        FieldStep out{s(after) - s(before), s(before), ExcursionMargin{}};
        const double r = degToRad(d_.orientationRmsDeg) * p.norm();
        out.margin.staticMm = std::sqrt(d_.positionRmsMm * d_.positionRmsMm + 2.0 / 3.0 * r * r);
        out.margin.staticLengthMm = d_.correlationLengthMm;
        out.margin.leverMm = p.norm();
        out.margin.boundMm = moved.norm();
        return out;
    }
    // The margin's one-sigma bound on the change over a step of stepDeg.
    static double model(const ExcursionMargin& m, double stepDeg) {
        return (m.offsetMm() + m.perDegMm() * stepDeg) / ExcursionMargin::kSigmas;
    }

    std::mt19937_64 rng;  // also for what `move` draws

  private:
    const DistortionSpec& d_;
    std::uniform_real_distribution<double> u_, lever_;
    std::normal_distribution<double> n_{0, 1};
};

std::vector<Pose> samples(SimulatedWorld& w, int n) {
    std::vector<Pose> out;
    for (int i = 0; i < n; ++i) {
        const std::optional<TrackerSample> s = w.tracker().nextSample(1.0);
        EXPECT_TRUE(s && s->status == ToolStatus::Ok);
        out.push_back(s->sensorToTracker);
    }
    return out;
}

}  // namespace

TEST(TrackerField, SamePoseReadsTheSameBiasAndTheSeedChoosesTheField) {
    const TrackerSpec t = fieldSpec(2.54, 0.5, 100.0);
    const TrackerDistortion a(t, stream(5)), b(t, stream(5)), c(t, stream(6));
    const Vector3d p(30, -20, -150);
    EXPECT_EQ(a.positionBiasMm(p), a.positionBiasMm(p));
    EXPECT_EQ(a.positionBiasMm(p), b.positionBiasMm(p));
    EXPECT_EQ(a.rotationBiasRad(p), b.rotationBiasRad(p));
    EXPECT_GT((a.positionBiasMm(p) - c.positionBiasMm(p)).norm(), 1e-3);
}

TEST(TrackerField, NearbyPosesReadNearlyTheSameBias) {
    const TrackerSpec t = fieldSpec(2.54, 0.5, 100.0);
    const TrackerDistortion f(t, stream(11));
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-150, 150);
    std::normal_distribution<double> n(0, 1);
    double near2 = 0, far2 = 0;
    const int N = 2000;
    for (int i = 0; i < N; ++i) {
        const Vector3d p(u(rng), u(rng), u(rng));
        const Vector3d dir = Vector3d(n(rng), n(rng), n(rng)).normalized();
        near2 += (f.positionBiasMm(p + 1.0 * dir) - f.positionBiasMm(p)).squaredNorm();
        far2 += (f.positionBiasMm(p + 300.0 * dir) - f.positionBiasMm(p)).squaredNorm();
    }
    // Squared-exponential correlation: E|b(p + d) - b(p)|^2 = 2 rms^2 (1 - exp(-d^2 / (2 L^2))),
    // about 2.54^2 * 1e-4 at 1 mm (sampling spread allowed), near 2 rms^2 at 300 mm.
    const double rms1 = std::sqrt(near2 / N), rms300 = std::sqrt(far2 / N);
    EXPECT_LT(rms1, 0.06);
    EXPECT_GT(rms300, 2.5);
}

TEST(TrackerField, RmsOverTheWorkingVolumeIsThePresets) {
    for (const char* name : {"fob-2004-field", "aurora-6dof-field", "polaris-vega-field"}) {
        const TrackerSpec t = trackerPreset(name);
        ASSERT_TRUE(t.distortion) << name;
        for (unsigned long long seed : {1ull, 2ull, 3ull}) {
            const TrackerDistortion f(t, stream(seed));
            const DistortionSpec& d = *t.distortion;
            std::mt19937_64 rng(seed + 100);
            std::uniform_real_distribution<double> u(-0.5 * d.volumeSizeMm, 0.5 * d.volumeSizeMm);
            double b2 = 0, r2 = 0;
            const int N = 20000;
            for (int i = 0; i < N; ++i) {
                const Vector3d p = d.volumeCenterMm + Vector3d(u(rng), u(rng), u(rng));
                b2 += f.positionBiasMm(p).squaredNorm();
                r2 += f.rotationBiasRad(p).squaredNorm();
            }
            EXPECT_NEAR(std::sqrt(b2 / N), d.positionRmsMm, 0.03 * d.positionRmsMm) << name << " seed " << seed;
            EXPECT_NEAR(radToDeg(std::sqrt(r2 / N)), d.orientationRmsDeg, 0.03 * d.orientationRmsDeg)
                << name << " seed " << seed;
        }
    }
}

// The excursion margin's static part (control/search/SearchSafety.h, ExcursionMargin): the
// measured tip's static error s (the field seen at the sensor, over the sensor-to-tip lever) is
// as large as the field, but what a motion at the skin suffers is its CHANGE between the pose
// before and the pose after: a rotation theta about the tip with the tip moved by e. The margin
// bounds that change by theta sigma_s + 2 sigma_s (e + theta |p|) / L, sigma_s =
// sqrt(b^2 + (2/3) (r |p|)^2); the field's own change must stay within it (RMS over many poses
// and fields) at every step size, and be far below the static error itself for small steps.
TEST(TrackerField, ATipDisplacementSuffersOnlyTheFieldsChangeWhichTheMarginBounds) {
    for (const char* name : {"fob-2004-field", "aurora-6dof-field", "polaris-vega-field"}) {
        const TrackerSpec t = trackerPreset(name);
        const DistortionSpec& d = *t.distortion;
        for (double stepDeg : {0.25, 1.0, 4.0, 16.0}) {
            double change2 = 0.0, model2 = 0.0, static2 = 0.0, sigma2 = 0.0;
            for (unsigned long long seed = 1; seed <= 8; ++seed) {
                const TrackerDistortion f(t, stream(seed));
                FieldMotions motions(d, seed + 1000);
                std::uniform_real_distribution<double> exc(0.0, 2.0);
                for (int i = 0; i < 400; ++i) {
                    // Turn about the tip by the step, then move the tip by e.
                    const FieldStep st = motions.step(f, stepDeg, [&] {
                        const double e = exc(motions.rng);
                        return Vector3d(e * motions.unit());
                    });
                    const double model = FieldMotions::model(st.margin, stepDeg);
                    change2 += st.change.squaredNorm();
                    model2 += model * model;
                    static2 += st.before.squaredNorm();
                    sigma2 += st.margin.staticMm * st.margin.staticMm;
                }
            }
            SCOPED_TRACE(std::string(name) + ", step " + std::to_string(stepDeg) + " deg");
            // The model's sigma_s is the static error's RMS (2 % for sampling)...
            EXPECT_NEAR(std::sqrt(static2 / sigma2), 1.0, 0.1);
            // ...and the change stays within the margin's bound, which is not loose by more than
            // a factor of 5 (triangle inequalities over three terms).
            EXPECT_LE(change2, model2);
            EXPECT_GE(change2, model2 / 25.0);
            // A quarter-degree step suffers a few percent of the static error.
            if (stepDeg < 0.5) {
                EXPECT_LT(change2, 0.01 * static2);
            }
        }
    }
}

// A field that is nearly all orientation error and changes slowly over space (2 deg RMS, 0.05 mm,
// L = 2000 mm): a rotation about the tip at a fixed sensor position then changes the measured
// tip by r x (R' - R) p, which the margin's per-radian static term (sigma_tool + sigma_s)
// bounds, and which a margin without that term (the static error changing only as the sensor
// moves, 2 sigma_s d / L) would not: the test the margin's turning term needs (the one above
// passes without it).
TEST(TrackerField, ARotationTurnsTheStaticErrorWhichTheMarginBounds) {
    TrackerSpec t = trackerPreset("fob-2004-field");
    DistortionSpec& d = *t.distortion;
    d.positionRmsMm = 0.05;
    d.orientationRmsDeg = 2.0;
    d.correlationLengthMm = 2000.0;
    for (double stepDeg : {1.0, 4.0, 16.0}) {
        double change2 = 0.0, model2 = 0.0, unturned2 = 0.0;
        for (unsigned long long seed = 1; seed <= 8; ++seed) {
            const TrackerDistortion f(t, stream(seed));
            FieldMotions motions(d, seed + 2000);
            for (int i = 0; i < 400; ++i) {
                const FieldStep st =
                    motions.step(f, stepDeg, [] { return Vector3d(Vector3d::Zero()); });
                const ExcursionMargin& m = st.margin;
                const double model = FieldMotions::model(m, stepDeg);
                const double unturned = model - m.safety * degToRad(stepDeg) * m.staticMm;
                change2 += st.change.squaredNorm();
                model2 += model * model;
                unturned2 += unturned * unturned;
            }
        }
        SCOPED_TRACE("step " + std::to_string(stepDeg) + " deg");
        EXPECT_LE(change2, model2);
        EXPECT_GT(change2, 4.0 * unturned2);
    }
}

TEST(TrackerField, ReportedPoseIsTheTruthSeenThroughTheField) {
    // Noise-free jitter, so every sample is exactly the static part.
    Scenario s = scenario(R"({"preset": "ideal", "distortion": {"position_rms_mm": 2, "orientation_rms_deg": 0.4}})");
    SimulatedWorld w(s, 4);
    w.connectAndEnable();
    const Pose truth = w.sensorToTracker();
    const std::vector<Pose> got = samples(w, 3);
    const Pose expected = w.distortion().apply(truth);
    for (const Pose& p : got) {
        EXPECT_LT((p.translation() - expected.translation()).norm(), 1e-12);
        EXPECT_TRUE(p.linear().isApprox(expected.linear(), 1e-12));
    }
    EXPECT_GT((got[0].translation() - truth.translation()).norm(), 1e-3);
    // The world point read as the biased position is the true one.
    const std::optional<Vector3d> back = w.worldPointReadAs(expected.translation());
    ASSERT_TRUE(back.has_value());
    EXPECT_LT((*back - truth.translation()).norm(), 1e-8);
}

TEST(TrackerField, MetalGrowsAsTheInverseCube) {
    TrackerSpec t = trackerPreset("ideal");
    MetalSpec m;
    m.positionMm = Vector3d(100, 0, -150);
    m.referenceDistanceMm = 100;
    m.positionErrorMm = 0.5;
    m.orientationErrorDeg = 0.2;
    m.coreRadiusMm = 10;
    t.metal = m;
    const TrackerDistortion f(t, stream(1));
    ASSERT_TRUE(f.active());
    const Vector3d dir = Vector3d(1, 2, -2).normalized();
    for (double r : {20.0, 40.0, 80.0}) {
        const Vector3d b1 = f.positionBiasMm(m.positionMm + r * dir), b2 = f.positionBiasMm(m.positionMm + 2 * r * dir);
        EXPECT_NEAR(b1.norm() / b2.norm(), 8.0, 1e-9);
        EXPECT_NEAR(b1.normalized().dot(dir), 1.0, 1e-12);  // radial, away from the metal
        const double a1 = f.rotationBiasRad(m.positionMm + r * dir).norm();
        const double a2 = f.rotationBiasRad(m.positionMm + 2 * r * dir).norm();
        EXPECT_NEAR(a1 / a2, 8.0, 1e-9);
    }
    EXPECT_NEAR(f.positionBiasMm(m.positionMm + 100.0 * dir).norm(), 0.5, 1e-12);
    // Held at the core radius inside it.
    EXPECT_NEAR(f.positionBiasMm(m.positionMm + 5.0 * dir).norm(), f.positionBiasMm(m.positionMm + 10.0 * dir).norm(),
                1e-12);
}

TEST(TrackerJitter, Ar1HasTheStatedCorrelationAndVariance) {
    // 100 Hz, tau 0.05 s: rho = exp(-0.2) = 0.8187 between consecutive samples.
    Scenario s = scenario(R"({"preset": "ideal", "position_rms_mm": 1.0, "orientation_rms_deg": 0.5,
                              "rate_hz": 100, "jitter_correlation_s": 0.05})");
    SimulatedWorld w(s, 9);
    w.connectAndEnable();
    const Pose truth = w.sensorToTracker();
    const int N = 40000;
    const std::vector<Pose> got = samples(w, N);
    const double rho = std::exp(-0.2);
    for (int axis = 0; axis < 3; ++axis) {
        std::vector<double> x(N);
        for (int i = 0; i < N; ++i) x[static_cast<std::size_t>(i)] = got[static_cast<std::size_t>(i)].translation()[axis] - truth.translation()[axis];
        double var = 0, c1 = 0, c2 = 0;
        for (int i = 0; i < N; ++i) var += x[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i)];
        for (int i = 1; i < N; ++i) c1 += x[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i - 1)];
        for (int i = 2; i < N; ++i) c2 += x[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i - 2)];
        // Standard error of a lag-1 autocorrelation estimate of AR(1): sqrt((1 - rho^2) / N) ~ 0.003;
        // the variance estimate's relative sd ~ sqrt(2 (1 + rho^2) / ((1 - rho^2) N)) ~ 0.02.
        EXPECT_NEAR(c1 / var, rho, 0.02) << "axis " << axis;
        EXPECT_NEAR(c2 / var, rho * rho, 0.03) << "axis " << axis;
        EXPECT_NEAR(std::sqrt(var / N), 1.0 / std::sqrt(3.0), 0.06 / std::sqrt(3.0)) << "axis " << axis;
    }
    // White jitter of the same world: no correlation.
    Scenario white = scenario(R"({"preset": "ideal", "position_rms_mm": 1.0, "rate_hz": 100})");
    SimulatedWorld ww(white, 9);
    ww.connectAndEnable();
    const std::vector<Pose> wg = samples(ww, N);
    double var = 0, c1 = 0;
    for (int i = 0; i < N; ++i) var += std::pow(wg[static_cast<std::size_t>(i)].translation().x() - truth.translation().x(), 2);
    for (int i = 1; i < N; ++i)
        c1 += (wg[static_cast<std::size_t>(i)].translation().x() - truth.translation().x()) *
              (wg[static_cast<std::size_t>(i - 1)].translation().x() - truth.translation().x());
    EXPECT_NEAR(c1 / var, 0.0, 0.02);
}

TEST(TrackerErrors, FeaturesOffOrAtZeroDrawExactlyTheSameSamples) {
    // Today's preset, the same preset with every new field present but doing nothing, and metal
    // with zero error: bit-identical samples, so today's streams are untouched.
    const char* base = R"({"preset": "fob-2004", "dropout_probability": 0.1})";
    const char* zero = R"({"preset": "fob-2004", "dropout_probability": 0.1, "jitter_correlation_s": 0,
                           "distortion": {"position_rms_mm": 0, "orientation_rms_deg": 0},
                           "metal": {"position_mm": [0, 0, 0], "position_error_mm": 0, "orientation_error_deg": 0}})";
    SimulatedWorld a(scenario(base), 21), b(scenario(zero), 21);
    a.connectAndEnable();
    b.connectAndEnable();
    for (int i = 0; i < 500; ++i) {
        if (i % 50 == 0) {
            ASSERT_TRUE(a.robot().rotate(1.0, -0.5).ok());
            ASSERT_TRUE(b.robot().rotate(1.0, -0.5).ok());
        }
        const std::optional<TrackerSample> sa = a.tracker().nextSample(1.0), sb = b.tracker().nextSample(1.0);
        ASSERT_TRUE(sa && sb);
        ASSERT_EQ(sa->status, sb->status);
        EXPECT_EQ(sa->acquiredAtS, sb->acquiredAtS);
        EXPECT_TRUE(sa->sensorToTracker.matrix() == sb->sensorToTracker.matrix()) << "sample " << i;
    }
}

TEST(TrackerErrors, AFieldDrawsNothingFromTheJitterStreams) {
    // The same seed with and without a field: the readings differ by exactly the static part.
    SimulatedWorld plain(scenario(R"({"preset": "fob-2004-field", "distortion": {"position_rms_mm": 0,
                                      "orientation_rms_deg": 0}})"),
                         5);
    SimulatedWorld field(scenario(R"({"preset": "fob-2004-field"})"), 5);
    plain.connectAndEnable();
    field.connectAndEnable();
    const Pose truth = field.sensorToTracker();
    const Pose stat = field.distortion().apply(truth);
    for (int i = 0; i < 200; ++i) {
        const Pose p = samples(plain, 1)[0], f = samples(field, 1)[0];
        // Position: truth + jitter vs truth + b + jitter.
        EXPECT_LT(((f.translation() - stat.translation()) - (p.translation() - truth.translation())).norm(), 1e-9);
        // Orientation: R Exp(e) vs Exp(r) R Exp(e).
        EXPECT_TRUE((stat.linear().transpose() * f.linear()).isApprox(truth.linear().transpose() * p.linear(), 1e-9));
    }
}

// ---- scenario files ------------------------------------------------------------------------

TEST(TrackerErrorFile, TodaysPresetsExportExactlyAsBefore) {
    // No new key appears for a scenario that uses none of the extensions.
    for (const char* preset : {"ideal", "fob-2004", "aurora-6dof", "polaris-vega"}) {
        const std::string json = scenarioToJson(scenario(std::string(R"({"preset": ")") + preset + "\"}"));
        for (const char* key : {"jitter_correlation_s", "distortion", "metal", "frame"})
            EXPECT_EQ(json.find(key), std::string::npos) << preset << ": " << key;
    }
}

TEST(TrackerErrorFile, FieldPresetsAndOverridesRoundTrip) {
    const Scenario s = scenario(R"({"preset": "fob-2004-field", "distortion": {"seed": 42, "volume_size_mm": 200},
                                    "metal": {"position_mm": [50, 0, -120], "position_error_mm": 0.8}})");
    const TrackerSpec& t = s.tracker;
    EXPECT_EQ(t.positionRmsMm, 0.5);
    EXPECT_EQ(t.orientationRmsDeg, 0.1);
    EXPECT_EQ(t.jitterCorrelationS, 0.05);
    ASSERT_TRUE(t.distortion && t.metal);
    EXPECT_EQ(t.distortion->positionRmsMm, 2.54);  // the preset's, with the given keys overriding
    EXPECT_EQ(t.distortion->orientationRmsDeg, 0.5);
    EXPECT_EQ(t.distortion->correlationLengthMm, 80.0);
    EXPECT_EQ(t.distortion->volumeSizeMm, 200.0);
    EXPECT_EQ(t.distortion->seed, 42ull);
    EXPECT_EQ(t.metal->positionErrorMm, 0.8);
    EXPECT_EQ(t.metal->referenceDistanceMm, 100.0);
    const std::string json = scenarioToJson(s);
    const Scenario back = parseScenario(json, "back");
    EXPECT_EQ(scenarioToJson(back), json);
    EXPECT_EQ(back.tracker.distortion->seed, 42ull);
    // A plan frame survives too.
    const Scenario framed = parseScenario(
        R"({"name": "f", "tracker": {"preset": "fob-2004-field"},
            "plan": {"entry_mm": [0, 0, -100], "target_mm": [0, 0, -180], "frame": "tracker"}})");
    EXPECT_EQ(framed.plan.frame, PlanFrame::Tracker);
    EXPECT_EQ(parseScenario(scenarioToJson(framed), "f").plan.frame, PlanFrame::Tracker);
}

TEST(TrackerErrorFile, BadFieldsAreRefusedByName) {
    const auto refusal = [](const std::string& tracker, const std::string& plan = "") {
        try {
            parseScenario(R"({"name": "t", "tracker": )" + tracker +
                          R"(, "plan": {"entry_mm": [0, 0, -100], "target_mm": [0, 0, -180])" + plan + "}}");
        } catch (const Failure& f) {
            return f.error().message;
        }
        return std::string("accepted");
    };
    EXPECT_NE(refusal(R"({"jitter_correlation_s": -1})").find("tracker.jitter_correlation_s"), std::string::npos);
    EXPECT_NE(refusal(R"({"distortion": {"correlation_length_mm": 0}})").find("correlation_length_mm"),
              std::string::npos);
    EXPECT_NE(refusal(R"({"distortion": {"rms_mm": 1}})").find("tracker.distortion.rms_mm"), std::string::npos);
    EXPECT_NE(refusal(R"({"metal": {"position_error_mm": 1}})").find("position_mm"), std::string::npos);
    EXPECT_NE(refusal(R"({"metal": {"position_mm": [0, 0, 0], "orientation_axis": [0, 0, 0]}})").find("orientation_axis"),
              std::string::npos);
    EXPECT_NE(refusal("{}", R"(, "frame": "image")").find("plan.frame"), std::string::npos);
    EXPECT_NE(refusal(R"({"preset": "fob-2004-fields"})").find("fob-2004-field"), std::string::npos);
}

// ---- the plan's frame ----------------------------------------------------------------------

TEST(PlanFrame, ATrackerFramePlanIsMeasuredAtThePhysicalPoints) {
    // The same scenario and seed, the plan once in the world and once as the distorted tracker
    // reads it: the initial metrics differ, and the tracker-frame ones are those of the world
    // points the tracker reads as the plan.
    Scenario world = loadScenario("table1-set1");
    world.tracker = trackerPreset("fob-2004-field");
    world.tracker.distortion->positionRmsMm = 5.0;  // large, so the frames clearly differ
    Scenario tracker = world;
    tracker.plan.frame = PlanFrame::Tracker;
    RunParameters p;
    p.workflow = WorkflowKind::Hybrid;
    p.maxRotationSteps = 1;  // the initial figures are what is compared
    const RunResult a = runSimulated(world, p, CalibrationMode::Ideal, 3).result;
    const RunResult b = runSimulated(tracker, p, CalibrationMode::Ideal, 3).result;
    ASSERT_TRUE(a.haveTruth && b.haveTruth);
    const SimulatedWorld w(tracker, 3);
    Plan physical;
    physical.entryMm = *w.worldPointReadAs(tracker.plan.entryMm);
    physical.targetMm = *w.worldPointReadAs(tracker.plan.targetMm);
    EXPECT_GT((physical.entryMm - tracker.plan.entryMm).norm(), 0.5);
    Plan asWritten;
    asWritten.entryMm = world.plan.entryMm;
    asWritten.targetMm = world.plan.targetMm;
    const Vector3d u0 = w.axisInTracker();
    EXPECT_NEAR(a.initialAngleErrorDeg, angleErrorDeg(u0, asWritten), 1e-9);
    EXPECT_NEAR(b.initialAngleErrorDeg, angleErrorDeg(u0, physical), 1e-9);
    EXPECT_NEAR(b.initialTargetDisplacementMm, predictedTargetDisplacementMm(u0, physical), 1e-9);
    EXPECT_GT(std::abs(a.initialTargetDisplacementMm - b.initialTargetDisplacementMm), 1e-3);
}

TEST(PlanFrame, WithoutAFieldBothFramesGiveTheSameRun) {
    Scenario world = loadScenario("table1-set1");
    Scenario tracker = world;
    tracker.plan.frame = PlanFrame::Tracker;
    RunParameters p;
    p.workflow = WorkflowKind::Hybrid;
    const RunResult a = runSimulated(world, p, CalibrationMode::Simulate, 5).result;
    const RunResult b = runSimulated(tracker, p, CalibrationMode::Simulate, 5).result;
    EXPECT_EQ(a.finalAngleErrorDeg, b.finalAngleErrorDeg);
    EXPECT_EQ(a.finalTargetDisplacementMm, b.finalTargetDisplacementMm);
    EXPECT_EQ(a.steps.rotation, b.steps.rotation);
}

// ---- calibrations under distortion ---------------------------------------------------------

TEST(CalibrationUnderDistortion, PivotResidualsWarnOnlyWithAField) {
    // Jitter alone: the residual is what the model predicts, ratio 1 within the RMS's spread
    // (AR(1) jitter of rho 0.82: the station's 400 poses are worth ~40, sd ~ 1 / sqrt(2 * 3 * 40)
    // = 6 %; the warning sits at four of those or at the 1.3 floor), so no warning; the same jitter
    // with fob-2004-field's static field: the residual rises above that (1.37-1.69 for these seeds,
    // the field's non-linear part over the pivot's span), a warning naming the field.
    Scenario jitterOnly = loadScenario("table1-set1");
    jitterOnly.tracker = trackerPreset("fob-2004-field");
    jitterOnly.tracker.distortion.reset();
    Scenario field = loadScenario("table1-set1");
    field.tracker = trackerPreset("fob-2004-field");
    for (unsigned long long seed : {1ull, 2ull, 3ull}) {
        SimulatedWorld a(jitterOnly, seed), b(field, seed);
        a.connectAndEnable();
        b.connectAndEnable();
        const PivotProcedureResult pa = simulatePivotCalibration(a, CalibrationOptions{});
        const PivotProcedureResult pb = simulatePivotCalibration(b, CalibrationOptions{});
        ASSERT_GT(pa.residuals.jitterResidual, 0.0);
        EXPECT_GE(pa.residuals.warningRatio, kDistortionWarningRatio);
        EXPECT_LT(pa.residuals.warningRatio, 1.45);
        EXPECT_NEAR(pa.residuals.ratio(), 1.0, pa.residuals.warningRatio - 1.0) << "seed " << seed;
        EXPECT_FALSE(pa.residuals.warned()) << pa.residuals.warning;
        EXPECT_TRUE(pb.residuals.warned()) << "seed " << seed << " ratio " << pb.residuals.ratio();
        EXPECT_NE(pb.residuals.warning.find("field distortion"), std::string::npos);
    }
}

TEST(CalibrationUnderDistortion, TodaysPresetsNeverWarn) {
    // White jitter, no field: pivot and spin residuals are the jitter's (ratio 1 within about
    // four standard deviations of the RMS); nor does the stage's residual across its moves
    // (table1-set1's open-loop execution errors act along the moves and are not judged).
    for (const char* preset : {"fob-2004", "aurora-6dof", "polaris-vega"}) {
        Scenario s = loadScenario("table1-set1");
        s.tracker = trackerPreset(preset);
        SimulatedWorld w(s, 4);
        w.connectAndEnable();
        const CalibrationRun run = runSimulatedCalibrations(w, CalibrationOptions{});
        ASSERT_TRUE(run.ok()) << run.status.message();
        EXPECT_TRUE(run.warnings().empty()) << preset << ": " << run.warnings().front();
        // White jitter: 400 pivot poses (sd 2 %), 50 spin pairs (sd 7 %): the 1.3 floor rules.
        EXPECT_EQ(run.pivot.residuals.warningRatio, kDistortionWarningRatio) << preset;
        EXPECT_NEAR(run.pivot.residuals.ratio(), 1.0, 0.15) << preset;
        EXPECT_NEAR(run.spin.residuals.ratio(), 1.0, 0.25) << preset;
        EXPECT_GT(run.stage.residuals.jitterResidual, 0.0) << preset;
        EXPECT_FALSE(run.stage.residuals.warned()) << preset;
    }
    // Real devices (no model): nothing is judged.
    Scenario s = loadScenario("table1-set1");
    SimulatedWorld w(s, 4);
    w.connectAndEnable();
    const PivotProcedureResult p = pivotCalibration(w.tracker(), &w, CalibrationOptions{}, nullptr);
    EXPECT_EQ(p.residuals.jitterResidual, 0.0);
    EXPECT_FALSE(p.residuals.warned());
}

// ---- sensing with correlated jitter --------------------------------------------------------

TEST(CorrelatedSensing, TheStationTakesTheTrackersCorrelation) {
    // fob-2004-field's jitter is AR(1) with tau 0.05 s: the default sensing.jitterCorrelationS
    // (-1, "the tracker model's") must run exactly as an explicit 0.05 s, and differently from
    // 0 (independent samples: other standard errors, other early stops, another run).
    Scenario s = loadScenario("table1-set1");
    s.tracker = trackerPreset("fob-2004-field");
    RunParameters model;
    model.workflow = WorkflowKind::Hybrid;
    RunParameters white = model;
    ASSERT_TRUE(setParameter(white, "sensing.jitterCorrelationS", 0.0).ok());
    RunParameters explicitTau = model;
    ASSERT_TRUE(setParameter(explicitTau, "sensing.jitterCorrelationS", 0.05).ok());
    int differ = 0;
    for (unsigned long long seed : {1ull, 2ull}) {
        const RunResult a = runSimulated(s, model, CalibrationMode::Ideal, seed).result;
        const RunResult b = runSimulated(s, white, CalibrationMode::Ideal, seed).result;
        const RunResult c = runSimulated(s, explicitTau, CalibrationMode::Ideal, seed).result;
        EXPECT_EQ(a.simTimeS, c.simTimeS);
        EXPECT_EQ(a.finalAngleErrorDeg, c.finalAngleErrorDeg);
        if (a.simTimeS != b.simTimeS || a.finalAngleErrorDeg != b.finalAngleErrorDeg) ++differ;
    }
    EXPECT_EQ(differ, 2);
    // Today's presets: -1 resolves to 0, the readings are exactly the white ones.
    Scenario today = loadScenario("table1-set1");
    const RunResult d = runSimulated(today, model, CalibrationMode::Ideal, 1).result;
    const RunResult e = runSimulated(today, white, CalibrationMode::Ideal, 1).result;
    EXPECT_EQ(d.simTimeS, e.simTimeS);
    EXPECT_EQ(d.finalAngleErrorDeg, e.finalAngleErrorDeg);
}

TEST(CorrelatedSensing, StandardErrorsOfTheSimulatedTrackerMatchTheSpreadOfItsReadings) {
    // Readings of 100 samples from a still fob-2004-field tool (AR(1), rho 0.82: n_eff 10.5):
    // the reported standard error with the model's correlation time matches the RMS of the
    // reading's deviation from the static pose over 400 readings 1 s apart (which decorrelates
    // them); the white formula reports about sqrt(n / n_eff) = 3 times less. Tolerance 15 %:
    // 400 readings know the RMS to 3.5 %, the SE's own estimate is noisy with n_eff ~ 10.
    Scenario s = scenario(R"({"preset": "fob-2004-field", "distortion": {"position_rms_mm": 0,
                              "orientation_rms_deg": 0}})");
    SimulatedWorld w(s, 13);
    w.connectAndEnable();
    const Pose truth = w.sensorToTracker();
    SampleCorrelation known;
    known.correlationTimeS = s.tracker.jitterCorrelationS;
    double dev2 = 0, se2 = 0, white2 = 0;
    const int R = 400, n = 100;
    for (int r = 0; r < R; ++r) {
        PoseAverage a(known), b;
        for (int i = 0; i < n; ++i) {
            const std::optional<TrackerSample> x = w.tracker().nextSample(1.0);
            ASSERT_TRUE(x && x->status == ToolStatus::Ok);
            a.add(x->sensorToTracker, x->acquiredAtS);
            b.add(x->sensorToTracker, x->acquiredAtS);
        }
        dev2 += (a.mean().translation() - truth.translation()).squaredNorm();
        se2 += a.positionStdErrMm() * a.positionStdErrMm();
        white2 += b.positionStdErrMm() * b.positionStdErrMm();
        for (int i = 0; i < 100; ++i) w.tracker().nextSample(1.0);  // 1 s to the next reading
    }
    const double actual = std::sqrt(dev2 / R);
    const double neff = ar1EffectiveSamples(n, std::exp(-1.0 / (100.0 * 0.05)));
    EXPECT_NEAR(actual, 0.5 / std::sqrt(neff), 0.15 * actual);
    EXPECT_NEAR(std::sqrt(se2 / R), actual, 0.15 * actual);
    EXPECT_LT(std::sqrt(white2 / R), 0.5 * actual);
}
