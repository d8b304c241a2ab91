// control/sensing/SampleScatter: the run's pooled per-sample scatter and the standard errors a
// reading is trusted to. Seeded white jitter: the pool finds the tracker's sigma; three-sample
// readings read their own standard error too low often enough that two of them miss the
// mean's true error about one time in 14, while two of the floored ones miss it about as often
// as two true standard errors do (P(chi^2_3 > 12) = 0.74 %).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/sensing/PoseAverage.h"
#include "control/sensing/SampleScatter.h"

using namespace vrcm;

namespace {

struct Reading {
    Vector3d meanErrorMm;  // the mean's error (the truth is the origin)
    double positionSe = 0.0;
    double rotationSeDeg = 0.0;
};

// n samples of isotropic white jitter: sigma mm and sigmaDeg per axis.
Reading oneReading(std::mt19937_64& rng, int n, double sigma, double sigmaDeg) {
    std::normal_distribution<double> w(0.0, 1.0);
    PoseAverage avg;
    for (int i = 0; i < n; ++i) {
        const Vector3d rv = degToRad(sigmaDeg) * Vector3d(w(rng), w(rng), w(rng));
        const Vector3d t = sigma * Vector3d(w(rng), w(rng), w(rng));
        avg.add(makePose(Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix(), t),
                0.01 * i);
    }
    return {avg.mean().translation(), avg.positionStdErrMm(), avg.rotationStdErrDeg()};
}

}  // namespace

TEST(SampleScatter, IsZeroUntilAReadingOfTwoSamples) {
    SampleScatter s;
    EXPECT_EQ(s.positionStdErrMm(5), 0.0);
    s.add(1, 0.3, 0.1);  // one sample has no scatter
    s.add(4, std::nan(""), 0.1);
    s.add(4, -1.0, 0.1);
    EXPECT_EQ(s.positionStdErrMm(5), 0.0);
    EXPECT_EQ(s.positionSigmaMm(), 0.0);
    // One reading of 3 samples, SE 0.1 mm: per-sample variance 3 x 0.01 with 6 degrees of
    // freedom, its upper bound 0.03 (1 + 2 sqrt(2 / 6)), for a reading of 3 and one of 12.
    s.add(3, 0.1, 0.2);
    EXPECT_NEAR(s.positionSigmaMm(), std::sqrt(0.03), 1e-15);
    EXPECT_NEAR(s.rotationSigmaDeg(), std::sqrt(0.12), 1e-15);
    const double up = 1.0 + 2.0 * std::sqrt(2.0 / 6.0);
    EXPECT_NEAR(s.positionStdErrMm(3), std::sqrt(0.01 * up), 1e-15);
    EXPECT_NEAR(s.positionStdErrMm(12), std::sqrt(0.03 * up / 12.0), 1e-15);
    EXPECT_NEAR(s.rotationStdErrDeg(3), std::sqrt(0.04 * up), 1e-15);
}

TEST(SampleScatter, PoolsReadingsByTheirDegreesOfFreedom) {
    // 10 samples at SE 0.1 (27 dof, per-sample variance 0.1) and 2 samples at SE 1 (3 dof,
    // per-sample variance 2): (27 x 0.1 + 3 x 2) / 30 = 0.29.
    SampleScatter s;
    s.add(10, 0.1, 0.0);
    s.add(2, 1.0, 0.0);
    EXPECT_NEAR(s.positionSigmaMm(), std::sqrt(0.29), 1e-12);
    EXPECT_EQ(s.rotationStdErrDeg(4), 0.0);
}

TEST(SampleScatter, NoReadingStopsBeforeThePoolAllowsItsTargets) {
    SampleScatter s;
    EXPECT_EQ(s.samplesFor(0.05, 0.01, 400), 1);  // nothing known yet
    // Per-sample variances 0.03 mm^2 (3 x 0.1^2) and 0.12 deg^2 (3 x 0.2^2): v / target^2.
    s.add(3, 0.1, 0.2);
    EXPECT_EQ(s.samplesFor(0.052, 0.0, 400), 12);    // 0.03 / 0.052^2 = 11.1
    EXPECT_EQ(s.samplesFor(0.0, 0.11, 400), 10);     // 0.12 / 0.11^2 = 9.9
    EXPECT_EQ(s.samplesFor(0.052, 0.052, 400), 45);  // the rotation's 44.4 governs
    EXPECT_EQ(s.samplesFor(0.01, 0.0, 100), 100);    // 300 capped
    EXPECT_EQ(s.samplesFor(1.0, 1.0, 400), 1);
    EXPECT_EQ(s.samplesFor(0.0, 0.0, 400), 1);
}

TEST(SampleScatter, FindsTheTrackersSigmaAndCoversFewSampleReadings) {
    // Polaris-like jitter, three samples a reading (the fewest a reading at the skin takes).
    const double sigma = 0.05, sigmaDeg = 0.02;
    const int n = 3, R = 3000;
    std::mt19937_64 rng(20261224);
    SampleScatter pool;
    // The run so far: 40 readings.
    for (int i = 0; i < 40; ++i) {
        const Reading r = oneReading(rng, n, sigma, sigmaDeg);
        pool.add(n, r.positionSe, r.rotationSeDeg);
    }
    int missOwn = 0, missTrusted = 0, lowOwn = 0;
    const double trueSe = sigma * std::sqrt(3.0 / n);  // 3-D
    for (int i = 0; i < R; ++i) {
        const Reading r = oneReading(rng, n, sigma, sigmaDeg);
        pool.add(n, r.positionSe, r.rotationSeDeg);
        const double trusted = std::max(r.positionSe, pool.positionStdErrMm(n));
        const double e = r.meanErrorMm.norm();
        if (e > 2.0 * r.positionSe) ++missOwn;
        if (e > 2.0 * trusted) ++missTrusted;
        if (r.positionSe < 0.5 * trueSe) ++lowOwn;
        // The floor is an upper bound of the true standard error once the pool is large, and
        // not far above it.
        EXPECT_GE(pool.positionStdErrMm(n), 0.97 * trueSe);
        EXPECT_LE(pool.positionStdErrMm(n), 1.20 * trueSe);
    }
    // P(chi^2_6 / 6 < 1 / 4) = 4 %: the reading's own estimate is often far too low.
    EXPECT_GT(lowOwn, 0.025 * R);
    // Two own standard errors miss P(F(3, 6) > 4) = 7 % of the time, two trusted ones well
    // under 2 % (0.74 % with the true standard error, less with the floor's upward share).
    EXPECT_GT(missOwn, 0.05 * R);
    EXPECT_LT(missTrusted, 0.02 * R);
    EXPECT_NEAR(pool.positionSigmaMm(), sigma * std::sqrt(3.0), 0.03 * sigma * std::sqrt(3.0));
    EXPECT_NEAR(pool.rotationSigmaDeg(), sigmaDeg * std::sqrt(3.0),
                0.03 * sigmaDeg * std::sqrt(3.0));
}
