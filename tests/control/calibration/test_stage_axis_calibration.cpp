// Stage-axis calibration maths: exact recovery with hand-worked axes, scales and angles, noise
// statistics against the least-squares prediction, and each refusal.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Dense>

#include "control/calibration/StageAxisCalibration.h"

using namespace vrcm;

namespace {

// Columns: 2 * x, 1 * (cos 60, sin 60, 0), 0.5 * z, then a rotation into the tracker.
Matrix3d skewedM() {
    Matrix3d S;
    S.col(0) = 2.0 * Vector3d::UnitX();
    S.col(1) = Vector3d(0.5, std::sqrt(3.0) / 2, 0);
    S.col(2) = 0.5 * Vector3d::UnitZ();
    return rotationFromAxisAngleDeg(Vector3d(1, -1, 2), 33) * S;
}

std::vector<Vector3d> pattern(double a) {
    return {Vector3d::Zero(), a * Vector3d::UnitX(), -a * Vector3d::UnitX(), a * Vector3d::UnitY(),
            -a * Vector3d::UnitY(), a * Vector3d::UnitZ(), -a * Vector3d::UnitZ(), Vector3d::Zero()};
}

std::vector<StageStation> stations(const Matrix3d& M, const std::vector<Vector3d>& q, double sigma,
                                   std::mt19937_64& rng) {
    std::normal_distribution<double> g(0, 1);
    const Vector3d c(50, -20, 300);
    std::vector<StageStation> out;
    for (const Vector3d& qi : q) out.push_back({qi, c + M * qi + sigma * Vector3d(g(rng), g(rng), g(rng)), 1});
    return out;
}

}  // namespace

TEST(StageAxisCalibration, NoiseFreeRecoversTheMatrixAxesScalesAndAngles) {
    std::mt19937_64 rng(1);
    const Matrix3d M = skewedM();
    const StageAxisCalibrationResult r = calibrateStageAxes(stations(M, pattern(30), 0.0, rng));
    ASSERT_TRUE(r.ok()) << r.status.message();
    EXPECT_LT((r.matrix - M).norm(), 1e-9);
    EXPECT_NEAR(r.scale[0], 2.0, 1e-9);
    EXPECT_NEAR(r.scale[1], 1.0, 1e-9);
    EXPECT_NEAR(r.scale[2], 0.5, 1e-9);
    EXPECT_NEAR(r.interAxisAnglesDeg[0], 60.0, 1e-7);
    EXPECT_NEAR(r.interAxisAnglesDeg[1], 90.0, 1e-7);
    EXPECT_NEAR(r.interAxisAnglesDeg[2], 90.0, 1e-7);
    EXPECT_LT((r.axesInTracker[1] - M.col(1)).norm(), 1e-9);
    EXPECT_LT(r.residualRmsMm, 1e-9);
    const Eigen::JacobiSVD<Matrix3d> svd(M);
    EXPECT_NEAR(r.conditionNumber, svd.singularValues()[0] / svd.singularValues()[2], 1e-9);
    EXPECT_EQ(r.stations, 8);
}

TEST(StageAxisCalibration, NoisyErrorsMatchTheLeastSquaresPrediction) {
    // Each row of M is a linear regression on X = [q 1]: E|dM|_F^2 = 3 sigma^2 tr((X^T X)^-1)_qq.
    // Over 300 seeds the mean ratio is 1 with sd sqrt(2 / 2700) = 0.027.
    const double sigma = 0.3;
    const std::vector<Vector3d> q = pattern(40);
    Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
    for (const Vector3d& qi : q) {
        const Eigen::Vector4d x(qi.x(), qi.y(), qi.z(), 1.0);
        N += x * x.transpose();
    }
    const double predicted = 3 * sigma * sigma * N.inverse().topLeftCorner<3, 3>().trace();
    const Matrix3d M = skewedM();
    double ratio = 0;
    const int trials = 300;
    for (int t = 0; t < trials; ++t) {
        std::mt19937_64 rng(1000 + static_cast<unsigned>(t));
        const StageAxisCalibrationResult r = calibrateStageAxes(stations(M, q, sigma, rng));
        ASSERT_TRUE(r.ok()) << r.status.message();
        ratio += (r.matrix - M).squaredNorm() / predicted;
    }
    EXPECT_NEAR(ratio / trials, 1.0, 0.15);
}

TEST(StageAxisCalibration, RefusesTooFewStations) {
    std::mt19937_64 rng(2);
    const StageAxisCalibrationResult r =
        calibrateStageAxes(stations(skewedM(), {Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY()}, 0.0, rng));
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("too few stations"), std::string::npos) << r.status.message();
}

TEST(StageAxisCalibration, RefusesARankDeficientPattern) {
    std::mt19937_64 rng(3);
    const std::vector<Vector3d> planar = {Vector3d::Zero(), Vector3d(10, 0, 0), Vector3d(0, 10, 0),
                                          Vector3d(-10, 0, 0), Vector3d(0, -10, 0), Vector3d(10, 10, 0)};
    const StageAxisCalibrationResult r = calibrateStageAxes(stations(skewedM(), planar, 0.1, rng));
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("rank-deficient"), std::string::npos) << r.status.message();
    EXPECT_NE(r.status.message().find("span 2"), std::string::npos) << r.status.message();
}

TEST(StageAxisCalibration, RefusesAnAxisThatDidNotMove) {
    std::mt19937_64 rng(4);
    Matrix3d M = skewedM();
    M.col(2).setZero();
    const StageAxisCalibrationResult r = calibrateStageAxes(stations(M, pattern(30), 0.0, rng));
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("stage axis 3 produced no measurable motion"),
              std::string::npos)
        << r.status.message();
}

TEST(StageAxisCalibration, RefusesADegenerateMeasuredMotion) {
    std::mt19937_64 rng(5);
    Matrix3d M = skewedM();
    M.col(2) = M.col(0) + 1e-4 * M.col(1);  // axis 3 nearly parallel to axis 1
    const StageAxisCalibrationResult r = calibrateStageAxes(stations(M, pattern(30), 0.0, rng));
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("degenerate"), std::string::npos) << r.status.message();
    EXPECT_GT(r.conditionNumber, 1000.0);
}
