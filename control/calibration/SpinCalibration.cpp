#include "control/calibration/SpinCalibration.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "control/core/Text.h"

namespace vrcm {

namespace {
SpinCalibrationResult refused(std::string why) {
    SpinCalibrationResult r;
    r.status = Status::refused(std::move(why));
    return r;
}
}  // namespace

SpinCalibrationResult calibrateSpin(const std::vector<Pose>& poses, const Vector3d& tip,
                                    const SpinCalibrationOptions& opt) {
    const int n = static_cast<int>(poses.size());
    const int need = std::max(opt.minPoses, 4);
    if (n < need)
        return refused("too few poses: " + std::to_string(n) + " (at least " + std::to_string(need) +
                       " needed)");
    for (const Pose& p : poses)
        if (!p.matrix().allFinite()) return refused("a pose is not finite");
    if (!tip.allFinite()) return refused("the pivot tip is not finite");

    const std::size_t half = static_cast<std::size_t>((n + 1) / 2);
    std::vector<Matrix3d> B;
    B.reserve(static_cast<std::size_t>(n) - half);
    Matrix3d A = Matrix3d::Zero();
    double range = 0.0;
    for (std::size_t k = 0; k + half < poses.size(); ++k) {
        const Matrix3d rel = poses[k].linear().transpose() * poses[k + half].linear();
        range = std::max(range, radToDeg(Eigen::AngleAxisd(rel).angle()));
        const Matrix3d b = rel - Matrix3d::Identity();
        B.push_back(b);
        A += b.transpose() * b;
    }
    SpinCalibrationResult r;
    r.spinRangeDeg = range;
    r.posesUsed = 2 * static_cast<int>(B.size());
    if (range < opt.minSpinDeg) {
        r.status = Status::refused("not enough spin: " + fixed(range, 3) + " deg (at least " +
                                   fixed(opt.minSpinDeg, 3) + " deg needed)");
        return r;
    }
    const Eigen::SelfAdjointEigenSolver<Matrix3d> es(A);
    if (es.info() != Eigen::Success) return refused("eigen decomposition failed");
    Vector3d u = es.eigenvectors().col(0).normalized();  // eigenvalues ascending
    const double l2 = es.eigenvalues()[1], l3 = es.eigenvalues()[2];
    if (!(l2 > 0)) return refused("the rotations do not determine an axis");

    const double along = u.dot(tip);
    if (std::abs(along) < opt.minTipAlongAxisMm)
        return refused("cannot orient the axis: the sensor is level with the tip along the shaft (" +
                       fixed(along, 3) + " mm)");
    if (along < 0) u = -u;

    const int m = static_cast<int>(B.size());
    double rss = 0.0;
    for (const Matrix3d& b : B) rss += (b * u).squaredNorm();
    const double sigma2 = m > 1 ? rss / (2.0 * m - 2.0) : 0.0;
    r.axisInSensor = u;
    r.residualRmsDeg = m > 0 ? radToDeg(std::sqrt(rss / m)) : 0.0;
    r.errorDeg = radToDeg(std::sqrt(sigma2 * (1.0 / l2 + 1.0 / l3)));
    if (r.errorDeg > opt.maxErrorDeg) {
        r.status = Status::refused("spin axis too uncertain: " + fixed(r.errorDeg, 3) +
                                   " deg (at most " + fixed(opt.maxErrorDeg, 3) +
                                   " deg accepted); were the rotations about the shaft?");
        return r;
    }
    r.status = Status::success();
    return r;
}

ToolCalibration makeToolCalibration(const Vector3d& tipInSensorMm, const Vector3d& axisInSensor,
                                    double nominalLengthMm) {
    ToolCalibration t;
    t.tipInSensorMm = tipInSensorMm;
    t.baseInSensorMm = tipInSensorMm - nominalLengthMm * axisInSensor.normalized();
    return t;
}

}  // namespace vrcm
