#include "control/calibration/StageAxisCalibration.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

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

// The execution error's estimate and bound, and a later translation's error (see the header).
// Q the commanded moves (rows), IH = I - H, B the difference matrix, G = IH B B^T IH, across2 and
// gain the across residuals' sum of squares and its noise gain (sums over the moves), single
// the single-axis moves.
void boundExecution(StageAxisCalibrationResult& r, const std::vector<StageMove>& mv,
                    const Eigen::MatrixXd& Q, const Eigen::MatrixXd& IH, const Eigen::MatrixXd& B,
                    const Eigen::MatrixXd& G, double across2, double gain,
                    const std::vector<int>& single) {
    const double z = StageAxisCalibrationResult::kUpperSigmas;
    const Eigen::Index K = Q.rows();
    // The station noise's variance per axis: E across2 = v gain.
    const double v = gain > 0.0 ? across2 / gain : 0.0;
    // Move k's residual along its own column, relative to its length: E a_k^2 = e^2 c_k + n_k,
    // c_k from every move's execution error through IH (move j's error along column i is
    // e_ji dq_ji M_i), n_k the noise's v G_kk.
    double seen = 0.0, C = 0.0, N = 0.0, c2 = 0.0;
    std::vector<double> c, n;
    for (int k : single) {
        const Vector3d along = r.matrix * mv[static_cast<std::size_t>(k)].commandedMm;
        const double L2 = along.squaredNorm();
        const Vector3d u = along / std::sqrt(L2);
        const Vector3d res = mv[static_cast<std::size_t>(k)].displacementMm - along;
        seen += std::pow(res.dot(u), 2) / L2;
        double ck = 0.0;
        for (Eigen::Index j = 0; j < K; ++j) {
            double s = 0.0;
            for (int i = 0; i < 3; ++i) s += std::pow(Q(j, i) * r.matrix.col(i).dot(u), 2);
            ck += IH(k, j) * IH(k, j) * s;
        }
        c.push_back(ck / L2);
        n.push_back(v * G(k, k) / L2);
        C += c.back();
        N += n.back();
        c2 += c.back() * c.back();
    }
    if (!(C > 0.0)) return;  // every column fitted by one move: nothing left to measure e by
    r.executionError = std::sqrt(std::max(0.0, (seen - N) / C));
    // A later move dq: its own error diag(|M_i|^2) e^2; the fitted matrix's, (M^ - M) dq =
    // (E^T + (B eps)^T) w with w = P dq, P = Q (Q^T Q)^-1: e^2 sum_j w_j^2 sum_i dq_ji^2 |M_i|^2
    // and 3 v |B^T w|^2. Relative to |M dq|^2, at its worst over the directions dq.
    const Eigen::MatrixXd P = Q * (Q.transpose() * Q).inverse();
    Matrix3d own = Matrix3d::Zero(), fit = Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) own(i, i) = r.matrix.col(i).squaredNorm();
    for (Eigen::Index j = 0; j < K; ++j) {
        double s = 0.0;
        for (int i = 0; i < 3; ++i) s += Q(j, i) * Q(j, i) * r.matrix.col(i).squaredNorm();
        fit += s * P.row(j).transpose() * P.row(j);
    }
    const Eigen::MatrixXd BP = B.transpose() * P;
    const Matrix3d noise = 3.0 * BP.transpose() * BP;
    const Matrix3d W = r.matrix.transpose() * r.matrix;
    auto worst = [&](double e, double var) {
        const Eigen::GeneralizedSelfAdjointEigenSolver<Matrix3d> ges(
            e * e * (own + fit) + var * noise, W, Eigen::EigenvaluesOnly);
        return ges.info() == Eigen::Success ? std::sqrt(std::max(0.0, ges.eigenvalues().maxCoeff()))
                                            : -1.0;
    };
    r.moveErrorFraction = worst(r.executionError, v);
    // The sum's spread (independent chi-squares of one degree each); the bound needs the sum's
    // expectation to outgrow it (enough residuals).
    if (!(C > z * std::sqrt(2.0 * c2))) return;
    auto low = [&](double e2) {
        double s = 0.0;
        for (std::size_t m = 0; m < c.size(); ++m) s += std::pow(e2 * c[m] + n[m], 2);
        return e2 * C + N - z * std::sqrt(2.0 * s);
    };
    // low() is concave with a positive final slope, so increasing: one crossing.
    seen = std::max(seen, N);
    double lo = 0.0, hi = std::max(seen / C, 1e-12);
    while (low(hi) <= seen) hi *= 2.0;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (low(mid) <= seen ? lo : hi) = mid;
    }
    r.executionErrorUpper = std::sqrt(lo);
    // The noise's variance bounded over the across components (chi-square, that many degrees).
    const double shrink =
        r.acrossComponents > 0 ? 1.0 - z * std::sqrt(2.0 / r.acrossComponents) : 0.0;
    if (!(shrink > 0.0)) return;
    r.moveErrorBound = worst(r.executionErrorUpper, v / shrink);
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
    int acrossComponents = 0;
    std::vector<int> single;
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
                single.push_back(k);
            }
        }
    }
    r.residualRmsMm = std::sqrt(rss / K);
    r.acrossResidualRmsMm = std::sqrt(across2 / K);
    r.acrossNoiseGain = gain / K;
    r.acrossComponents = std::max(0, acrossComponents - 6);
    r.alongRelativeRms =
        single.empty() ? 0.0 : std::sqrt(along2 / static_cast<double>(single.size()));
    finish(r, opt);
    if (r.ok()) boundExecution(r, mv, Q, IH, B, G, across2, gain, single);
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
