#include "control/search/CoordinateSearch.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/search/StrategyRegistry.h"

namespace vrcm {

namespace {
Joint2 unit(int j) { return j == 0 ? Joint2(1.0, 0.0) : Joint2(0.0, 1.0); }
constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
}  // namespace

CoordinateSearch::CoordinateSearch(const StepLaw& law, double toleranceDeg)
    : law_(law), tolerance_(toleranceDeg) {
    forgetSides();
}

void CoordinateSearch::forgetSides() {
    for (auto& j : sideF_) j[0] = j[1] = kUnknown;
}

double CoordinateSearch::incrementDeg(int j) const {
    return law_.incrementDeg(j, bestAngle_, noiseDeg_);
}

void CoordinateSearch::start(const Joint2& x, const Evaluation& e) {
    law_.restart();
    x_ = best_ = x;
    target_ = x;
    inTransit_ = false;
    bestF_ = e.objective;
    bestAngle_ = e.angleDeg;
    noiseDeg_ = e.angleSigmaDeg;
    dir_[0] = dir_[1] = 1;
    failMask_[0] = failMask_[1] = 0;
    fails_[0] = fails_[1] = 0;
    acceptsAtSettle_[0] = acceptsAtSettle_[1] = -1;
    accepts_ = 0;
    nextJoint_ = 0;
    trialJoint_ = -1;
    returning_ = false;
    stuck_ = false;
    tried_[0] = tried_[1] = false;
    forgetSides();
}

void CoordinateSearch::beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg, bool) {
    tolerance_ = toleranceDeg;
    const StepLaw before = law_;
    const int d0 = dir_[0], d1 = dir_[1];
    double sides[2][2];
    for (int j = 0; j < 2; ++j) sides[j][0] = sideF_[j][0], sides[j][1] = sideF_[j][1];
    start(x, e);
    law_.resumeFrom(before);
    if (law_.keepsDirections() || law_.stop() == StepLaw::Stop::OnePass) {
        dir_[0] = d0;
        dir_[1] = d1;
    }
    if (law_.stop() != StepLaw::Stop::OnePass) return;
    // One pass: each joint toward the side its failed trials showed lower (a side that was
    // not tried counts as unknown; one failed side points to the other), the joint whose
    // sides differ most first. The values keep their meaning across the phases: both
    // heuristics fall with the misalignment.
    double spread[2] = {0.0, 0.0};
    for (int j = 0; j < 2; ++j) {
        const double plus = sides[j][0], minus = sides[j][1];
        if (std::isnan(plus) && std::isnan(minus)) continue;
        if (std::isnan(plus) || std::isnan(minus)) {
            dir_[j] = std::isnan(plus) ? 1 : -1;
            continue;
        }
        dir_[j] = plus < minus ? 1 : -1;
        spread[j] = std::isfinite(plus - minus) ? std::abs(plus - minus) : 0.0;
    }
    nextJoint_ = spread[1] > spread[0] ? 1 : 0;
}

StrategyDecision CoordinateSearch::decide() {
    // A trial the workflow shortened for safety is not judged; the robot continues to it.
    if (inTransit_) return {false, target_};
    const StrategyDecision d = decideNext();
    target_ = d.targetDeg;
    return d;
}

StrategyDecision CoordinateSearch::trial(int j) {
    trialJoint_ = j;
    return {false, best_ + dir_[j] * incrementDeg(j) * unit(j)};
}

StrategyDecision CoordinateSearch::endAtBest() {
    if ((x_ - best_).norm() > 1e-12) {
        returning_ = true;
        return {false, best_};
    }
    return {true, best_};
}

bool CoordinateSearch::spent(int j) const {
    // Failing at the smallest judgeable step, or many times in a row (a refused direction at
    // a joint limit, a minimum the steps cannot resolve).
    return fails_[j] >= 2 &&
           (incrementDeg(j) <= law_.floorDeg(noiseDeg_) * (1.0 + 1e-12) || fails_[j] >= 8);
}

