// The excursion estimator (control/search/SearchSafety.h) against the rotation stage's true
// geometry, noise-free: tip(alpha, beta) = Rx(s_a alpha) Ry(beta0 + s_b beta) p. The alpha
// lever changes with beta (the tip's distance from the alpha axis); the estimate must bound it
// at every beta from what was observed elsewhere, and meet it where it was observed.
#include <gtest/gtest.h>

#include <random>

#include "control/search/SearchSafety.h"

using namespace vrcm;

namespace {

struct Stage {
    Vector3d p;     // tip in the RCM frame, mm
    double sa, sb;  // true degrees per commanded degree
    double beta0;   // true beta at commanded 0, deg
    Vector3d tip(double alphaDeg, double betaDeg) const {
        return Eigen::AngleAxisd(degToRad(sa * alphaDeg), Vector3d::UnitX()) *
               (Eigen::AngleAxisd(degToRad(beta0 + sb * betaDeg), Vector3d::UnitY()) * p);
    }
    // The true tip displacement per commanded degree of a small alpha move at beta.
    double alphaLever(double betaDeg, double stepDeg = 1e-4) const {
        return (tip(stepDeg, betaDeg) - tip(0.0, betaDeg)).norm() / stepDeg;
    }
};

// Feeds a noise-free move to the estimator; returns where the stage is afterwards.
Eigen::Vector2d move(ExcursionEstimator& e, const Stage& s, const Eigen::Vector2d& at,
                     const Eigen::Vector2d& d) {
    const Vector3d dtip = s.tip(at(0) + d(0), at(1) + d(1)) - s.tip(at(0), at(1));
    const double turned = d(1) == 0.0   ? s.sa * std::abs(d(0))
                          : d(0) == 0.0 ? s.sb * std::abs(d(1))
                                        : -1.0;
    e.observe(d, at(1), dtip, 0.0, turned, 0.0);
    return at + d;
}

}  // namespace

TEST(SearchSafety, AlphaLeverBoundsTheTrueGeometryAtEveryBeta) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
        Stage s;
        s.p = Vector3d(8 * u(rng), 8 * u(rng), -45 + 15 * u(rng));
        s.sa = 1.0 + 0.05 * u(rng);
        s.sb = 1.0 + 0.05 * u(rng);
        s.beta0 = 70.0 * u(rng);
        ExcursionEstimator e(2.0, 200.0, 1.0);
        SCOPED_TRACE("trial " + std::to_string(trial));
        // One probe per joint, as the strategies begin.
        Eigen::Vector2d at = move(e, s, Eigen::Vector2d::Zero(), Eigen::Vector2d(0.5, 0.0));
        at = move(e, s, at, Eigen::Vector2d(0.0, 0.5));
        // Where alpha was observed the estimate is the truth (a chord of 0.5 deg: 1e-5 short
        // of the tangent lever).
        EXPECT_NEAR(e.leverMmPerDeg(0, 0.0), s.alphaLever(0.0), 1e-4 * s.alphaLever(0.0));
        EXPECT_NEAR(e.leverMmPerDeg(1, 0.0), s.sb * degToRad(std::hypot(s.p.x(), s.p.z())),
                    1e-4 * s.p.norm() * degToRad(1.0));
        // Elsewhere it bounds the truth. It is no looser than the bound the geometry allows
        // without knowing the phase of beta: k_alpha(0)^2 + D, D = (s_a r)^2 (per degree),
        // itself at most sqrt(2) times the lever's largest value.
        const double kMax = s.sa * degToRad(s.p.norm());
        const double D = std::pow(s.sa * degToRad(std::hypot(s.p.x(), s.p.z())), 2);
        for (double beta = -60.0; beta <= 60.0; beta += 2.5) {
            const double k = e.leverMmPerDeg(0, beta);
            EXPECT_GE(k, s.alphaLever(beta) * (1.0 - 1e-4)) << "beta " << beta;
            EXPECT_LE(k, std::sqrt(std::pow(s.alphaLever(0.0), 2) + D) * (1 + 1e-4))
                << "beta " << beta;
            EXPECT_LE(k, std::sqrt(2.0) * kMax) << "beta " << beta;
        }
        // A step across beta counts alpha's lever at the worse end of its beta interval.
        const Eigen::Vector2d d(1.0, 20.0);
        EXPECT_GE(e.predictedExcursionMm(d, 0.0) - 20.0 * e.leverMmPerDeg(1, 0.0),
                  std::max(e.leverMmPerDeg(0, 0.0), e.leverMmPerDeg(0, 20.0)) * (1 - 1e-12));
    }
}

