#include "control/AdaptiveStrategy.h"

#include <algorithm>
#include <cmath>

namespace vrcm {

namespace {
Joint2 unit(int j) { return j == 0 ? Joint2(1.0, 0.0) : Joint2(0.0, 1.0); }
}  // namespace

AdaptiveStrategy::AdaptiveStrategy(const AdaptiveParameters& p, double toleranceDeg)
    : p_(p), tolerance_(toleranceDeg) {}

double AdaptiveStrategy::minIncrement() const {
    return std::max({p_.minDeg, tolerance_, noiseDeg_});
}

void AdaptiveStrategy::start(const Joint2& x, const Evaluation& e) {
    x_ = best_ = x;
    bestF_ = e.objective;
    noiseDeg_ = e.angleSigmaDeg;
    delta_[0] = delta_[1] = std::min(p_.initialDeg, p_.maxDeg);
    dir_[0] = dir_[1] = 1;
    acceptsAtFinish_[0] = acceptsAtFinish_[1] = -1;
    reopened_[0] = reopened_[1] = false;
    accepts_ = 0;
    nextJoint_ = 0;
    trialJoint_ = -1;
    returning_ = false;
    stuck_ = false;
}

void AdaptiveStrategy::beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                                  bool) {
    // The fine phase starts from increments a few times the coarse tolerance: the coarse
    // phase has brought the needle within about that of the solution.
    const double coarse = tolerance_;
    tolerance_ = toleranceDeg;
    start(x, e);
    delta_[0] = delta_[1] = std::min(p_.maxDeg, std::max(2.0 * coarse, minIncrement() * 2.0));
}

StrategyDecision AdaptiveStrategy::decide() {
    for (;;) {
        if (stuck_) return {true, best_};
        const bool f0 = finished(0), f1 = finished(1);
        if (f0 && f1) {
            bool reopened = false;
            for (int j = 0; j < 2; ++j) {
                if (!reopened_[j] && acceptsAtFinish_[j] >= 0 && acceptsAtFinish_[j] != accepts_) {
                    reopened_[j] = true;
                    delta_[j] = minIncrement() / p_.shrinkFactor;
                    reopened = true;
                }
            }
            if (reopened) continue;
            if ((x_ - best_).norm() > 1e-12) {
                returning_ = true;
                return {false, best_};
            }
            return {true, best_};
        }
        int j = nextJoint_;
        if (finished(j)) j = 1 - j;
        trialJoint_ = j;
        return {false, best_ + dir_[j] * delta_[j] * unit(j)};
    }
}

void AdaptiveStrategy::failTrial() {
    const int j = trialJoint_;
    trialJoint_ = -1;
    if (j < 0) return;
    const bool was = finished(j);
    dir_[j] = -dir_[j];
    delta_[j] *= p_.shrinkFactor;
    if (!was && finished(j)) acceptsAtFinish_[j] = accepts_;
    nextJoint_ = 1 - j;
}

void AdaptiveStrategy::observe(const Joint2& x, const Evaluation& e) {
    const Joint2 from = best_;
    x_ = x;
    noiseDeg_ = e.angleSigmaDeg;
    if (returning_) {
        returning_ = false;
        best_ = x;
        bestF_ = e.objective;
        return;
    }
    const int j = trialJoint_;
    if (j < 0) return;
    if (e.objective < bestF_) {
        trialJoint_ = -1;
        // Grow from the length actually executed (a safety-shortened move counts as such).
        const double executed = std::abs(x[j] - from[j]);
        delta_[j] = std::min(p_.maxDeg, std::max(executed, 1e-12) * p_.growFactor);
        best_ = x;
        bestF_ = e.objective;
        ++accepts_;
        nextJoint_ = 1 - j;
    } else {
        failTrial();
    }
}

void AdaptiveStrategy::reevaluate(const Evaluation& e) {
    noiseDeg_ = e.angleSigmaDeg;
    if ((x_ - best_).norm() <= 1e-12) bestF_ = e.objective;
}

void AdaptiveStrategy::refused() {
    if (returning_) {
        returning_ = false;
        stuck_ = true;
        best_ = x_;
        return;
    }
    failTrial();
}

}  // namespace vrcm
