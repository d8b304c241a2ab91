#include "control/calibration/StageAxisCalibration.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

#include "control/core/Text.h"

namespace vrcm {

namespace {
}  // namespace

StageAxisCalibrationResult calibrateStageAxes(const std::vector<StageStation>& st,
                                              const StageAxisCalibrationOptions& opt) {
    StageAxisCalibrationResult r;
    const int n = static_cast<int>(st.size());
    r.stations = n;
    if (n < 4) {
        r.status =
            Status::refused("too few stations: " + std::to_string(n) + " (at least 4 needed)");
        return r;
    }
    for (const StageStation& s : st)
        if (!s.commandedMm.allFinite() || !s.positionMm.allFinite()) {
            r.status = Status::refused("a station is not finite");
            return r;
        }
    // Rank of the pattern: singular values of the centred commanded positions.
    Vector3d mean = Vector3d::Zero();
    for (const StageStation& s : st) mean += s.commandedMm;
    mean /= n;
    Eigen::MatrixXd Q(n, 3);
    for (int j = 0; j < n; ++j) Q.row(j) = (st[static_cast<std::size_t>(j)].commandedMm - mean).transpose();
    const Eigen::JacobiSVD<Eigen::MatrixXd> qsvd(Q);
    const Eigen::Vector3d qs = qsvd.singularValues();
    int rank = 0;
    for (int i = 0; i < 3; ++i)
        if (qs[i] > opt.rankTolerance * std::max(qs[0], 1e-300) && qs[i] > 1e-9) ++rank;
    if (rank < 3) {
        r.status =
            Status::refused("the stage motion pattern is rank-deficient: the stations span " +
                            std::to_string(rank) + " dimension(s), 3 needed");
        return r;
    }

    Eigen::MatrixXd X(n, 4);
    Eigen::MatrixXd P(n, 3);
    for (int j = 0; j < n; ++j) {
        const StageStation& s = st[static_cast<std::size_t>(j)];
        X.row(j) << s.commandedMm.transpose(), 1.0;
        P.row(j) = s.positionMm.transpose();
    }
    const Eigen::MatrixXd Bm = X.colPivHouseholderQr().solve(P);  // 4 x 3
    r.matrix = Bm.topRows(3).transpose();
    r.originMm = Bm.row(3).transpose();
    double rss = 0.0;
    for (int j = 0; j < n; ++j) rss += (P.row(j) - X.row(j) * Bm).squaredNorm();
    r.residualRmsMm = std::sqrt(rss / n);

    const Eigen::JacobiSVD<Matrix3d> msvd(r.matrix);
    const Vector3d ms = msvd.singularValues();
    r.conditionNumber = ms[2] > 0 ? ms[0] / ms[2] : std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
        r.scale[i] = r.matrix.col(i).norm();
        r.axesInTracker[static_cast<std::size_t>(i)] =
            r.scale[i] > 0 ? Vector3d(r.matrix.col(i) / r.scale[i]) : Vector3d::Zero();
    }
    for (int i = 0; i < 3; ++i)
        if (r.scale[i] < 1e-9) {
            r.status = Status::refused("stage axis " + std::to_string(i + 1) +
                                       " produced no measurable motion");
            return r;
        }
    r.interAxisAnglesDeg = Vector3d(angleBetweenDeg(r.matrix.col(0), r.matrix.col(1)),
                                    angleBetweenDeg(r.matrix.col(0), r.matrix.col(2)),
                                    angleBetweenDeg(r.matrix.col(1), r.matrix.col(2)));
    if (!(r.conditionNumber <= opt.maxConditionNumber)) {
        r.status = Status::refused("the measured stage motion is degenerate: condition number " +
                                   significant(r.conditionNumber, 3) + " (at most " +
                                   significant(opt.maxConditionNumber, 3) + " accepted)");
        return r;
    }
    r.status = Status::success();
    return r;
}

}  // namespace vrcm
