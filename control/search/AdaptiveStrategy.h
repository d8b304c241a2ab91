#pragma once
// The article's suggested improvement: "a large initial step, adapted as the solution is
// approached". The same alternating single-joint trials as the fixed strategy (a trial goes to
// best +- increment along one joint; an improving trial becomes the new best, a worsening one
// reverses that joint's direction), but the increment of joint j is
//     delta_j = clamp(m_j * lambda(theta) * theta, delta_min, maxDeg),
// where theta is the misalignment the heuristic shows at the best point (so the step is large
// far from the goal and small near it), lambda(theta) is ViSP's vpAdaptiveGain law
//     lambda(theta) = (gainNear - gainFar) exp(-gainSlope theta / (gainNear - gainFar)) + gainFar,
// and m_j is a multiplier that grows (x growFactor, up to 4) while that joint's moves improve
// and shrinks (x shrinkFactor) when they do not. delta_min = max(minDeg, the reading's noise as
// an angle): smaller moves cannot be judged against the noise. Near the patient the workflow
// shortens a move to the safety bound; the next increment follows from the new theta.
// Ends when theta <= max(tolerance, minDeg, 2 x noise) or when both joints keep failing (twice
// in a row at delta_min, or eight times in a row), after a final command back to the best point.
#include "control/search/SearchStrategy.h"

namespace vrcm {

class AdaptiveStrategy : public SearchStrategy {
public:
    AdaptiveStrategy(const AdaptiveParameters& p, double toleranceDeg);
    StrategyKind kind() const override { return StrategyKind::Adaptive; }
    void start(const Joint2& x, const Evaluation& e) override;
    StrategyDecision decide() override;
    void observe(const Joint2& x, const Evaluation& e) override;
    void reevaluate(const Evaluation& e) override;
    void refused() override;
    void beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                    bool sameHeuristic) override;

    // The increment the next trial of `joint` would use (deg).
    double incrementDeg(int joint) const;
    double gain(double thetaDeg) const;
    double multiplier(int joint) const { return m_[joint]; }

private:
    StrategyDecision decideNext();
    double minIncrement() const;
    void failTrial();
    AdaptiveParameters p_;
    double tolerance_ = 0.0;
    double noiseDeg_ = 0.0;
    Joint2 x_ = Joint2::Zero();
    Joint2 best_ = Joint2::Zero();
    double bestF_ = 0.0;
    double bestAngle_ = 0.0;
    double m_[2] = {1.0, 1.0};
    int dir_[2] = {1, 1};
    int fails_[2] = {0, 0};
    bool first_[2] = {true, true};
    int nextJoint_ = 0;
    int trialJoint_ = -1;
    bool returning_ = false;
    bool inTransit_ = false;
    Joint2 target_ = Joint2::Zero();
    bool stuck_ = false;
};

}  // namespace vrcm
