#include "control/search/FixedStrategy.h"

namespace vrcm {

namespace {
Joint2 unit(int j) { return j == 0 ? Joint2(1.0, 0.0) : Joint2(0.0, 1.0); }
}  // namespace

FixedStrategy::FixedStrategy(const FixedParameters& p) : p_(p), delta_(p.incrementDeg) {}

void FixedStrategy::start(const Joint2& x, const Evaluation& e) {
    delta_ = p_.incrementDeg;
    halvingsLeft_ = p_.halvings;
    x_ = best_ = x;
    target_ = x;
    inTransit_ = false;
    bestF_ = e.objective;
    dir_[0] = dir_[1] = 1;
    failMask_[0] = failMask_[1] = 0;
    acceptsAtSettle_[0] = acceptsAtSettle_[1] = -1;
    accepts_ = 0;
    nextJoint_ = 0;
    trialJoint_ = -1;
    returning_ = false;
}

void FixedStrategy::beginPhase(const Joint2& x, const Evaluation& e, double, bool) {
    // Hybrid's fine phase resumes the same search at half the increment from where the
    // coarse phase ended (the article's fine phase takes a few small Virtual RCM steps).
    const double delta = delta_ * 0.5;
    const int halvings = halvingsLeft_;
    start(x, e);
    delta_ = delta;
    halvingsLeft_ = halvings;
}

StrategyDecision FixedStrategy::decide() {
    // A trial the workflow shortened for safety is not judged; the robot continues to it.
    if (inTransit_) return {false, target_};
    const StrategyDecision d = decideNext();
    target_ = d.targetDeg;
    return d;
}

StrategyDecision FixedStrategy::decideNext() {
    for (;;) {
        const bool s0 = failMask_[0] == 3, s1 = failMask_[1] == 3;
        if (s0 && s1) {
            // A joint that settled before the best point moved along the other joint has
            // not been tested from the present best: reopen it.
            bool reopened = false;
            for (int j = 0; j < 2; ++j) {
                if (acceptsAtSettle_[j] != accepts_) {
                    failMask_[j] = 0;
                    reopened = true;
                }
            }
            if (!reopened) {
                if (halvingsLeft_ > 0) {
                    --halvingsLeft_;
                    delta_ *= 0.5;
                    failMask_[0] = failMask_[1] = 0;
                    continue;
                }
                if ((x_ - best_).norm() > 1e-12) {
                    returning_ = true;
                    return {false, best_};
                }
                return {true, best_};
            }
            continue;
        }
        int j = nextJoint_;
        if (failMask_[j] == 3) j = 1 - j;
        trialJoint_ = j;
        return {false, best_ + dir_[j] * delta_ * unit(j)};
    }
}

void FixedStrategy::failTrial() {
    const int j = trialJoint_;
    trialJoint_ = -1;
    if (j < 0) return;
    failMask_[j] |= dir_[j] > 0 ? 1 : 2;
    dir_[j] = -dir_[j];
    if (failMask_[j] == 3) acceptsAtSettle_[j] = accepts_;
    nextJoint_ = 1 - j;
}

void FixedStrategy::observe(const Joint2& x, const Evaluation& e) {
    inTransit_ = (x - target_).norm() > 1e-9 * (1.0 + target_.norm());
    if (inTransit_) {
        x_ = x;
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
            ++accepts_;
            failMask_[j] = 0;
            if (failMask_[1 - j] != 3) failMask_[1 - j] = 0;
            nextJoint_ = 1 - j;
        }
        return;
    }
    x_ = x;
    if (returning_) {
        // Back at the best point: the fresh reading there replaces the old one (an open-loop
        // return lands close to, not exactly on, the best point).
        returning_ = false;
        best_ = x;
        bestF_ = e.objective;
        return;
    }
    const int j = trialJoint_;
    if (j < 0) return;
    if (e.objective < bestF_) {
        trialJoint_ = -1;
        best_ = x;
        bestF_ = e.objective;
        ++accepts_;
        failMask_[j] = 0;
        if (failMask_[1 - j] != 3) failMask_[1 - j] = 0;
        nextJoint_ = 1 - j;
    } else {
        failTrial();
    }
}

void FixedStrategy::reevaluate(const Evaluation& e) {
    if ((x_ - best_).norm() <= 1e-12) bestF_ = e.objective;
}

void FixedStrategy::refused() {
    inTransit_ = false;
    if (returning_) {
        // Cannot get back to the best point: end where the robot is.
        returning_ = false;
        best_ = x_;
        failMask_[0] = failMask_[1] = 3;
        acceptsAtSettle_[0] = acceptsAtSettle_[1] = accepts_;
        halvingsLeft_ = 0;
        return;
    }
    failTrial();
}

}  // namespace vrcm
