// Pivot calibration maths on synthetic poses: exact recovery, outlier rejection, noise
// statistics against the first-order prediction, and each refusal.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Dense>

#include "control/calibration/PivotCalibration.h"

using namespace vrcm;

namespace {

struct PivotData {
    std::vector<Pose> poses;
    Vector3d tip{12, -25, 140};
    Vector3d pivot{80, 40, -120};
};

Matrix3d randomRotation(std::mt19937_64& rng, double maxDeg) {
    std::normal_distribution<double> n(0, 1);
    std::uniform_real_distribution<double> u(0, 1);
    const Vector3d axis = Vector3d(n(rng), n(rng), n(rng)).normalized();
    return Eigen::AngleAxisd(degToRad(maxDeg) * u(rng), axis).toRotationMatrix();
}

// Poses pivoting about the divot, with per-axis translation noise sigmaT.
PivotData makePoses(std::mt19937_64& rng, int n, double maxTiltDeg, double sigmaT) {
    PivotData d;
    std::normal_distribution<double> g(0, 1);
    const Matrix3d center = rotationFromAxisAngleDeg(Vector3d(1, 2, 3), 40);
    for (int k = 0; k < n; ++k) {
        const Matrix3d R = randomRotation(rng, maxTiltDeg) * center;
        const Vector3d t = d.pivot - R * d.tip + sigmaT * Vector3d(g(rng), g(rng), g(rng));
        d.poses.push_back(makePose(R, t));
    }
    return d;
}

// sigma^2 * trace of the tip block of (A^T A)^-1, A = stacked [R_k  -I].
double predictedTipMse(const std::vector<Pose>& poses, double sigmaT) {
    Eigen::Matrix<double, 6, 6> N = Eigen::Matrix<double, 6, 6>::Zero();
    for (const Pose& p : poses) {
        Eigen::Matrix<double, 3, 6> a;
        a << p.linear(), -Matrix3d::Identity();
        N += a.transpose() * a;
    }
    const Eigen::Matrix<double, 6, 6> C = N.inverse();
    return sigmaT * sigmaT * C.topLeftCorner<3, 3>().trace();
}

}  // namespace

TEST(PivotCalibration, NoiseFreeRecoversTheTruth) {
    std::mt19937_64 rng(1);
    const PivotData d = makePoses(rng, 60, 35, 0.0);
    const PivotCalibrationResult r = calibratePivot(d.poses);
    ASSERT_TRUE(r.ok()) << r.status.message();
    EXPECT_LT((r.tipInSensorMm - d.tip).norm(), 1e-6);
    EXPECT_LT((r.pivotPointMm - d.pivot).norm(), 1e-6);
    EXPECT_LT(r.rmsErrorMm, 1e-6);
    EXPECT_EQ(r.posesUsed, 60);
    EXPECT_EQ(r.outliers, 0);
    EXPECT_GT(r.rotationSpanDeg, 15.0);
}

TEST(PivotCalibration, RejectsGrossOutliers) {
    std::mt19937_64 rng(2);
    PivotData d = makePoses(rng, 100, 35, 0.3);
    for (int k : {3, 17, 40, 66, 91}) d.poses[static_cast<std::size_t>(k)].translation() += Vector3d(15, -10, 8);
    const PivotCalibrationResult r = calibratePivot(d.poses);
    ASSERT_TRUE(r.ok()) << r.status.message();
    EXPECT_GE(r.outliers, 5);
    EXPECT_LE(r.outliers, 8);  // the five, and at most a few 3-sigma tails of 95 clean poses
    EXPECT_EQ(r.posesUsed + r.outliers, 100);
    // Clean RMS residual is about sqrt(3) * 0.3; the outliers would have made it several mm.
    EXPECT_LT(r.rmsErrorMm, 0.7);
    EXPECT_LT((r.tipInSensorMm - d.tip).norm(), 5 * r.tipStandardErrorMm);
}

TEST(PivotCalibration, NoisyErrorsMatchTheFirstOrderPrediction) {
    // With per-axis translation noise sigma, the estimate's covariance is sigma^2 (A^T A)^-1.
    // Over 200 seeds the mean of |error|^2 / predicted is 1 with sd sqrt(2 / 600) = 0.058.
    const double sigma = 1.0;
    double ratio = 0, seRatio = 0;
    const int trials = 200;
    for (int t = 0; t < trials; ++t) {
        std::mt19937_64 rng(100 + static_cast<unsigned>(t));
        const PivotData d = makePoses(rng, 80, 30, sigma);
        const PivotCalibrationResult r = calibratePivot(d.poses);
        ASSERT_TRUE(r.ok()) << r.status.message();
        const double pred = predictedTipMse(d.poses, sigma);
        ratio += (r.tipInSensorMm - d.tip).squaredNorm() / pred;
        seRatio += r.tipStandardErrorMm * r.tipStandardErrorMm / pred;
    }
    EXPECT_NEAR(ratio / trials, 1.0, 0.25);
    // The reported standard error estimates the same quantity from the residuals.
    EXPECT_NEAR(seRatio / trials, 1.0, 0.1);
}

