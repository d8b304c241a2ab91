// Averaging the samples of one fiducial touch: the mean and its spread for a still tool under
// tracker noise, and refusal when the tool moves (drift or spread) or the tracker lost it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/registration/PointSampling.h"

using namespace vrcm;

namespace {

std::vector<TipSample> still(const Vector3d& at, int n, double rms, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0, rms / std::sqrt(3.0));
    std::vector<TipSample> s;
    for (int i = 0; i < n; ++i) s.push_back({i * 0.01, at + Vector3d(g(rng), g(rng), g(rng)), true});
    return s;
}

}  // namespace

TEST(PointSampling, AveragesAStillToolUnderNoise) {
    const Vector3d at(10, -20, 35);
    // FOB-like noise (2.54 mm RMS): many seeds, none refused, the mean within 4 standard errors.
    for (unsigned seed = 1; seed <= 200; ++seed) {
        const Result<AveragedPoint> a = averageStillPoint(still(at, 60, 2.54, seed));
        ASSERT_TRUE(a.ok()) << "seed " << seed << ": " << a.message();
        EXPECT_EQ(a->samplesUsed, 60);
        EXPECT_NEAR(a->rmsSpreadMm, 2.54, 0.8);
        EXPECT_LT((a->pointMm - at).norm(), 4 * 2.54 / std::sqrt(60.0));
        EXPECT_NEAR(a->standardErrorMm, a->rmsSpreadMm / std::sqrt(60.0), 1e-12);
    }
}

TEST(PointSampling, SkipsInvalidSamples) {
    std::vector<TipSample> s = still(Vector3d(1, 2, 3), 30, 0.2, 4);
    for (int i = 0; i < 30; i += 3) {
        s[static_cast<std::size_t>(i)].valid = false;
        s[static_cast<std::size_t>(i)].pointMm = Vector3d(1e6, 0, 0);  // must not be used
    }
    const Result<AveragedPoint> a = averageStillPoint(s);
    ASSERT_TRUE(a.ok()) << a.message();
    EXPECT_EQ(a->samplesUsed, 20);
    EXPECT_EQ(a->samplesInvalid, 10);
    EXPECT_LT((a->pointMm - Vector3d(1, 2, 3)).norm(), 0.2);
}

TEST(PointSampling, RefusesAMovingTool) {
    // A slow slide of 3 mm during the touch, with little noise: drift.
    std::vector<TipSample> s = still(Vector3d(0, 0, 0), 60, 0.1, 9);
    for (std::size_t i = 0; i < s.size(); ++i) s[i].pointMm += Vector3d(3.0 * i / 59.0, 0, 0);
    Result<AveragedPoint> a = averageStillPoint(s);
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.error().kind, ErrorKind::Refused);
    EXPECT_NE(a.message().find("moved"), std::string::npos) << a.message();
    // The same slide hidden in FOB-like noise is not significant per third: accepted, the mean
    // in the middle of the slide.
    s = still(Vector3d(0, 0, 0), 60, 2.54, 10);
    for (std::size_t i = 0; i < s.size(); ++i) s[i].pointMm += Vector3d(0.3 * i / 59.0, 0, 0);
    a = averageStillPoint(s);
    EXPECT_TRUE(a.ok()) << a.message();
}

TEST(PointSampling, RefusesAWanderingTool) {
    // Back and forth by 12 mm: no net drift, but a spread no still tool has.
    std::vector<TipSample> s = still(Vector3d(0, 0, 0), 60, 0.1, 12);
    for (std::size_t i = 0; i < s.size(); ++i) s[i].pointMm += Vector3d(12.0 * std::sin(i * 0.52), 0, 0);
    const Result<AveragedPoint> a = averageStillPoint(s);
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.error().kind, ErrorKind::Refused);
    EXPECT_NE(a.message().find("not still"), std::string::npos) << a.message();
}

TEST(PointSampling, RefusesTooFewSamples) {
    std::vector<TipSample> s = still(Vector3d(0, 0, 0), 12, 0.1, 13);
    for (std::size_t i = 0; i < 6; ++i) s[i].valid = false;
    Result<AveragedPoint> a = averageStillPoint(s);
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.error().kind, ErrorKind::Refused);
    EXPECT_NE(a.message().find("only 6 of 12"), std::string::npos) << a.message();
    a = averageStillPoint({});
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.error().kind, ErrorKind::BadInput);
}
