// Paired-point rigid registration: exact recovery, the reflection guard, FRE and TRE against
// Fitzpatrick and West's expectations under seeded noise, and every warning and refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "control/registration/PointRegistration.h"

using namespace vrcm;

namespace {

// Eight fiducials around a target, not coplanar (a phantom-like layout, mm).
std::vector<Vector3d> layout() {
    return {{-60, 50, -50}, {55, 50, -45}, {50, 50, 55}, {-45, 50, 60},
            {90, 20, 15},   {-90, 5, -20}, {-5, 25, 80}, {10, 45, -75}};
}

Pose truth() { return makePose(rotationFromAxisAngleDeg(Vector3d(0.3, -1, 0.5), 37), Vector3d(120, -40, 310)); }

std::vector<Vector3d> mapped(const Pose& T, const std::vector<Vector3d>& p) {
    std::vector<Vector3d> out;
    for (const Vector3d& x : p) out.push_back(T * x);
    return out;
}

}  // namespace

TEST(PointRegistration, RecoversAKnownTransformExactly) {
    const std::vector<Vector3d> m = layout();
    const Result<RigidRegistration> r = registerPointsRigid(m, mapped(truth(), m));
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_LT((r->movingToFixed.matrix() - truth().matrix()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(r->freMm, 1e-9);
    for (double e : r->residualsMm) EXPECT_LT(e, 1e-9);
    EXPECT_TRUE(r->warnings.empty());
}

TEST(PointRegistration, ReflectionIsGuardedForPlanarPoints) {
    // Four coplanar points and their mirror image about the plane x = 50: the unguarded SVD
    // solution is that reflection (det -1, zero error); the guarded one must be a rotation.
    const std::vector<Vector3d> m = {{0, 0, 0}, {100, 0, 0}, {0, 80, 0}, {100, 80, 10}};
    std::vector<Vector3d> f;
    for (const Vector3d& p : m) f.push_back(Vector3d(100 - p.x(), p.y(), p.z()) + Vector3d(1, 2, 3));
    const Pose T = fitRigid(m, f);
    EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
    EXPECT_LT((T.linear().transpose() * T.linear() - Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    // A mirrored set cannot be matched by a rotation: the residual stays large.
    const Result<RigidRegistration> r = registerPointsRigid(m, f);
    ASSERT_TRUE(r.ok());
    EXPECT_GT(r->freMm, 1.0);
}

TEST(PointRegistration, ConfigurationAxesAndTreFormula) {
    // Four points on a square in the z = 0 plane, half-side a: lambda = (a^2/2, a^2/2, 0).
    const double a = 40;
    const std::vector<Vector3d> m = {{a, a, 0}, {-a, a, 0}, {-a, -a, 0}, {a, -a, 0}};
    const FiducialConfiguration c = analyseConfiguration(m);
    EXPECT_NEAR(c.spreadMm[0], a, 1e-9);
    EXPECT_NEAR(c.spreadMm[1], a, 1e-9);
    EXPECT_NEAR(c.spreadMm[2], 0.0, 1e-9);
    // f_k: distance from the in-plane axes sqrt(a^2), from the normal sqrt(2) a.
    EXPECT_NEAR(c.rmsDistanceFromAxisMm[0], a, 1e-9);
    EXPECT_NEAR(c.rmsDistanceFromAxisMm[2], std::sqrt(2.0) * a, 1e-9);
    // At the centroid TRE^2 = FLE^2 / N; at height h on the normal:
    // d = (h, h, 0) from the axes: TRE^2 = FLE^2/N (1 + (h^2/a^2 + h^2/a^2) / 3).
    EXPECT_NEAR(expectedTreMm(c, 4, Vector3d::Zero(), 1.0), 0.5, 1e-12);
    const double h = 60;
    EXPECT_NEAR(expectedTreMm(c, 4, Vector3d(0, 0, h), 1.0),
                std::sqrt(0.25 * (1 + (2 * h * h / (a * a)) / 3)), 1e-12);
}

TEST(PointRegistration, NoisyFreAndTreMatchFitzpatrickWest) {
    // Isotropic noise on the tracker side, FLE 3-D RMS = sigma sqrt(3); seeded Monte Carlo.
    const std::vector<Vector3d> m = layout();
    const Pose T = truth();
    const Vector3d target(12, -40, -8);
    const double sigma = 0.4, fle = sigma * std::sqrt(3.0);
    const int N = static_cast<int>(m.size()), trials = 4000;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> g(0, sigma);
    double fre2 = 0, tre2 = 0, fleEst2 = 0;
    for (int t = 0; t < trials; ++t) {
        std::vector<Vector3d> f = mapped(T, m);
        for (Vector3d& p : f) p += Vector3d(g(rng), g(rng), g(rng));
        const Result<RigidRegistration> r = registerPointsRigid(m, f);
        ASSERT_TRUE(r.ok());
        fre2 += r->freMm * r->freMm;
        fleEst2 += r->fleEstimateMm * r->fleEstimateMm;
        tre2 += (r->movingToFixed * target - T * target).squaredNorm();
    }
    fre2 /= trials;
    tre2 /= trials;
    fleEst2 /= trials;
    // <FRE^2> = (1 - 2/N) FLE^2 and the FLE estimate is unbiased in the square.
    EXPECT_NEAR(fre2 / ((1.0 - 2.0 / N) * fle * fle), 1.0, 0.03);
    EXPECT_NEAR(fleEst2 / (fle * fle), 1.0, 0.03);
    const double expected = expectedTreMm(analyseConfiguration(m), N, target, fle);
    EXPECT_NEAR(std::sqrt(tre2) / expected, 1.0, 0.04) << "TRE " << std::sqrt(tre2) << " expected " << expected;
    // Far from the fiducials the TRE grows, as the formula says.
    const Vector3d far(12, -240, -8);
    double farTre2 = 0;
    std::mt19937_64 rng2(8);
    for (int t = 0; t < trials; ++t) {
        std::vector<Vector3d> f = mapped(T, m);
        for (Vector3d& p : f) p += Vector3d(g(rng2), g(rng2), g(rng2));
        const Result<RigidRegistration> r = registerPointsRigid(m, f);
        farTre2 += (r->movingToFixed * far - T * far).squaredNorm();
    }
    const double farExpected = expectedTreMm(analyseConfiguration(m), N, far, fle);
    EXPECT_GT(farExpected, 2 * expected);
    EXPECT_NEAR(std::sqrt(farTre2 / trials) / farExpected, 1.0, 0.04);
}

TEST(PointRegistration, NoWarningsOnAGoodNoisyRegistration) {
    const std::vector<Vector3d> m = layout();
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g(0, 0.3);
    for (int t = 0; t < 200; ++t) {
        std::vector<Vector3d> f = mapped(truth(), m);
        for (Vector3d& p : f) p += Vector3d(g(rng), g(rng), g(rng));
        const Result<RigidRegistration> r = registerPointsRigid(m, f);
        ASSERT_TRUE(r.ok());
        EXPECT_TRUE(r->warnings.empty()) << r->warnings.front().message;
    }
}

TEST(PointRegistration, RefusesTooFewPointsCollinearAndMismatchedCounts) {
    const std::vector<Vector3d> two = {{0, 0, 0}, {10, 0, 0}};
    Result<RigidRegistration> r = registerPointsRigid(two, two);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
    EXPECT_NE(r.message().find("at least 3"), std::string::npos) << r.message();

    const std::vector<Vector3d> line = {{0, 0, 0}, {10, 0, 0}, {25, 0, 0}, {40, 0, 0}};
    r = registerPointsRigid(line, mapped(truth(), line));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("one line"), std::string::npos) << r.message();

    const std::vector<Vector3d> same = {{5, 5, 5}, {5, 5, 5}, {5, 5, 5}};
    r = registerPointsRigid(same, same);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("coincide"), std::string::npos) << r.message();

    r = registerPointsRigid(layout(), two);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("8 image fiducials but 2 tracker"), std::string::npos) << r.message();
}

TEST(PointRegistration, WarnsOnThreePoints) {
    const std::vector<Vector3d> m = {{0, 0, 0}, {80, 0, 0}, {10, 70, 20}};
    const Result<RigidRegistration> r = registerPointsRigid(m, mapped(truth(), m));
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->hasWarning("few-points"));
    EXPECT_LT((r->movingToFixed.matrix() - truth().matrix()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(PointRegistration, WarnsOnNearlyCollinearFiducials) {
    // Along x over 150 mm, 4 mm off the line: registrable, but poorly conditioned.
    const std::vector<Vector3d> m = {{0, 0, 0}, {50, 4, 0}, {100, -3, 2}, {150, 1, -4}, {75, 0, 3}};
    std::vector<Vector3d> f = mapped(truth(), m);
    f[1] += Vector3d(0.1, 0, 0);
    const Result<RigidRegistration> r = registerPointsRigid(m, f);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_TRUE(r->hasWarning("nearly-collinear"));
    // The TRE formula says it too: far off the line the expected error is large.
    EXPECT_GT(expectedTreMm(r->configuration, 5, Vector3d(75, 100, 0), 1.0),
              5 * expectedTreMm(r->configuration, 5, Vector3d(75, 0, 0), 1.0));
    // A well spread set gives no such warning.
    const Result<RigidRegistration> good = registerPointsRigid(layout(), mapped(truth(), layout()));
    EXPECT_FALSE(good->hasWarning("nearly-collinear"));
}

TEST(PointRegistration, WarnsOnASwappedPairAndNamesIt) {
    const std::vector<Vector3d> m = layout();
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(0, 0.3);
    std::vector<Vector3d> f = mapped(truth(), m);
    for (Vector3d& p : f) p += Vector3d(g(rng), g(rng), g(rng));
    std::swap(f[2], f[5]);
    const std::vector<std::string> labels = {"F-1", "F-2", "F-3", "F-4", "F-5", "F-6", "F-7", "F-8"};
    const Result<RigidRegistration> r = registerPointsRigid(m, f, {}, labels);
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(r->hasWarning("swapped-pair"));
    for (const RegistrationWarning& w : r->warnings)
        if (w.code == "swapped-pair") {
            EXPECT_EQ(w.first, 2);
            EXPECT_EQ(w.second, 5);
            EXPECT_NE(w.message.find("'F-3' and 'F-6'"), std::string::npos) << w.message;
        }
    EXPECT_FALSE(r->hasWarning("outlier"));  // the swap explains it
}

TEST(PointRegistration, WarnsOnAnOutlier) {
    const std::vector<Vector3d> m = layout();
    std::mt19937_64 rng(5);
    std::normal_distribution<double> g(0, 0.2);
    std::vector<Vector3d> f = mapped(truth(), m);
    for (Vector3d& p : f) p += Vector3d(g(rng), g(rng), g(rng));
    f[4] += Vector3d(0, 6, 0);
    const Result<RigidRegistration> r = registerPointsRigid(m, f);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->hasWarning("outlier"));
    EXPECT_FALSE(r->hasWarning("swapped-pair"));
    for (const RegistrationWarning& w : r->warnings)
        if (w.code == "outlier") {
            EXPECT_EQ(w.first, 4);
        }
}