TEST(SearchSafety, BetaMovesWithoutAlphaObservationsStayBounded) {
    // A long walk in beta with alpha observed only at the start, then alpha observed again:
    // the estimate tightens back to the truth where alpha is seen.
    Stage s;
    s.p = Vector3d(6.0, -3.0, -40.0);
    s.sa = 1.02;
    s.sb = 0.97;
    s.beta0 = -20.0;
    ExcursionEstimator e(2.0, 200.0, 1.0);
    Eigen::Vector2d at = move(e, s, Eigen::Vector2d::Zero(), Eigen::Vector2d(0.5, 0.0));
    for (int i = 0; i < 40; ++i) {
        at = move(e, s, at, Eigen::Vector2d(0.0, 1.5));
        EXPECT_GE(e.leverMmPerDeg(0, at(1)), s.alphaLever(at(1)) * (1 - 1e-4)) << "beta " << at(1);
    }
    const double before = e.leverMmPerDeg(0, at(1));
    at = move(e, s, at, Eigen::Vector2d(1.0, 0.0));
    const double after = e.leverMmPerDeg(0, at(1));
    EXPECT_LT(after, before);
    EXPECT_GE(after, s.alphaLever(at(1)) * (1 - 1e-4));
}

TEST(SearchSafety, NoiseDoesNotInflateTheLever) {
    // Small moves swamped by noise: the plain mean of |dtip| would read the noise as lever;
    // the noise-corrected estimate converges on the true one as moves pool.
    Stage s;
    s.p = Vector3d(0.0, 0.0, -40.0);
    s.sa = s.sb = 1.0;
    s.beta0 = 0.0;
    const double sigma = 0.3;  // 3-D standard error of a displacement, mm
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, sigma / std::sqrt(3.0));
    ExcursionEstimator e(2.0, 200.0, 1.0);
    Eigen::Vector2d at = Eigen::Vector2d::Zero();
    for (int i = 0; i < 400; ++i) {
        const Eigen::Vector2d d(0.0, i % 2 ? 0.5 : -0.5);
        const Vector3d dtip =
            s.tip(at(0), at(1) + d(1)) - s.tip(at(0), at(1)) + Vector3d(n(rng), n(rng), n(rng));
        e.observe(d, at(1), dtip, sigma, 0.5, 0.0);
        at += d;
    }
    const double truth = degToRad(40.0);  // 0.70 mm per degree
    EXPECT_GT(e.leverMmPerDeg(1, 0.0), 0.95 * truth);
    EXPECT_LT(e.leverMmPerDeg(1, 0.0), 1.15 * truth);
}

// The static errors shift where the tip rests, not the excursion from there: a step suffers
// their change, theta (tool + static) + 2 static (e + theta |p|) / L (SearchSafety.h).
TEST(SearchSafety, MarginCountsTheStaticErrorsChangeOverTheStep) {
    ExcursionMargin m;
    m.readingMm = 0.3;
    m.toolMm = 0.4;
    m.staticMm = 1.2;
    m.staticLengthMm = 100.0;
    m.leverMm = 100.0;
    m.boundMm = 2.0;
    m.safety = 1.0;
    EXPECT_NEAR(m.offsetMm(), 2.0 * (0.3 + 2.0 * 1.2 * 2.0 / 100.0), 1e-12);
    EXPECT_NEAR(m.floorMm(), 2.0 * 2.0 * 1.2 * 2.0 / 100.0, 1e-12);
    EXPECT_NEAR(m.perDegMm(), 2.0 * degToRad(1.0) * (0.4 + 1.2 + 2.0 * 1.2 * 100.0 / 100.0), 1e-12);
    m.safety = 1.25;  // true degrees per commanded one, at most
    EXPECT_NEAR(m.perDegMm(), 1.25 * 2.0 * degToRad(1.0) * 4.0, 1e-12);
    EXPECT_NE(m.describe().find("tool calibration 0.40"), std::string::npos) << m.describe();
    // A field of unknown length: two poses' errors are independent, whatever the step.
    m.staticLengthMm = 0.0;
    EXPECT_NEAR(m.floorMm(), 2.0 * std::sqrt(2.0) * 1.2, 1e-12);
    EXPECT_NEAR(m.perDegMm(), 1.25 * 2.0 * degToRad(1.0) * 1.6, 1e-12);
}

