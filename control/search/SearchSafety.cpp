#include "control/search/SearchSafety.h"

#include <algorithm>
#include <cmath>

namespace vrcm {

namespace {
// Standard errors added to the observed displacements (an upper confidence bound).
constexpr double kSigmas = 1.0;
}  // namespace

ExcursionEstimator::ExcursionEstimator(double boundMm, double maxLeverMm, double safetyFactor)
    : bound_(boundMm), priorLever_(degToRad(maxLeverMm)), safety_(safetyFactor) {}

void ExcursionEstimator::observe(const Eigen::Vector2d& d, const Vector3d& dTipMm, double sigmaMm) {
    const double a = std::abs(d(0)), b = std::abs(d(1));
    const double moved = dTipMm.norm();
    if (!std::isfinite(moved) || !std::isfinite(sigmaMm) || a + b <= 0.0) return;
    auto update = [&](int j, double tip, double angle) {
        sumTip_[j] += tip;
        sumVar_[j] += sigmaMm * sigmaMm;
        sumAngle_[j] += angle;
        k_[j] = (sumTip_[j] + kSigmas * std::sqrt(sumVar_[j])) / sumAngle_[j];
        known_[j] = true;
    };
    // Single-joint move: the whole displacement belongs to that joint.
    const double rel = 1e-9 * std::max(a, b);
    for (int j = 0; j < 2; ++j) {
        const double mine = j == 0 ? a : b, other = j == 0 ? b : a;
        if (mine > 0.0 && other <= rel) {
            update(j, moved, mine);
            return;
        }
    }
    // Combined move with one lever unknown: that joint moved the tip by at most
    // |dtip| + k_other |d_other| (triangle inequality), an upper bound.
    for (int j = 0; j < 2; ++j) {
        const int o = 1 - j;
        const double mine = j == 0 ? a : b, other = j == 0 ? b : a;
        if (!known_[j] && known_[o]) {
            update(j, moved + k_[o] * scale_ * other, mine);
            return;
        }
    }
    if (known_[0] && known_[1]) {
        // A move mostly along one joint also measures that joint's lever: its contribution is
        // at most |dtip| + k_other |d_other| (triangle inequality), an upper bound.
        for (int j = 0; j < 2; ++j) {
            const int o = 1 - j;
            const double mine = j == 0 ? a : b, other = j == 0 ? b : a;
            if (k_[o] * other <= 0.25 * k_[j] * mine) {
                update(j, moved + k_[o] * scale_ * other, mine);
                return;
            }
        }
        const double predicted = (k_[0] * a + k_[1] * b) * scale_;
        const double significant = moved - 2.0 * sigmaMm;
        if (significant > predicted && predicted > 0.0) scale_ *= significant / predicted;
    }
}

double ExcursionEstimator::predictedExcursionMm(const Eigen::Vector2d& d) const {
    double e = 0.0;
    for (int j = 0; j < 2; ++j) e += (known_[j] ? k_[j] * scale_ : priorLever_) * std::abs(d(j));
    return safety_ * e;
}

Eigen::Vector2d ExcursionEstimator::clip(const Eigen::Vector2d& d, double offsetMm) const {
    double t = 1.0;
    const double budget = std::max(0.0, bound_ - offsetMm);
    const double full = predictedExcursionMm(d);
    if (full > budget) t = std::min(t, full > 0.0 ? budget / full : 0.0);
    return t * d;
}

}  // namespace vrcm
