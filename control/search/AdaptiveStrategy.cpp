#include "control/search/AdaptiveStrategy.h"

#include <algorithm>
#include <cmath>

namespace vrcm {

namespace {
Joint2 unit(int j) { return j == 0 ? Joint2(1.0, 0.0) : Joint2(0.0, 1.0); }
constexpr double kMaxMultiplier = 4.0;
constexpr double kMinMultiplier = 1e-3;
}  // namespace

AdaptiveStrategy::AdaptiveStrategy(const AdaptiveParameters& p, double toleranceDeg)
    : p_(p), tolerance_(toleranceDeg) {}

double AdaptiveStrategy::gain(double theta) const {
    const double span = p_.gainNear - p_.gainFar;
    if (std::abs(span) < 1e-12) return p_.gainNear;
    return span * std::exp(-p_.gainSlope * theta / span) + p_.gainFar;
}

double AdaptiveStrategy::minIncrement() const { return std::max(p_.minDeg, noiseDeg_); }

double AdaptiveStrategy::incrementDeg(int j) const {
    double d = m_[j] * gain(bestAngle_) * bestAngle_;
    if (first_[j]) d = std::min(d, p_.initialDeg);
    return std::clamp(d, minIncrement(), std::max(p_.maxDeg, minIncrement()));
}

void AdaptiveStrategy::start(const Joint2& x, const Evaluation& e) {
    x_ = best_ = x;
    target_ = x;
    inTransit_ = false;
    bestF_ = e.objective;
    bestAngle_ = e.angleDeg;
    noiseDeg_ = e.angleSigmaDeg;
    m_[0] = m_[1] = 1.0;
    dir_[0] = dir_[1] = 1;
    fails_[0] = fails_[1] = 0;
    first_[0] = first_[1] = true;
    nextJoint_ = 0;
    trialJoint_ = -1;
    returning_ = false;
    stuck_ = false;
}

void AdaptiveStrategy::beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                                  bool) {
    tolerance_ = toleranceDeg;
    const int d0 = dir_[0], d1 = dir_[1];
    start(x, e);
    // Directions that improved last are likely still right.
    dir_[0] = d0;
    dir_[1] = d1;
    first_[0] = first_[1] = false;
}

StrategyDecision AdaptiveStrategy::decide() {
    // A trial the workflow shortened for safety is not judged; the robot continues to it.
    if (inTransit_) return {false, target_};
    const StrategyDecision d = decideNext();
    target_ = d.targetDeg;
    return d;
}

StrategyDecision AdaptiveStrategy::decideNext() {
    const double tol = std::max({tolerance_, p_.minDeg, 2.0 * noiseDeg_});
    // Both joints keep failing: at the smallest judgeable increment, or many times in a row
    // (a refused direction at a joint limit, a minimum the increments cannot resolve).
    auto spent = [&](int j) {
        return fails_[j] >= 2 && (incrementDeg(j) <= minIncrement() * (1.0 + 1e-12) || fails_[j] >= 8);
    };
    const bool exhausted = spent(0) && spent(1);
    if (stuck_ || bestAngle_ <= tol || exhausted) {
        if (!stuck_ && (x_ - best_).norm() > 1e-12) {
            returning_ = true;
            return {false, best_};
        }
        return {true, best_};
    }
    const int j = nextJoint_;
    trialJoint_ = j;
    return {false, best_ + dir_[j] * incrementDeg(j) * unit(j)};
}

void AdaptiveStrategy::failTrial() {
    const int j = trialJoint_;
    trialJoint_ = -1;
    if (j < 0) return;
    dir_[j] = -dir_[j];
    m_[j] = std::max(m_[j] * p_.shrinkFactor, kMinMultiplier);
    ++fails_[j];
    first_[j] = false;
    nextJoint_ = 1 - j;
}

void AdaptiveStrategy::observe(const Joint2& x, const Evaluation& e) {
    inTransit_ = (x - target_).norm() > 1e-9 * (1.0 + target_.norm());
    if (inTransit_) {
        x_ = x;
        noiseDeg_ = e.angleSigmaDeg;
        // On the way, a point past the best toward the trial is a shortened trial: taken if
        // it improves, a failure if it is worse and at least half way. A point short of the
        // best (the robot coming from the other side) is not judged.
        const Joint2 span = target_ - best_;
        const double t = span.squaredNorm() > 0.0 ? (x - best_).dot(span) / span.squaredNorm() : 0.0;
        if (!returning_ && trialJoint_ >= 0 && t >= 0.5 && !(e.objective < bestF_)) {
            inTransit_ = false;
            failTrial();
            return;
        }
        if (!returning_ && trialJoint_ >= 0 && t > 0.0 && e.objective < bestF_) {
            inTransit_ = false;
            const int j = trialJoint_;
            trialJoint_ = -1;
            best_ = x;
            bestF_ = e.objective;
            bestAngle_ = e.angleDeg;
            m_[j] = std::min(m_[j] * p_.growFactor, kMaxMultiplier);
            fails_[0] = fails_[1] = 0;
            first_[j] = false;
            nextJoint_ = 1 - j;
        }
        return;
    }
    x_ = x;
    noiseDeg_ = e.angleSigmaDeg;
    if (returning_) {
        returning_ = false;
        best_ = x;
        bestF_ = e.objective;
        bestAngle_ = e.angleDeg;
        return;
    }
    const int j = trialJoint_;
    if (j < 0) return;
    if (e.objective < bestF_) {
        trialJoint_ = -1;
        best_ = x;
        bestF_ = e.objective;
        bestAngle_ = e.angleDeg;
        m_[j] = std::min(m_[j] * p_.growFactor, kMaxMultiplier);
        fails_[0] = fails_[1] = 0;
        first_[j] = false;
        nextJoint_ = 1 - j;
    } else {
        failTrial();
    }
}

void AdaptiveStrategy::reevaluate(const Evaluation& e) {
    noiseDeg_ = e.angleSigmaDeg;
    if ((x_ - best_).norm() <= 1e-12) {
        bestF_ = e.objective;
        bestAngle_ = e.angleDeg;
    }
}

void AdaptiveStrategy::refused() {
    inTransit_ = false;
    if (returning_) {
        returning_ = false;
        stuck_ = true;
        best_ = x_;
        return;
    }
    failTrial();
}

}  // namespace vrcm
