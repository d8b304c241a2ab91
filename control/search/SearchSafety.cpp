#include "control/search/SearchSafety.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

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

double ExcursionEstimator::scaleBound(int j, bool upper) const {
    const double det = rotA_.determinant();
    const double tr = rotA_.trace();
    double s2 = 0.0, var = 0.0;
    if (tr > 0.0 && det > 1e-9 * tr * tr) {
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

double ExcursionEstimator::squaredLever(int j, double betaLo, double betaHi) const {
    const std::vector<Observation>& obs = obs_[j];
    if (obs.empty()) return priorLever_ * priorLever_;
    // Alpha's lever changes with beta: D |sin(s_b dbeta)|, D = (s_a / s_b)^2 k_beta^2.
    double D = priorLever_ * priorLever_;
    double sb = std::numeric_limits<double>::infinity();
    if (j == 0) {
        const double saUp = scaleBound(0, true), sbLo = scaleBound(1, false),
                     sbUp = scaleBound(1, true);
        if (sbUp >= 0.0) sb = sbUp;
        if (!obs_[1].empty() && saUp >= 0.0 && sbLo > 0.0)
            D = std::min(D, (saUp / sbLo) * (saUp / sbLo) * squaredLever(1, 0.0, 0.0));
    }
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

}  // namespace vrcm
