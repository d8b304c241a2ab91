// control/sensing/PoseAverage: the mean pose and standard errors of one reading. Independent
// samples give the textbook s / sqrt(n) exactly; AR(1) samples give standard errors that match
// the actual spread of the mean over many seeded readings (the white formula understates it).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "control/sensing/PoseAverage.h"

using namespace vrcm;

namespace {

// One reading of n samples: translation = AR(1) noise of per-axis sigma, rotation likewise.
struct Reading {
    double meanX = 0.0;        // the mean's x translation (truth 0)
    double positionSe = 0.0;   // its reported 3-D standard error
    double rotationSeDeg = 0.0;
    double rho = 0.0;
};

Reading oneReading(std::mt19937_64& rng, int n, double rho, double sigma, const SampleCorrelation& c,
                   double dtS) {
    std::normal_distribution<double> w(0.0, 1.0);
    PoseAverage avg(c);
    Vector3d et = Vector3d::Zero(), er = Vector3d::Zero();
    const double innovation = std::sqrt(1.0 - rho * rho);
    for (int i = 0; i < n; ++i) {
        const Vector3d wt(w(rng), w(rng), w(rng)), wr(w(rng), w(rng), w(rng));
        et = i == 0 ? wt : Vector3d(rho * et + innovation * wt);
        er = i == 0 ? wr : Vector3d(rho * er + innovation * wr);
        const Vector3d rv = degToRad(0.1) * er;
        const Pose p = makePose(Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix(), sigma * et);
        avg.add(p, i * dtS);
    }
    Reading r;
    r.meanX = avg.mean().translation().x();
    r.positionSe = avg.positionStdErrMm();
    r.rotationSeDeg = avg.rotationStdErrDeg();
    r.rho = avg.correlation();
    return r;
}

}  // namespace

TEST(PoseAverage, EffectiveSamplesMatchTheirDefinition) {
    for (double rho : {0.0, 0.3, 0.8187, 0.95}) {
        for (int n : {1, 2, 10, 200}) {
            double s = 0.0;
            for (int k = 1; k < n; ++k) s += (n - k) * std::pow(rho, k);
            EXPECT_NEAR(ar1EffectiveSamples(n, rho), double(n) * n / (n + 2.0 * s), 1e-9 * n) << rho << " " << n;
        }
    }
    // Many samples: n (1 - rho) / (1 + rho).
    EXPECT_NEAR(ar1EffectiveSamples(100000, 0.8) / 100000.0, 0.2 / 1.8, 1e-4);
    EXPECT_EQ(ar1StdErrorFactor(50, 0.0), 1.0);
    // Two samples of rho 0.99 are worth 4 / 3.98 = 1.005: a factor sqrt(1 / 0.005); one sample
    // (n_eff = 1) has no standard error at all.
    EXPECT_NEAR(ar1StdErrorFactor(2, 0.99), std::sqrt(1.0 / (4.0 / 3.98 - 1.0)), 1e-6);
    EXPECT_TRUE(std::isinf(ar1StdErrorFactor(1, 0.5)));
    EXPECT_NEAR(ar1Correlation(0.01, 0.05), std::exp(-0.2), 1e-15);
    EXPECT_EQ(ar1Correlation(0.01, 0.0), 0.0);
}

TEST(PoseAverage, WithoutCorrelationItIsTheTextbookMean) {
    // Three known translations: mean 2, sample variance per axis 1 (x), 0 (y, z): SE sqrt(1/3).
    PoseAverage avg;
    for (double x : {1.0, 2.0, 3.0}) avg.add(makePose(Matrix3d::Identity(), Vector3d(x, 5, -1)), x);
    EXPECT_EQ(avg.count(), 3);
    EXPECT_NEAR(avg.mean().translation().x(), 2.0, 1e-15);
    EXPECT_NEAR(avg.mean().translation().y(), 5.0, 1e-15);
    EXPECT_NEAR(avg.positionStdErrMm(), std::sqrt(1.0 / 3.0), 1e-15);
    EXPECT_EQ(avg.rotationStdErrDeg(), 0.0);
    EXPECT_EQ(avg.correlation(), 0.0);
    EXPECT_EQ(avg.effectiveSamples(), 3.0);
}

TEST(PoseAverage, CorrelatedStandardErrorsMatchTheSpreadOfTheMean) {
    // 100 Hz, tau 0.05 s: rho = exp(-0.2) = 0.819; 60 samples are worth n_eff = 6.5. Over R
    // seeded readings the RMS of the mean's x is the true standard error per axis; the reported
    // 3-D SE / sqrt(3) should match it, the white formula should be about sqrt(n / n_eff) = 3
    // times too small. R = 4000: the RMS is known to about 1 / sqrt(2 R) = 1.1 %, the SE's
    // mean (itself noisy, n_eff small) to a few percent; tolerance 10 %.
    const double rho = std::exp(-0.2), sigma = 0.3, dt = 0.01;
    const int n = 60, R = 4000;
    SampleCorrelation known;
    known.correlationTimeS = 0.05;
    SampleCorrelation none;
    std::mt19937_64 rngA(7), rngB(7);
    double sumX2 = 0.0, sumSe2 = 0.0, sumWhite2 = 0.0, sumRot2 = 0.0;
    for (int i = 0; i < R; ++i) {
        const Reading a = oneReading(rngA, n, rho, sigma, known, dt);
        const Reading b = oneReading(rngB, n, rho, sigma, none, dt);
        EXPECT_EQ(a.meanX, b.meanX);  // the correlation changes the errors, never the mean
        EXPECT_NEAR(a.rho, rho, 1e-12);
        sumX2 += a.meanX * a.meanX;
        sumSe2 += a.positionSe * a.positionSe / 3.0;
        sumWhite2 += b.positionSe * b.positionSe / 3.0;
        sumRot2 += a.rotationSeDeg * a.rotationSeDeg / 3.0;
    }
    const double actual = std::sqrt(sumX2 / R);
    const double expected = sigma / std::sqrt(ar1EffectiveSamples(n, rho));
    EXPECT_NEAR(actual, expected, 0.05 * expected);  // the AR(1) mean's spread is as derived
    EXPECT_NEAR(std::sqrt(sumSe2 / R), actual, 0.10 * actual);
    EXPECT_LT(std::sqrt(sumWhite2 / R), 0.45 * actual);  // white understates by ~3x
    // Rotation: per-axis sigma 0.1 deg.
    const double rotExpected = 0.1 / std::sqrt(ar1EffectiveSamples(n, rho));
    EXPECT_NEAR(std::sqrt(sumRot2 / R), rotExpected, 0.10 * rotExpected);
}

TEST(PoseAverage, EstimatedCorrelationFindsTheJittersRho) {
    // Estimated from each reading's own samples (no known correlation time): 400 samples of
    // rho = 0.8: the lag-1 estimate's sd is about sqrt((1 - rho^2) / n) = 0.03 per series,
    // biased down by about (1 + 4 rho) / n = 0.01; pooled over six series, averaged over 50
    // readings.
    SampleCorrelation est;
    est.estimate = true;
    std::mt19937_64 rng(11);
    double sum = 0.0;
    for (int i = 0; i < 50; ++i) sum += oneReading(rng, 400, 0.8, 1.0, est, 0.01).rho;
    EXPECT_NEAR(sum / 50, 0.8, 0.03);
    // White samples estimate about zero (clamped at 0 from below).
    double white = 0.0;
    for (int i = 0; i < 50; ++i) white += oneReading(rng, 400, 0.0, 1.0, est, 0.01).rho;
    EXPECT_LT(white / 50, 0.03);
}