StrategyDecision CoordinateSearch::decideNext() {
    if (stuck_) return {true, best_};
    switch (law_.stop()) {
        case StepLaw::Stop::AtTolerance: {
            const double tol = std::max({tolerance_, law_.minimumDeg(), 2.0 * noiseDeg_});
            if (bestAngle_ <= tol || (spent(0) && spent(1))) return endAtBest();
            return trial(nextJoint_);
        }
        case StepLaw::Stop::OnePass: {
            if (tried_[0] && tried_[1]) return endAtBest();
            return trial(tried_[nextJoint_] ? 1 - nextJoint_ : nextJoint_);
        }
        case StepLaw::Stop::NoJointImproves:
            for (;;) {
                if (failMask_[0] == 3 && failMask_[1] == 3) {
                    // A joint that settled before the best point moved along the other joint
                    // has not been tested from the present best: reopen it.
                    bool reopened = false;
                    for (int j = 0; j < 2; ++j) {
                        if (acceptsAtSettle_[j] != accepts_) {
                            failMask_[j] = 0;
                            reopened = true;
                        }
                    }
                    if (reopened) continue;
                    if (law_.refine()) {
                        failMask_[0] = failMask_[1] = 0;
                        continue;
                    }
                    return endAtBest();
                }
                // A settled joint waits until the best point moves.
                return trial(failMask_[nextJoint_] == 3 ? 1 - nextJoint_ : nextJoint_);
            }
    }
    return {true, best_};
}

void CoordinateSearch::acceptTrial(const Joint2& x, const Evaluation& e) {
    const int j = trialJoint_;
    trialJoint_ = -1;
    best_ = x;
    bestF_ = e.objective;
    bestAngle_ = e.angleDeg;
    ++accepts_;
    tried_[j] = true;
    forgetSides();
    failMask_[j] = 0;
    if (failMask_[1 - j] != 3) failMask_[1 - j] = 0;
    fails_[0] = fails_[1] = 0;
    law_.improved(j);
    nextJoint_ = 1 - j;
}

void CoordinateSearch::failTrial(double objective) {
    const int j = trialJoint_;
    trialJoint_ = -1;
    if (j < 0) return;
    tried_[j] = true;
    sideF_[j][dir_[j] > 0 ? 0 : 1] = objective;
    failMask_[j] |= dir_[j] > 0 ? 1 : 2;
    dir_[j] = -dir_[j];
    if (failMask_[j] == 3) acceptsAtSettle_[j] = accepts_;
    ++fails_[j];
    law_.worsened(j);
    nextJoint_ = 1 - j;
}

void CoordinateSearch::observe(const Joint2& x, const Evaluation& e) {
    inTransit_ = (x - target_).norm() > 1e-9 * (1.0 + target_.norm());
    x_ = x;
    noiseDeg_ = e.angleSigmaDeg;
    if (inTransit_) {
        // On the way, a point past the best toward the trial is a shortened trial: taken if
        // it improves, a failure if it is worse and at least half way. A point short of the
        // best (the robot coming from the other side) is not judged.
        const Joint2 span = target_ - best_;
        const double t = span.squaredNorm() > 0.0 ? (x - best_).dot(span) / span.squaredNorm() : 0.0;
        if (!returning_ && trialJoint_ >= 0 && t >= 0.5 && !(e.objective < bestF_)) {
            inTransit_ = false;
            failTrial(e.objective);
            return;
        }
        if (!returning_ && trialJoint_ >= 0 && t > 0.0 && e.objective < bestF_) {
            inTransit_ = false;
            acceptTrial(x, e);
        }
        return;
    }
    if (returning_) {
        // Back at the best point: the fresh reading there replaces the old one (an open-loop
        // return lands close to, not exactly on, the best point).
        returning_ = false;
        best_ = x;
        bestF_ = e.objective;
        bestAngle_ = e.angleDeg;
        return;
    }
    if (trialJoint_ < 0) return;
    if (e.objective < bestF_)
        acceptTrial(x, e);
    else
        failTrial(e.objective);
}

void CoordinateSearch::reevaluate(const Evaluation& e) {
    noiseDeg_ = e.angleSigmaDeg;
    if ((x_ - best_).norm() <= 1e-12) {
        bestF_ = e.objective;
        bestAngle_ = e.angleDeg;
    }
}

