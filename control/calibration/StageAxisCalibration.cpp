#include "control/calibration/StageAxisCalibration.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

#include "control/core/Text.h"

namespace vrcm {

namespace {

// The matrix's derived figures and the degeneracy refusals, shared by both fits.
void finish(StageAxisCalibrationResult& r, const StageAxisCalibrationOptions& opt) {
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
            return;
        }
    r.interAxisAnglesDeg = Vector3d(angleBetweenDeg(r.matrix.col(0), r.matrix.col(1)),
                                    angleBetweenDeg(r.matrix.col(0), r.matrix.col(2)),
                                    angleBetweenDeg(r.matrix.col(1), r.matrix.col(2)));
    if (!(r.conditionNumber <= opt.maxConditionNumber)) {
        r.status = Status::refused("the measured stage motion is degenerate: condition number " +
                                   significant(r.conditionNumber, 3) + " (at most " +
                                   significant(opt.maxConditionNumber, 3) + " accepted)");
        return;
    }
    r.status = Status::success();
}

// Rank of a set of vectors (rows of Q) by singular values relative to the largest.
int patternRank(const Eigen::MatrixXd& Q, double tolerance) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> qsvd(Q);
    const Eigen::VectorXd qs = qsvd.singularValues();
    int rank = 0;
    for (int i = 0; i < qs.size(); ++i)
        if (qs[i] > tolerance * std::max(qs[0], 1e-300) && qs[i] > 1e-9) ++rank;
    return rank;
}

}  // namespace

StageAxisCalibrationResult calibrateStageAxesFromMoves(const std::vector<StageMove>& mv,
                                                       const StageAxisCalibrationOptions& opt) {
    StageAxisCalibrationResult r;
    const int K = static_cast<int>(mv.size());
    r.moves = K;
    if (K < 3) {
        r.status =
            Status::refused("too few stage moves: " + std::to_string(K) + " (at least 3 needed)");
        return r;
    }
    for (const StageMove& m : mv)
        if (!m.commandedMm.allFinite() || !m.displacementMm.allFinite()) {
            r.status = Status::refused("a stage move is not finite");
            return r;
        }
    Eigen::MatrixXd Q(K, 3), D(K, 3);
    for (int k = 0; k < K; ++k) {
        Q.row(k) = mv[static_cast<std::size_t>(k)].commandedMm.transpose();
        D.row(k) = mv[static_cast<std::size_t>(k)].displacementMm.transpose();
    }
    if (const int rank = patternRank(Q, opt.rankTolerance); rank < 3) {
        r.status = Status::refused("the stage motion pattern is rank-deficient: the moves span " +
                                   std::to_string(rank) + " dimension(s), 3 needed");
        return r;
    }
    const Eigen::MatrixXd Mt = Q.colPivHouseholderQr().solve(D);  // 3 x 3, M^T
    r.matrix = Mt.transpose();

    // Residuals; the across part and its noise gain (see the header).
    const Eigen::MatrixXd H = Q * (Q.transpose() * Q).inverse() * Q.transpose();
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(K, K + 1);
    for (int k = 0; k < K; ++k) {
        B(k, k) = -1.0;
        B(k, k + 1) = 1.0;
    }
    const Eigen::MatrixXd IH = Eigen::MatrixXd::Identity(K, K) - H;
    const Eigen::MatrixXd G = IH * B * B.transpose() * IH;
    double rss = 0.0, across2 = 0.0, gain = 0.0, along2 = 0.0;
    int acrossComponents = 0, single = 0;
    for (int k = 0; k < K; ++k) {
        const Vector3d dq = mv[static_cast<std::size_t>(k)].commandedMm;
        const Vector3d res = mv[static_cast<std::size_t>(k)].displacementMm - r.matrix * dq;
        rss += res.squaredNorm();
        // Orthonormal basis of span{M_i dq_i : dq_i != 0}; the residual outside it.
        Eigen::Matrix<double, 3, Eigen::Dynamic> span(3, 0);
        for (int i = 0; i < 3; ++i)
            if (dq[i] != 0.0) {
                span.conservativeResize(3, span.cols() + 1);
                span.col(span.cols() - 1) = r.matrix.col(i) * dq[i];
            }
        Vector3d across = res;
        int a = 0;
        if (span.cols() > 0) {
            const Eigen::HouseholderQR<Eigen::MatrixXd> qr(span);
            a = static_cast<int>(span.cols());
            const Eigen::MatrixXd basis = qr.householderQ() * Eigen::MatrixXd::Identity(3, a);
            across = res - basis * (basis.transpose() * res);
        }
        across2 += across.squaredNorm();
        gain += G(k, k) * (3 - a);
        acrossComponents += 3 - a;
        if (a == 1) {
            const Vector3d along = r.matrix * dq;
            if (along.norm() > 0) {
                along2 += std::pow(res.dot(along) / along.squaredNorm(), 2);
                ++single;
            }
        }
    }
    r.residualRmsMm = std::sqrt(rss / K);
    r.acrossResidualRmsMm = std::sqrt(across2 / K);
    r.acrossNoiseGain = gain / K;
    r.acrossComponents = std::max(0, acrossComponents - 6);
    r.alongRelativeRms = single > 0 ? std::sqrt(along2 / single) : 0.0;
    finish(r, opt);
    return r;
}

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

    finish(r, opt);
    return r;
}

}  // namespace vrcm
