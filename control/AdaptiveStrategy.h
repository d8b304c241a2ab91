#pragma once
// The article's suggested improvement: the same alternating trials as the fixed strategy,
// but each joint has its own increment that grows (x growFactor, up to maxDeg) after an
// improving move and shrinks (x shrinkFactor, with the direction reversed) after a worsening
// one, in the manner of ViSP's vpAdaptiveGain (large far from the goal, small near it).
// Near the patient the workflow shortens a move to the safety bound; the increment then
// continues from the length actually executed. A joint is finished when its increment falls
// below max(minDeg, phase tolerance, the reading's noise as an angle) (smaller moves cannot be
// judged against the noise); the search ends when both are finished, with a final command
// back to the best point. A finished joint is reopened once if the other joint improves the
// best point afterwards (the joints are coupled).
#include "control/SearchStrategy.h"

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

    double incrementDeg(int joint) const { return delta_[joint]; }

private:
    double minIncrement() const;
    bool finished(int j) const { return delta_[j] < minIncrement(); }
    void failTrial();
    AdaptiveParameters p_;
    double tolerance_ = 0.0;
    double noiseDeg_ = 0.0;
    Joint2 x_ = Joint2::Zero();
    Joint2 best_ = Joint2::Zero();
    double bestF_ = 0.0;
    double delta_[2] = {0.0, 0.0};
    int dir_[2] = {1, 1};
    long acceptsAtFinish_[2] = {-1, -1};
    bool reopened_[2] = {false, false};
    long accepts_ = 0;
    int nextJoint_ = 0;
    int trialJoint_ = -1;
    bool returning_ = false;
    bool stuck_ = false;
};

}  // namespace vrcm
