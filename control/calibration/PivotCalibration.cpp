#include "control/calibration/PivotCalibration.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>

#include "control/core/Text.h"

namespace vrcm {

namespace {

double rotationAngleDeg(const Matrix3d& a, const Matrix3d& b) {
    return radToDeg(Eigen::AngleAxisd(a.transpose() * b).angle());
}

struct Fit {
    Vector3d tip = Vector3d::Zero();
    Vector3d pivot = Vector3d::Zero();
    bool ok = false;
    Eigen::Matrix<double, 6, 6> normalInverse = Eigen::Matrix<double, 6, 6>::Zero();  // (A^T A)^-1
};

Fit solve(const std::vector<Pose>& poses, const std::vector<char>& use) {
    const int n = static_cast<int>(std::count(use.begin(), use.end(), 1));
    Eigen::MatrixXd A(3 * n, 6);
    Eigen::VectorXd b(3 * n);
    int row = 0;
    for (std::size_t k = 0; k < poses.size(); ++k) {
        if (!use[k]) continue;
        A.block<3, 3>(row, 0) = poses[k].linear();
        A.block<3, 3>(row, 3) = -Matrix3d::Identity();
        b.segment<3>(row) = -poses[k].translation();
        row += 3;
    }
    Fit f;
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    if (qr.rank() < 6) return f;
    const Eigen::VectorXd x = qr.solve(b);
    f.tip = x.head<3>();
    f.pivot = x.tail<3>();
    // (A^T A)^-1 = P R^-1 R^-T P^T; its tip block's trace.
    const Eigen::MatrixXd R = qr.matrixR().topLeftCorner(6, 6).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd Rinv = R.inverse();
    const Eigen::MatrixXd cov = qr.colsPermutation() * (Rinv * Rinv.transpose()) *
                                qr.colsPermutation().transpose();
    f.normalInverse = cov;
    f.ok = true;
    return f;
}

PivotCalibrationResult refused(std::string why) {
    PivotCalibrationResult r;
    r.status = Status::refused(std::move(why));
    return r;
}

}  // namespace

double rotationSpanDeg(const std::vector<Pose>& poses) {
    if (poses.size() < 2) return 0.0;
    std::size_t far = 0;
    double best = 0.0;
    for (std::size_t k = 1; k < poses.size(); ++k) {
        const double a = rotationAngleDeg(poses[0].linear(), poses[k].linear());
        if (a > best) {
            best = a;
            far = k;
        }
    }
    for (std::size_t k = 0; k < poses.size(); ++k)
        best = std::max(best, rotationAngleDeg(poses[far].linear(), poses[k].linear()));
    return best;
}

PivotCalibrationResult calibratePivot(const std::vector<Pose>& poses, const PivotCalibrationOptions& opt) {
    const int n = static_cast<int>(poses.size());
    if (n < std::max(opt.minPoses, 3))
        return refused("too few poses: " + std::to_string(n) + " (at least " +
                       std::to_string(std::max(opt.minPoses, 3)) + " needed)");
    for (const Pose& p : poses)
        if (!p.matrix().allFinite()) return refused("a pose is not finite");
    const double span = rotationSpanDeg(poses);
    if (span < opt.minRotationDeg) {
        PivotCalibrationResult r = refused("not enough rotation: " + fixed(span, 3) +
                                           " deg between poses (at least " +
                                           fixed(opt.minRotationDeg, 3) + " deg needed)");
        r.rotationSpanDeg = span;
        return r;
    }

    std::vector<char> use(poses.size(), 1);
    Fit fit;
    std::vector<double> err(poses.size(), 0.0);
    int outliers = 0;
    for (int iter = 0;; ++iter) {
        fit = solve(poses, use);
        if (!fit.ok) return refused("the poses do not determine the tip (rank-deficient)");
        double sum = 0.0, sum2 = 0.0;
        int m = 0;
        for (std::size_t k = 0; k < poses.size(); ++k) {
            err[k] = (poses[k].linear() * fit.tip + poses[k].translation() - fit.pivot).norm();
            if (!use[k]) continue;
            sum += err[k];
            sum2 += err[k] * err[k];
            ++m;
        }
        if (iter >= opt.maxOutlierIterations) break;
        const double mean = sum / m;
        const double sd = std::sqrt(std::max(0.0, sum2 / m - mean * mean));
        const double limit = mean + opt.outlierSigma * sd;
        int removed = 0;
        for (std::size_t k = 0; k < poses.size(); ++k)
            if (use[k] && sd > 0 && err[k] > limit) {
                use[k] = 0;
                ++removed;
            }
        if (removed == 0) break;
        if (m - removed < std::max(opt.minPoses, 3))
            return refused("too few poses left after rejecting outliers: " + std::to_string(m - removed));
        outliers += removed;
    }

    PivotCalibrationResult r;
    r.tipInSensorMm = fit.tip;
    r.pivotPointMm = fit.pivot;
    r.outliers = outliers;
    r.rotationSpanDeg = span;
    double sum = 0.0, sum2 = 0.0;
    int m = 0;
    for (std::size_t k = 0; k < poses.size(); ++k) {
        if (!use[k]) continue;
        sum += err[k];
        sum2 += err[k] * err[k];
        ++m;
    }
    r.posesUsed = m;
    r.meanErrorMm = sum / m;
    r.rmsErrorMm = std::sqrt(sum2 / m);
    // Heteroscedasticity-consistent (sandwich) covariance: rotation noise moves the tip by
    // R (w x tip), not isotropically, so the residuals' own spread per pose is used:
    // Cov = N^-1 (sum g_k g_k^T) N^-1 * 3m / (3m - 6), g_k = A_k^T e_k = [R_k^T e_k; -e_k].
    Eigen::Matrix<double, 6, 6> meat = Eigen::Matrix<double, 6, 6>::Zero();
    for (std::size_t k = 0; k < poses.size(); ++k) {
        if (!use[k]) continue;
        const Vector3d e = poses[k].linear() * fit.tip + poses[k].translation() - fit.pivot;
        Eigen::Matrix<double, 6, 1> g;
        g << poses[k].linear().transpose() * e, -e;
        meat += g * g.transpose();
    }
    const double dof = 3.0 * m - 6.0;
    const Eigen::Matrix<double, 6, 6> cov = fit.normalInverse * meat * fit.normalInverse;
    r.tipStandardErrorMm = dof > 0 ? std::sqrt(std::max(0.0, cov.topLeftCorner<3, 3>().trace() * 3.0 * m / dof)) : 0.0;
    if (r.rmsErrorMm > opt.maxRmsErrorMm) {
        r.status = Status::refused("pivot error too high: RMS " + fixed(r.rmsErrorMm, 3) +
                                   " mm (at most " + fixed(opt.maxRmsErrorMm, 3) + " mm accepted)");
        return r;
    }
    r.status = Status::success();
    return r;
}

double pivotRmsThresholdMm(double positionRmsMm, double orientationRmsDeg) {
    const double rot = degToRad(orientationRmsDeg) * 150.0;
    return 3.0 * std::sqrt(positionRmsMm * positionRmsMm + rot * rot) + 0.5;
}

}  // namespace vrcm
