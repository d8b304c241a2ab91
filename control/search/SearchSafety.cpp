#include "control/search/SearchSafety.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Eigenvalues>

#include "control/core/Text.h"

namespace vrcm {

namespace {
// Standard errors added to the pooled squared displacements (an upper confidence bound).
constexpr double kSigmas = 2.0;

// m^2 - sigma^2 and its variance for a measured 3-D magnitude m of standard error sigma
// (isotropic: per-axis variance sigma^2 / 3).
double unbiasedSquare(double m, double sigma) { return m * m - sigma * sigma; }
double squareVariance(double m, double sigma) {
    const double s2 = sigma * sigma;
    return 4.0 * m * m * s2 / 3.0 + 2.0 * s2 * s2 / 3.0;
}
}  // namespace

namespace {
// The static change's parts: per rad turned and per mm the sensor moves.
double staticPerRadMm(const ExcursionMargin& m) { return m.toolMm + m.staticMm; }
double staticPerMm(const ExcursionMargin& m) {
    return m.staticLengthMm > 0.0 ? 2.0 * m.staticMm / m.staticLengthMm : 0.0;
}
// A field of unknown length: two poses' errors are independent.
double unknownFieldMm(const ExcursionMargin& m) {
    return m.staticLengthMm > 0.0 ? 0.0 : std::sqrt(2.0) * m.staticMm;
}
}  // namespace

double ExcursionMargin::offsetMm() const {
    return kSigmas * (readingMm + staticPerMm(*this) * boundMm + unknownFieldMm(*this));
}

double ExcursionMargin::floorMm() const {
    return kSigmas * (staticPerMm(*this) * boundMm + unknownFieldMm(*this));
}

double ExcursionMargin::fieldChangeMm(double moveMm) const {
    if (staticLengthMm <= 0.0) return unknownFieldMm(*this);
    return std::min(std::sqrt(2.0) * staticMm, staticPerMm(*this) * moveMm);
}

double ExcursionMargin::perDegMm() const {
    return kSigmas * safety * degToRad(1.0) *
           (staticPerRadMm(*this) + staticPerMm(*this) * leverMm);
}

std::string ExcursionMargin::describe() const {
    return format(
        "%.0f x (reading %.2f + field change %.2f) mm + %.3f mm per degree turned (tool "
        "calibration %.2f mm, tracker static error %.2f mm over %.0f mm, tip %.0f mm from the "
        "sensor)",
        kSigmas, readingMm, staticPerMm(*this) * boundMm + unknownFieldMm(*this), perDegMm(),
        toolMm, staticMm, staticLengthMm, leverMm);
}

ExcursionEstimator::ExcursionEstimator(double boundMm, double maxLeverMm, double safetyFactor)
    : bound_(boundMm), priorLever_(degToRad(maxLeverMm)), safety_(safetyFactor) {}

bool ExcursionEstimator::bothScalesResolved() const {
    const double det = rotA_.determinant(), tr = rotA_.trace();
    return tr > 0.0 && det > 1e-9 * tr * tr;
}

double ExcursionEstimator::priorExecution() const { return std::max(0.0, safety_ - 1.0); }

double ExcursionEstimator::scaleBound(int j, bool upper) const {
    double s2 = 0.0, var = 0.0;
    if (bothScalesResolved()) {
        const Eigen::Matrix2d inv = rotA_.inverse();
        s2 = (inv * rotB_)(j);
        var = (inv * rotVarA_ * inv)(j, j);
    } else if (rotA_(j, j) > 0.0 && rotA_(1 - j, 1 - j) == 0.0) {
        s2 = rotB_(j) / rotA_(j, j);
        var = rotVarA_(j, j) / (rotA_(j, j) * rotA_(j, j));
    } else {
        return -1.0;
    }
    return std::sqrt(
        std::max(0.0, s2 + (upper ? 1.0 : -1.0) * kSigmas * std::sqrt(std::max(0.0, var))));
}

namespace {
// Moves before the rotation stage's execution error counts as measured (two scales are fitted
// from the same moves).
constexpr std::size_t kMinTurns = 6;
// The execution error's variance is taken this many of its standard errors above what the turns
// show; the allowance for a move is kSigmas standard deviations of that: a prediction bound for
// the next move's error (about 95 % of moves within it), not a confidence bound on the
// deviation (which would count the uncertainty twice).
constexpr double kVarianceSigmas = 1.0;
}  // namespace

void ExcursionEstimator::measureExecution() {
    executionBound_ = -1.0;
    const std::size_t n = turns_.size();
    if (n < kMinTurns || !bothScalesResolved()) return;
    const Eigen::Vector2d s2 = rotA_.inverse() * rotB_;  // (s_a^2, s_b^2), central
    if (!(s2.minCoeff() > 0.0)) return;
    std::vector<double> w(n);
    double r2 = 0.0, nu = 0.0, wSum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const Turn& t = turns_[i];
        const double phi0sq = s2(0) * t.a2 + s2(1) * t.b2;
        const double r = t.phiDeg - std::sqrt(phi0sq);
        r2 += r * r;
        nu += t.varDeg2;
        w[i] = (s2(0) * s2(0) * t.a2 * t.a2 + s2(1) * s2(1) * t.b2 * t.b2) / phi0sq;
        wSum += w[i];
    }
    if (!(wSum > 0.0) || !std::isfinite(r2 + nu + wSum)) return;
    // Less scatter than the readings' noise explains tells nothing below the noise's own
    // resolution: counted as that noise.
    const double seen = std::max(nu, double(n) / double(n - 2) * r2);
    // The largest e^2 whose expected sum of squares lies within kVarianceSigmas standard errors
    // (taken at that e^2) above what was seen: inverted, not the estimate plus its own spread
    // (which undercovers when the estimate falls low).
    auto above = [&](double e2) {
        double var = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double total = turns_[i].varDeg2 + e2 * w[i];
            var += 2.0 * total * total;
        }
        return e2 * wSum + nu - kVarianceSigmas * std::sqrt(var) - seen;
    };
    const double prior = priorExecution() / kSigmas;
    if (!(above(prior * prior) > 0.0)) return;  // no tighter than the prior
    double lo = 0.0, hi = prior * prior;        // above(0) <= 0: seen >= nu
    for (int i = 0; i < 50; ++i) {
        const double mid = 0.5 * (lo + hi);
        (above(mid) > 0.0 ? hi : lo) = mid;
    }
    executionBound_ = kSigmas * std::sqrt(hi);
}