void CoordinateSearch::refused() {
    inTransit_ = false;
    if (returning_) {
        // Cannot get back to the best point: end where the robot is.
        returning_ = false;
        stuck_ = true;
        best_ = x_;
        law_.stopRefining();
        return;
    }
    failTrial(std::numeric_limits<double>::infinity());
}

// ---- registrations ------------------------------------------------------------------------

namespace {

const ParameterBinding<FixedParameters>& fixedParameters() {
    static const ParameterBinding<FixedParameters> b =
        ParameterBinding<FixedParameters>("fixed")
            .real(&FixedParameters::incrementDeg, "incrementDeg", "Fixed increment", "deg", 0.01, 20,
                  "the fixed strategy's joint increment")
            .integer(&FixedParameters::halvings, "halvings", "Fixed halvings", "", 0, 30,
                     "halve the increment this many times after convergence");
    return b;
}

const ParameterBinding<AdaptiveParameters>& adaptiveParameters() {
    static const ParameterBinding<AdaptiveParameters> b =
        ParameterBinding<AdaptiveParameters>("adaptive")
            .real(&AdaptiveParameters::initialDeg, "initialDeg", "Adaptive first increment cap",
                  "deg", 0.01, 90, "cap on the very first increment of each joint")
            .real(&AdaptiveParameters::growFactor, "growFactor", "Adaptive growth", "", 1, 10,
                  "increment multiplier after an improving move")
            .real(&AdaptiveParameters::shrinkFactor, "shrinkFactor", "Adaptive shrink", "", 0.05,
                  0.99, "increment multiplier after a worsening move")
            .real(&AdaptiveParameters::maxDeg, "maxDeg", "Adaptive maximum increment", "deg", 0.01,
                  90, "cap on one increment")
            .real(&AdaptiveParameters::minDeg, "minDeg", "Adaptive minimum increment", "deg", 1e-9,
                  10, "smallest increment; the search ends below this misalignment")
            .real(&AdaptiveParameters::gainNear, "gainNear", "Adaptive gain near the goal", "", 0.01,
                  2, "increment per degree of misalignment close to the solution")
            .real(&AdaptiveParameters::gainFar, "gainFar", "Adaptive gain far from the goal", "",
                  0.01, 2, "increment per degree of misalignment far from the solution")
            .real(&AdaptiveParameters::gainSlope, "gainSlope", "Adaptive gain slope", "1/deg", 0, 10,
                  "slope of the gain at zero misalignment (vpAdaptiveGain)");
    return b;
}

}  // namespace

StrategyInfo fixedStrategyInfo() {
    StrategyInfo s;
    s.name = "fixed";
    s.label = "Fixed increment (article)";
    s.help = "Alternate alpha and beta by a fixed increment, as in the article";
    s.parameters = fixedParameters().infos();
    // No tolerance: the constant law ends when no joint improves at the increment.
    s.make = [](const RunParameters& p, double toleranceDeg) -> std::unique_ptr<SearchStrategy> {
        const FixedParameters f = fixedParameters().read(p);
        return std::make_unique<CoordinateSearch>(StepLaw::constant(f.incrementDeg, f.halvings),
                                                  toleranceDeg);
    };
    return s;
}

StrategyInfo adaptiveStrategyInfo() {
    StrategyInfo s;
    s.name = "adaptive";
    s.label = "Adaptive increment";
    s.help = "The increment grows while moves improve and shrinks when they do not";
    s.parameters = adaptiveParameters().infos();
    s.toleranceDeg = [](const RunParameters& p) { return adaptiveParameters().read(p).minDeg; };
    s.check = [](const RunParameters& p) -> Status {
        const AdaptiveParameters a = adaptiveParameters().read(p);
        if (a.gainFar > a.gainNear)
            return Status::badInput(
                "adaptive.gainFar: must not exceed adaptive.gainNear (the gain decreases "
                "with the error)");
        return Status::success();
    };
    s.make = [](const RunParameters& p, double toleranceDeg) -> std::unique_ptr<SearchStrategy> {
        return std::make_unique<CoordinateSearch>(StepLaw::adaptive(adaptiveParameters().read(p)),
                                                  toleranceDeg);
    };
    return s;
}

}  // namespace vrcm