// The field's change over a translation (the workflow's "across a field's change" rule):
// 2 sigma d / L, at most sqrt 2 sigma (two independent poses, also where L is unknown).
TEST(SearchSafety, TheFieldChangesTheTipOverATranslationByAtMostTwoPosesWorth) {
    ExcursionMargin m;
    m.staticMm = 1.2;
    m.staticLengthMm = 100.0;
    EXPECT_NEAR(m.fieldChangeMm(10.0), 2.0 * 1.2 * 10.0 / 100.0, 1e-12);
    EXPECT_NEAR(m.fieldChangeMm(500.0), std::sqrt(2.0) * 1.2, 1e-12);
    EXPECT_EQ(m.fieldChangeMm(0.0), 0.0);
    m.staticLengthMm = 0.0;
    EXPECT_NEAR(m.fieldChangeMm(1.0), std::sqrt(2.0) * 1.2, 1e-12);
    m.staticMm = 0.0;
    EXPECT_EQ(m.fieldChangeMm(50.0), 0.0);
}

TEST(SearchSafety, ClipLeavesRoomForTheStaticChange) {
    ExcursionEstimator e(2.0, 200.0, 1.0);
    e.observe(Eigen::Vector2d(1.0, 0.0), 0.0, Vector3d(0.5, 0.0, 0.0));
    e.observe(Eigen::Vector2d(0.0, 1.0), 0.0, Vector3d(0.0, 0.5, 0.0));
    const Eigen::Vector2d d(4.0, 0.0);  // 2 mm predicted: exactly the bound
    EXPECT_NEAR(e.clip(d, 0.0, 0.0).norm(), 4.0, 1e-9);
    // 0.25 mm per degree of static change: 0.75 mm per degree in all, 2 / 0.75 degrees fit.
    EXPECT_NEAR(e.clip(d, 0.0, 0.0, 0.25).norm(), 2.0 / 0.75, 1e-9);
    EXPECT_NEAR(e.predictedExcursionMm(d, 0.0, 0.25), 3.0, 1e-9);
}

namespace {

// A rotation stage that executes each commanded joint increment as d (1 + e), e drawn from
// N(0, execution^2) per joint and move (the contract's open-loop steppers), seen by a sensor
// on the tool: its orientation is the stage's, its measured turn has the noise of two
// readings of 3-D standard error readingDeg each.
struct NoisyStage {
    Stage s;
    double execution = 0.0;
    double readingDeg = 0.0;
    Eigen::Vector2d at = Eigen::Vector2d(5.0, 20.0);  // true (commanded-scale) joints
    Matrix3d rotation(const Eigen::Vector2d& q) const {
        return (Eigen::AngleAxisd(degToRad(s.sa * q(0)), Vector3d::UnitX()) *
                Eigen::AngleAxisd(degToRad(s.beta0 + s.sb * q(1)), Vector3d::UnitY()))
            .toRotationMatrix();
    }
    // Executes d; feeds the estimator what the sensor saw. Returns the true tip displacement.
    Vector3d move(ExcursionEstimator& e, const Eigen::Vector2d& d, std::mt19937_64& rng,
                  bool withTurn = true) {
        std::normal_distribution<double> exec(0.0, execution);
        const Eigen::Vector2d done(d(0) * (1.0 + exec(rng)), d(1) * (1.0 + exec(rng)));
        const Matrix3d before = rotation(at);
        const Vector3d dtip = s.tip(at(0) + done(0), at(1) + done(1)) - s.tip(at(0), at(1));
        const double turned =
            radToDeg(Eigen::AngleAxisd(rotation(at + done) * before.transpose()).angle());
        const double pair = std::sqrt(2.0) * readingDeg;  // the two readings' 3-D error
        std::normal_distribution<double> along(0.0, pair / std::sqrt(3.0));
        e.observe(d, at(1), dtip, 0.0, withTurn ? turned + along(rng) : -1.0, pair);
        e.observeVector(d, at(1), before, dtip, 0.0);
        at += done;
        return dtip;
    }
};

NoisyStage noisyStage(double execution, double readingDeg) {
    NoisyStage n;
    n.s.p = Vector3d(6.0, -4.0, 45.0);
    n.s.sa = 0.97;
    n.s.sb = 1.04;
    n.s.beta0 = 0.0;
    n.execution = execution;
    n.readingDeg = readingDeg;
    return n;
}

// Combined steps of about 1.5 deg in turning directions, as Virtual RCM's search takes them.
Eigen::Vector2d searchStep(int i) {
    const double a = 0.6 + 0.35 * i;
    return 1.5 * Eigen::Vector2d(std::cos(a), std::sin(a));
}

}  // namespace