double ExcursionEstimator::executionErrorFraction() const {
    return executionBound_ >= 0.0 ? std::min(priorExecution(), executionBound_) : priorExecution();
}

void ExcursionEstimator::alphaDrift(double& D, double& sb) const {
    D = priorLever_ * priorLever_;
    sb = std::numeric_limits<double>::infinity();
    const double saUp = scaleBound(0, true), sbLo = scaleBound(1, false),
                 sbUp = scaleBound(1, true);
    if (sbUp >= 0.0) sb = sbUp;
    if (!obs_[1].empty() && saUp >= 0.0 && sbLo > 0.0)
        D = std::min(D, (saUp / sbLo) * (saUp / sbLo) * squaredLever(1, 0.0, 0.0));
}

double ExcursionEstimator::squaredLever(int j, double betaLo, double betaHi) const {
    const std::vector<Observation>& obs = obs_[j];
    if (obs.empty()) return priorLever_ * priorLever_;
    // Alpha's lever changes with beta: D |sin(s_b dbeta)|, D = (s_a / s_b)^2 k_beta^2.
    double D = priorLever_ * priorLever_;
    double sb = std::numeric_limits<double>::infinity();
    if (j == 0) alphaDrift(D, sb);
    if (j == 1) {
        double num = 0.0, var = 0.0, a2 = 0.0;
        for (const Observation& o : obs) {
            num += o.y;
            var += o.var;
            a2 += o.angleDeg * o.angleDeg;
        }
        return std::max(0.0, (num + kSigmas * std::sqrt(var)) / a2);
    }
    // Alpha: the observations nearest in beta first; the tightest of the nested pools (any of
    // them bounds the lever here: each observation's drift is an upper bound).
    std::vector<std::pair<double, const Observation*>> near;
    near.reserve(obs.size());
    for (const Observation& o : obs) {
        const double d = std::max(std::abs(betaLo - o.betaDeg), std::abs(betaHi - o.betaDeg));
        const double drift =
            d > 0.0 ? (std::isfinite(sb) ? D * std::min(1.0, sb * degToRad(d)) : D) : 0.0;
        near.emplace_back(drift, &o);
    }
    std::sort(near.begin(), near.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    double best = std::numeric_limits<double>::infinity();
    double num = 0.0, var = 0.0, a2 = 0.0;
    for (const auto& [drift, o] : near) {
        const double aa = o->angleDeg * o->angleDeg;
        num += o->y + aa * drift;
        var += o->var;
        a2 += aa;
        best = std::min(best, (num + kSigmas * std::sqrt(var)) / a2);
    }
    return std::max(0.0, best);
}

double ExcursionEstimator::lever(int j, double betaLo, double betaHi) const {
    return std::sqrt(squaredLever(j, betaLo, betaHi));
}

double ExcursionEstimator::leverMmPerDeg(int j, double betaDeg) const {
    const double k = lever(j, betaDeg, betaDeg);
    return leverKnown(j) ? k * scale_ : k;
}

void ExcursionEstimator::add(int j, double moved, double sigma, double angle, double betaDeg) {
    obs_[j].push_back({angle, unbiasedSquare(moved, sigma), squareVariance(moved, sigma), betaDeg});
}

void ExcursionEstimator::observe(const Eigen::Vector2d& d, double betaDeg, const Vector3d& dTipMm,
                                 double sigmaMm, double rotatedDeg, double rotatedSigmaDeg) {
    const double a = std::abs(d(0)), b = std::abs(d(1));
    const double moved = dTipMm.norm();
    if (!std::isfinite(moved) || !std::isfinite(sigmaMm) || !std::isfinite(betaDeg) || a + b <= 0.0)
        return;
    const double betaEnd = betaDeg + d(1), betaMid = betaDeg + 0.5 * d(1);
    if (rotatedDeg >= 0.0 && std::isfinite(rotatedDeg) && std::isfinite(rotatedSigmaDeg)) {
        const Eigen::Vector2d x(a * a, b * b);
        rotA_ += x * x.transpose();
        rotVarA_ += squareVariance(rotatedDeg, rotatedSigmaDeg) * x * x.transpose();
        rotB_ += x * unbiasedSquare(rotatedDeg, rotatedSigmaDeg);
        turns_.push_back({a * a, b * b, rotatedDeg, rotatedSigmaDeg * rotatedSigmaDeg / 3.0});
        measureExecution();
    }
    // Single-joint move: the whole displacement belongs to that joint.
    const double rel = 1e-9 * std::max(a, b);
    for (int j = 0; j < 2; ++j) {
        const double mine = j == 0 ? a : b, other = j == 0 ? b : a;
        if (mine > 0.0 && other <= rel) {
            add(j, moved, sigmaMm, mine, betaDeg);
            return;
        }
    }
    auto levelOf = [&](int j) {
        return lever(j, std::min(betaDeg, betaEnd), std::max(betaDeg, betaEnd)) * scale_;
    };
    // Combined move with one lever unknown: that joint moved the tip by at most
    // |dtip| + k_other |d_other| (triangle inequality), an upper bound.
    for (int j = 0; j < 2; ++j) {
        const int o = 1 - j;
        const double mine = j == 0 ? a : b, other = j == 0 ? b : a;
        if (!leverKnown(j) && leverKnown(o)) {
            add(j, moved + levelOf(o) * other, sigmaMm, mine, betaMid);
            return;
        }
    }
    if (leverKnown(0) && leverKnown(1)) {
        const double ka = levelOf(0), kb = levelOf(1);
        // A move mostly along one joint also measures that joint's lever: its contribution is
        // at most |dtip| + k_other |d_other| (triangle inequality), an upper bound.
        for (int j = 0; j < 2; ++j) {
            const double kj = j == 0 ? ka : kb, ko = j == 0 ? kb : ka;
            const double mine = j == 0 ? a : b, other = j == 0 ? b : a;
            if (ko * other <= 0.25 * kj * mine) {
                add(j, moved + ko * other, sigmaMm, mine, betaMid);
                return;
            }
        }
        const double predicted = ka * a + kb * b;
        const double significant = moved - 2.0 * sigmaMm;
        if (significant > predicted && predicted > 0.0) scale_ *= significant / predicted;
    }
}

double ExcursionEstimator::predictedExcursionMm(const Eigen::Vector2d& d, double betaDeg,
                                                double perDegMm) const {
    const double lo = std::min(betaDeg, betaDeg + d(1)), hi = std::max(betaDeg, betaDeg + d(1));
    double e = 0.0;
    for (int j = 0; j < 2; ++j)
        e += (leverKnown(j) ? scale_ : 1.0) * lever(j, lo, hi) * std::abs(d(j));
    return safety_ * e + perDegMm * d.lpNorm<1>();
}

Eigen::Vector2d ExcursionEstimator::clip(const Eigen::Vector2d& d, double betaDeg, double offsetMm,
                                         double perDegMm) const {
    const double budget = std::max(0.0, bound_ - offsetMm);
    const double full = predictedExcursionMm(d, betaDeg, perDegMm);
    if (full <= budget) return d;
    // The alpha lever is taken over the move's beta interval, which only shrinks with t: the
    // linear shortening is enough.
    const double t = full > 0.0 ? budget / full : 0.0;
    return t * d;
}

// ---- the vector model (swept compensation) -------------------------------------------------

namespace {
// A 3-D standard error of zero (an exact tracker) still weighs a move: its fit's residuals,
// the model's own error, then set the scale.
constexpr double kMinSigmaMm = 1e-6;
}  // namespace

void ExcursionEstimator::observeVector(const Eigen::Vector2d& d, double betaDeg,
                                       const Matrix3d& sensorRotation, const Vector3d& dTipMm,
                                       double sigmaMm) {
    if (!d.allFinite() || !dTipMm.allFinite() || !std::isfinite(betaDeg) ||
        !std::isfinite(sigmaMm) || !sensorRotation.allFinite() || d.lpNorm<1>() <= 0.0)
        return;
    const double s = std::max(kMinSigmaMm, sigmaMm);
    vecObs_.push_back({d, std::min(betaDeg, betaDeg + d(1)), std::max(betaDeg, betaDeg + d(1)),
                       sensorRotation.transpose() * dTipMm, 3.0 / (s * s)});
}

DisplacementPrediction ExcursionEstimator::predictDisplacement(const Eigen::Vector2d& d,
                                                               double betaDeg,
                                                               const Matrix3d& sensorRotation,
                                                               double rotationSigmaDeg) const {
    DisplacementPrediction best;
    if (vecObs_.empty() || !d.allFinite() || d.lpNorm<1>() <= 0.0) return best;
    const double lo = std::min(betaDeg, betaDeg + d(1)), hi = std::max(betaDeg, betaDeg + d(1));
    const double mid = 0.5 * (lo + hi);
    // Alpha's column turns by at most s_b dbeta (rad) times s_a |r| (mm per commanded degree).
    double D = 0.0, sb = 0.0;
    alphaDrift(D, sb);
    const double ka = lever(0, lo, hi) * (leverKnown(0) ? scale_ : 1.0);
    const double alphaTurnMm = std::sqrt(ka * ka + D);  // s_a |r|, per commanded degree
    // Alpha's column at beta' differs from its value at beta by at most alphaTurnMm times the
    // turn s_b |beta' - beta| (first order, `drift1`), and from its first-order (linear in
    // beta) model by half that times the turn squared (`drift2`).
    auto turn = [&](double dBetaDeg) {
        return std::isfinite(sb) ? std::min(2.0, sb * degToRad(std::abs(dBetaDeg))) : 2.0;
    };
    auto drift1 = [&](double dBetaDeg) { return alphaTurnMm * turn(dBetaDeg); };
    auto drift2 = [&](double dBetaDeg) {
        const double t = turn(dBetaDeg);
        return std::isfinite(sb) && t < 2.0 ? 0.5 * alphaTurnMm * t * t : 2.0 * alphaTurnMm;
    };
    // The moves nearest in beta first.
    std::vector<std::pair<double, const VectorObservation*>> near;
    near.reserve(vecObs_.size());
    for (const VectorObservation& o : vecObs_)
        near.emplace_back(std::max(hi - o.betaLo, o.betaHi - lo), &o);
    std::sort(near.begin(), near.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    const double theta = degToRad(safety_ * d.norm());
    const double orient = 2.0 * degToRad(std::max(0.0, rotationSigmaDeg));
    const double kbUp = leverMmPerDeg(1, betaDeg);
    const double execution = executionErrorFraction();
    // Each joint's share of it: the prior is a bound on either joint (both may err by it at
    // once), a measured one a bound on independent errors (root-sum-square).
    const bool measuredExecution = execution < priorExecution();
    auto shares = [&](double x, double y) { return measuredExecution ? std::hypot(x, y) : x + y; };
    double bestUpper = std::numeric_limits<double>::infinity();
    // The design of a move: (da, db), and with alpha's drift fitted (da (beta_mid - mid)).
    auto design = [&](const Eigen::Vector2d& dd, double betaMid, bool withDrift) {
        Eigen::VectorXd x(withDrift ? 3 : 2);
        x(0) = dd(0);
        x(1) = dd(1);
        if (withDrift) x(2) = dd(0) * degToRad(betaMid - mid);
        return x;
    };
    for (bool withDrift : {false, true}) {
        const int k = withDrift ? 3 : 2;
        const Eigen::VectorXd xNew = design(d, mid, withDrift);
        std::size_t n = std::min<std::size_t>(2, near.size());
        for (;;) {
            Eigen::MatrixXd A = Eigen::MatrixXd::Zero(k, k);
            Eigen::MatrixXd B = Eigen::MatrixXd::Zero(k, 3);
            for (std::size_t i = 0; i < n; ++i) {
                const VectorObservation& o = *near[i].second;
                const Eigen::VectorXd x = design(o.dDeg, 0.5 * (o.betaLo + o.betaHi), withDrift);
                A += o.weight * x * x.transpose();
                B += o.weight * x * o.dTipSensorMm.transpose();
            }
            // The prediction needs xNew within what the moves spanned (a direction the moves
            // never took is not predicted): the pseudo-inverse over the resolved directions.
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
            const Eigen::VectorXd lam = eig.eigenvalues();
            const double top = lam.maxCoeff();
            Eigen::MatrixXd Ainv = Eigen::MatrixXd::Zero(k, k);
            int rank = 0;
            double outside = 0.0;
            for (int c = 0; c < k; ++c) {
                const Eigen::VectorXd u = eig.eigenvectors().col(c);
                if (top > 0.0 && lam(c) > 1e-12 * top) {
                    Ainv += u * u.transpose() / lam(c);
                    ++rank;
                } else {
                    outside += std::pow(u.dot(xNew), 2);
                }
            }
            const int dof = 3 * int(n) - 3 * rank;
            if (rank > 0 && dof > 0 && outside <= 1e-12 * xNew.squaredNorm()) {
                const Eigen::MatrixXd J = (Ainv * B).transpose();  // 3 x k
                double chi2 = 0.0, model = 0.0;
                const Eigen::VectorXd h = Ainv * xNew;
                for (std::size_t i = 0; i < n; ++i) {
                    const VectorObservation& o = *near[i].second;
                    const Eigen::VectorXd x =
                        design(o.dDeg, 0.5 * (o.betaLo + o.betaHi), withDrift);
                    const Vector3d pred = J * x;
                    chi2 += o.weight * (o.dTipSensorMm - pred).squaredNorm();
                    // What the move carries that the model does not: alpha's column seen at
                    // another beta (beyond the fitted drift), second-order and arc terms.
                    const double thetaI = degToRad(safety_ * o.dDeg.norm());
                    const double dist = near[i].first;
                    const double bias =
                        (withDrift ? drift2(dist) : drift1(dist)) * std::abs(o.dDeg(0)) +
                        0.625 * thetaI * pred.norm();
                    model += o.weight * std::abs(h.dot(x)) * bias;
                }
                const double c2 = std::max(1.0, chi2 / dof);
                const Vector3d meanS = J * xNew;
                const double se = std::sqrt(3.0 * c2 * std::max(0.0, xNew.dot(h)));
                const double m = meanS.norm();
                // Each joint's share, from the fit or (when the moves did not separate the
                // joints) from the levers' upper bounds: its execution error.
                const double perJoint =
                    std::min(shares((J.col(0) * d(0)).norm(), (J.col(1) * d(1)).norm()),
                             shares(ka * std::abs(d(0)), kbUp * std::abs(d(1))));
                // The move's own drift about its middle (the model takes alpha's column there).
                const double own = (withDrift ? drift2(0.5 * (hi - lo)) : drift1(0.5 * (hi - lo))) *
                                   std::abs(d(0));
                const double err = 2.0 * se + model + own + orient * m + execution * perJoint;
                const double quad = 0.625 * theta * m;
                if (std::isfinite(err + quad) && m + err + quad < bestUpper) {
                    bestUpper = m + err + quad;
                    best.known = true;
                    best.meanMm = sensorRotation * meanS;
                    best.errorMm = err;
                    best.quadraticErrorMm = quad;
                }
            }
            if (n >= near.size()) break;
            n = std::min(near.size(), 2 * n);
        }
    }
    return best;
}

namespace {
// The largest tau in [0, 1] with ok(tau), by bisection from tau = 0 (ok(0) is checked by the
// caller): the returned value always satisfies ok (or is 0).
template <class Ok>
double largestFitting(Ok ok) {
    if (ok(1.0)) return 1.0;
    double a = 0.0, b = 1.0;
    for (int i = 0; i < 30; ++i) {
        const double c = 0.5 * (a + b);
        (ok(c) ? a : b) = c;
    }
    return a;
}
}  // namespace

Eigen::Vector2d ExcursionEstimator::sweptClip(const Eigen::Vector2d& d, double betaDeg,
                                              const Matrix3d& sensorRotation,
                                              double rotationSigmaDeg, const Vector3d& v,
                                              double offsetMm, double perDegMm) const {
    const double room = bound_ - offsetMm;
    if (!(v.norm() <= room) || vecObs_.empty()) return Eigen::Vector2d::Zero();
    auto fits = [&](double tau) {
        if (tau <= 0.0) return true;
        const Eigen::Vector2d step = tau * d;
        const DisplacementPrediction p =
            predictDisplacement(step, betaDeg, sensorRotation, rotationSigmaDeg);
        return p.known && (v + p.meanMm).norm() + p.errorMm + p.quadraticErrorMm +
                                  perDegMm * step.lpNorm<1>() <=
                              room;
    };
    return largestFitting(fits) * d;
}

Vector3d ExcursionEstimator::sweptStart(const Eigen::Vector2d& d, double betaDeg,
                                        const Matrix3d& sensorRotation, double rotationSigmaDeg,
                                        const Vector3d& v, double offsetMm, double perDegMm,
                                        double moveErrorBound, double readingMm,
                                        Eigen::Vector2d* stepDeg) const {
    if (stepDeg) *stepDeg = Eigen::Vector2d::Zero();
    if (vecObs_.empty()) return Vector3d::Zero();
    const double f = std::max(0.0, moveErrorBound);
    // The start: the move there is made from this reading, to within kStartSigmas f of its
    // length (at most |v| + rho).
    const double k = kStartSigmas * f;
    const double startRoom =
        std::max(0.0, (bound_ - offsetMm - std::max(0.0, readingMm) - k * v.norm()) / (1.0 + k));
    // The far end, read from the start.
    const double endRoom = bound_ - offsetMm;
    // Started rho before the entry along the prediction (|mean| = m, error radius g), the sweep
    // ends at most |m - rho| + g from it: rho in [m + g - endRoom, min(m, startRoom)], the
    // middle of the sweep (m + g) / 2 where that is allowed.
    auto start = [&](double m, double g, double& rho) {
        const double lo = std::max(0.0, m + g - endRoom), hi = std::min(m, startRoom);
        rho = std::clamp(0.5 * (m + g), lo, hi);
        return lo <= hi;
    };
    auto predicted = [&](double tau, double& m, double& g) {
        const Eigen::Vector2d step = tau * d;
        const DisplacementPrediction p =
            predictDisplacement(step, betaDeg, sensorRotation, rotationSigmaDeg);
        m = p.meanMm.norm();
        g = p.errorMm + p.quadraticErrorMm + perDegMm * step.lpNorm<1>();
        return p;
    };
    auto fits = [&](double tau) {
        if (tau <= 0.0) return true;
        double m = 0.0, g = 0.0, rho = 0.0;
        const DisplacementPrediction p = predicted(tau, m, g);
        return p.known && m > 0.0 && start(m, g, rho);
    };
    const double tau = largestFitting(fits);
    if (!(tau > 0.0)) return Vector3d::Zero();
    double m = 0.0, g = 0.0, rho = 0.0;
    const DisplacementPrediction p = predicted(tau, m, g);
    start(m, g, rho);
    if (stepDeg) *stepDeg = tau * d;
    return -rho * p.meanMm / m;
}

}  // namespace vrcm
