// Spin calibration maths on synthetic poses: exact recovery and orientation, noise statistics
// against the first-order prediction, and each refusal.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Dense>

#include "control/calibration/SpinCalibration.h"

using namespace vrcm;

namespace {

const Vector3d kAxis = Vector3d(0.3, -0.5, 0.81).normalized();  // base -> tip, sensor frame
const Vector3d kTip = Vector3d(-10, 15, 0) + 120 * kAxis;        // on the tip side of the sensor

Matrix3d noise(std::mt19937_64& rng, double sigmaRad) {
    std::normal_distribution<double> g(0, sigmaRad);
    const Vector3d w(g(rng), g(rng), g(rng));
    return w.norm() > 0 ? Matrix3d(Eigen::AngleAxisd(w.norm(), w.normalized())) : Matrix3d::Identity();
}

// Spins about the shaft by angles uniform in [-range, range], rotation noise per-axis sigma.
std::vector<Pose> spinPoses(std::mt19937_64& rng, int n, double rangeDeg, double sigmaRad,
                            const Vector3d& axis = kAxis, const Vector3d& tip = kTip) {
    std::uniform_real_distribution<double> u(-1, 1);
    const Pose center = makePose(rotationFromAxisAngleDeg(Vector3d(2, -1, 1), 70), Vector3d(30, 80, -200));
    std::vector<Pose> out;
    for (int k = 0; k < n; ++k) {
        Pose spin = Pose::Identity();
        spin.linear() = Eigen::AngleAxisd(degToRad(rangeDeg) * u(rng), axis).toRotationMatrix();
        spin.translation() = tip - spin.linear() * tip;
        out.push_back(center * spin);
    }
    if (sigmaRad > 0)
        for (Pose& p : out) p.linear() = p.linear() * noise(rng, sigmaRad);
    return out;
}

std::vector<Pose> withNoise(std::vector<Pose> poses, std::mt19937_64& rng, double sigmaRad) {
    for (Pose& p : poses) p.linear() = p.linear() * noise(rng, sigmaRad);
    return poses;
}

// First-order axis MSE: 2 sigma^2 (1/l2 + 1/l3) of the noise-free A (see SpinCalibration.h).
double predictedMse(const std::vector<Pose>& clean, double sigmaRad) {
    const std::size_t half = (clean.size() + 1) / 2;
    Matrix3d A = Matrix3d::Zero();
    for (std::size_t k = 0; k + half < clean.size(); ++k) {
        const Matrix3d b = clean[k].linear().transpose() * clean[k + half].linear() - Matrix3d::Identity();
        A += b.transpose() * b;
    }
    const Eigen::SelfAdjointEigenSolver<Matrix3d> es(A);
    return 2 * sigmaRad * sigmaRad * (1 / es.eigenvalues()[1] + 1 / es.eigenvalues()[2]);
}

}  // namespace

TEST(SpinCalibration, NoiseFreeRecoversTheAxisBaseToTip) {
    std::mt19937_64 rng(1);
    const SpinCalibrationResult r = calibrateSpin(spinPoses(rng, 40, 180, 0.0), kTip);
    ASSERT_TRUE(r.ok()) << r.status.message();
    EXPECT_LT(angleBetweenDeg(r.axisInSensor, kAxis), 1e-6);
    EXPECT_LT(r.errorDeg, 1e-6);
    EXPECT_EQ(r.posesUsed, 40);
}

TEST(SpinCalibration, OrientationFollowsThePivotTip) {
    // The same spin seen with the tip on the other side of the sensor flips the axis.
    std::mt19937_64 rng(2);
    const std::vector<Pose> poses = spinPoses(rng, 30, 180, 0.0);
    const Vector3d otherTip = Vector3d(-10, 15, 0) - 60 * kAxis;
    const SpinCalibrationResult r = calibrateSpin(poses, otherTip);
    ASSERT_TRUE(r.ok()) << r.status.message();
    EXPECT_LT(angleBetweenDeg(r.axisInSensor, -kAxis), 1e-6);
}

TEST(SpinCalibration, NoisyErrorsMatchTheFirstOrderPrediction) {
    // Over 300 seeds the mean of angle^2 / predicted MSE is 1 (sd about sqrt(2/600) = 0.06).
    const double sigma = degToRad(0.5) / std::sqrt(3.0);
    double ratio = 0, reported = 0;
    const int trials = 300;
    for (int t = 0; t < trials; ++t) {
        std::mt19937_64 rng(500 + static_cast<unsigned>(t));
        const std::vector<Pose> clean = spinPoses(rng, 60, 180, 0.0);
        const std::vector<Pose> noisy = withNoise(clean, rng, sigma);
        const SpinCalibrationResult r = calibrateSpin(noisy, kTip);
        ASSERT_TRUE(r.ok()) << r.status.message();
        const double pred = predictedMse(clean, sigma);
        const double e = degToRad(angleBetweenDeg(r.axisInSensor, kAxis));
        ratio += e * e / pred;
        reported += degToRad(r.errorDeg) * degToRad(r.errorDeg) / pred;
    }
    EXPECT_NEAR(ratio / trials, 1.0, 0.25);
    EXPECT_NEAR(reported / trials, 1.0, 0.15);
}

TEST(SpinCalibration, RefusesTooFewPoses) {
    std::mt19937_64 rng(3);
    const SpinCalibrationResult r = calibrateSpin(spinPoses(rng, 3, 180, 0.0), kTip);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("too few poses"), std::string::npos) << r.status.message();
}

TEST(SpinCalibration, RefusesTooLittleSpin) {
    std::mt19937_64 rng(4);
    const SpinCalibrationResult r = calibrateSpin(spinPoses(rng, 40, 5, 0.0), kTip);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("not enough spin"), std::string::npos) << r.status.message();
}

TEST(SpinCalibration, RefusesAnAmbiguousOrientation) {
    std::mt19937_64 rng(5);
    const Vector3d perpendicularTip = kAxis.unitOrthogonal() * 50;  // u . tip = 0
    const SpinCalibrationResult r =
        calibrateSpin(spinPoses(rng, 40, 180, 0.0, kAxis, perpendicularTip), perpendicularTip);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("cannot orient the axis"), std::string::npos)
        << r.status.message();
}

TEST(SpinCalibration, RefusesRotationsThatAreNotAboutOneAxis) {
    std::mt19937_64 rng(6);
    std::normal_distribution<double> g(0, 1);
    std::vector<Pose> poses;
    for (int k = 0; k < 40; ++k)
        poses.push_back(makePose(rotationFromAxisAngleDeg(Vector3d(g(rng), g(rng), g(rng)), 60 * g(rng)), Vector3d::Zero()));
    const SpinCalibrationResult r = calibrateSpin(poses, kTip);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("too uncertain"), std::string::npos) << r.status.message();
}

TEST(SpinCalibration, ToolCalibrationPlacesTheBaseAlongTheAxis) {
    const ToolCalibration t = makeToolCalibration(kTip, kAxis, 100.0);
    EXPECT_LT((t.tipInSensorMm - t.baseInSensorMm - 100.0 * kAxis).norm(), 1e-12);
    EXPECT_LT(angleBetweenDeg(t.axisInSensor(), kAxis), 1e-9);
}