TEST(PivotCalibration, RefusesTooFewPoses) {
    std::mt19937_64 rng(3);
    const PivotData d = makePoses(rng, 5, 35, 0.0);
    const PivotCalibrationResult r = calibratePivot(d.poses);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("too few poses"), std::string::npos) << r.status.message();
    EXPECT_EQ(r.status.kind(), ErrorKind::Refused);  // valid poses, too few: collect more and retry
}

TEST(PivotCalibration, RefusesTooLittleRotation) {
    std::mt19937_64 rng(4);
    const PivotData d = makePoses(rng, 50, 5, 0.0);  // pairwise at most 10 deg
    const PivotCalibrationResult r = calibratePivot(d.poses);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("not enough rotation"), std::string::npos)
        << r.status.message();
    EXPECT_LT(r.rotationSpanDeg, 15.0);
}

TEST(PivotCalibration, RefusesAnErrorAboveTheThreshold) {
    std::mt19937_64 rng(5);
    const PivotData d = makePoses(rng, 50, 35, 2.0);
    PivotCalibrationOptions o;
    o.maxRmsErrorMm = 1.0;
    const PivotCalibrationResult r = calibratePivot(d.poses, o);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status.message().find("pivot error too high"), std::string::npos)
        << r.status.message();
    EXPECT_GT(r.rmsErrorMm, 1.0);
}

TEST(PivotCalibration, RefusesNonFinitePoses) {
    std::mt19937_64 rng(6);
    PivotData d = makePoses(rng, 30, 35, 0.0);
    d.poses[7].translation().x() = std::nan("");
    EXPECT_FALSE(calibratePivot(d.poses).ok());
}

TEST(PivotCalibration, ThresholdFollowsTheTrackersNominalAccuracy) {
    EXPECT_DOUBLE_EQ(pivotRmsThresholdMm(0.0, 0.0), 0.5);
    // FOB-2004 (2.54 mm, 0.5 deg): the orientation noise over a 150 mm lever adds 1.31 mm.
    const double rot = degToRad(0.5) * 150.0;
    EXPECT_NEAR(pivotRmsThresholdMm(2.54, 0.5), 3.0 * std::sqrt(2.54 * 2.54 + rot * rot) + 0.5, 1e-12);
    EXPECT_GT(pivotRmsThresholdMm(0.48, 0.3), pivotRmsThresholdMm(0.12, 0.1));
    // Pivoting data seen through a tracker of Aurora accuracy (0.48 mm, 0.3 deg RMS) pass the
    // threshold derived from those figures; data six times noisier are refused.
    const double posRms = 0.48, rotRmsDeg = 0.3;
    PivotCalibrationOptions o;
    o.maxRmsErrorMm = pivotRmsThresholdMm(posRms, rotRmsDeg);
    for (double scale : {1.0, 6.0}) {
        std::mt19937_64 rng(21);
        std::normal_distribution<double> g(0, 1);
        PivotData d = makePoses(rng, 200, 35, 0.0);
        for (Pose& p : d.poses) {
            const double st = scale * posRms / std::sqrt(3.0), sr = scale * degToRad(rotRmsDeg) / std::sqrt(3.0);
            const Vector3d dphi(sr * g(rng), sr * g(rng), sr * g(rng));
            p.linear() = Eigen::AngleAxisd(dphi.norm(), dphi.normalized()).toRotationMatrix() * p.linear();
            p.translation() += Vector3d(st * g(rng), st * g(rng), st * g(rng));
        }
        const PivotCalibrationResult r = calibratePivot(d.poses, o);
        if (scale == 1.0) {
            EXPECT_TRUE(r.ok()) << r.status.message() << " (rms " << r.rmsErrorMm << ", threshold "
                                << o.maxRmsErrorMm << ")";
        } else {
            EXPECT_FALSE(r.ok()) << "rms " << r.rmsErrorMm << ", threshold " << o.maxRmsErrorMm;
        }
    }
}