// The vector model allows each joint's execution error: safety - 1 until the stage has shown
// its own. From the sensor's turns, net of the readings' noise, a bound that the next move's
// error stays within about 95 % of the time (a bound too low would let a step reach past the
// excursion bound), far tighter than the prior for a stage that errs by a few percent.
TEST(SearchSafety, TheRotationStagesExecutionErrorIsMeasuredFromTheSensorsTurns) {
    const double prior = 0.25;
    for (double execution : {0.0, 0.005, 0.01, 0.03}) {
        int within = 0, draws = 0;
        double mean = 0.0;
        const int runs = 100, moves = 40;
        for (int seed = 1; seed <= runs; ++seed) {
            std::mt19937_64 rng(seed);
            NoisyStage st = noisyStage(execution, 0.05);
            ExcursionEstimator e(2.0, 200.0, 1.0 + prior);
            for (int i = 0; i < moves; ++i) {
                if (i < 5) {
                    EXPECT_EQ(e.executionErrorFraction(), prior) << "not measured yet";
                }
                st.move(e, searchStep(i), rng);
            }
            const double bound = e.executionErrorFraction();
            EXPECT_LE(bound, prior);
            mean += bound / runs;
            std::normal_distribution<double> next(0.0, execution);
            for (int k = 0; k < 20; ++k, ++draws)
                if (std::abs(next(rng)) <= bound) ++within;
        }
        EXPECT_GE(within, 0.95 * draws) << "execution " << execution;
        // About kSigmas e plus the readings' noise's share (a 2.7 % noise on each turn here).
        EXPECT_LT(mean, ExcursionMargin::kSigmas * 1.2 * execution + 0.06)
            << "execution " << execution;
    }
    // The sensor's turn alone (no angle known) measures nothing.
    std::mt19937_64 rng(1);
    NoisyStage st = noisyStage(0.01, 0.05);
    ExcursionEstimator e(2.0, 200.0, 1.0 + prior);
    for (int i = 0; i < 20; ++i) st.move(e, searchStep(i), rng, false);
    EXPECT_EQ(e.executionErrorFraction(), prior);
}

// What the measured execution error buys: the predicted displacement's error radius shrinks,
// and still covers the true displacement of a step the stage executes with its own error.
TEST(SearchSafety, AMeasuredExecutionErrorTightensThePredictionAndStillCoversIt) {
    const double execution = 0.02;
    int inside = 0, trials = 0;
    double measuredRadius = 0.0, priorRadius = 0.0;
    for (int seed = 1; seed <= 40; ++seed) {
        std::mt19937_64 rng(seed), same(seed);
        NoisyStage a = noisyStage(execution, 0.05), b = a;
        ExcursionEstimator measured(2.0, 200.0, 1.25), unmeasured(2.0, 200.0, 1.25);
        for (int i = 0; i < 30; ++i) {
            a.move(measured, searchStep(i), rng);
            b.move(unmeasured, searchStep(i), same, false);
        }
        const Eigen::Vector2d d = searchStep(30);
        const DisplacementPrediction p =
            measured.predictDisplacement(d, a.at(1), a.rotation(a.at), 0.0);
        const DisplacementPrediction q =
            unmeasured.predictDisplacement(d, b.at(1), b.rotation(b.at), 0.0);
        ASSERT_TRUE(p.known && q.known);
        measuredRadius += p.errorMm + p.quadraticErrorMm;
        priorRadius += q.errorMm + q.quadraticErrorMm;
        for (int k = 0; k < 10; ++k) {
            NoisyStage trial = a;
            ExcursionEstimator scratch = measured;
            const Vector3d truth = trial.move(scratch, d, rng);
            ++trials;
            if ((truth - p.meanMm).norm() <= p.errorMm + p.quadraticErrorMm) ++inside;
        }
    }
    EXPECT_LT(measuredRadius, 0.7 * priorRadius)
        << measuredRadius / 40 << " mm measured, " << priorRadius / 40 << " mm with the prior";
    EXPECT_GE(inside, trials - 2) << inside << " of " << trials;
}
