#pragma once
// The article's search: alpha and beta moved alternately by a fixed increment delta; a joint
// keeps its direction while the heuristic decreases and reverses it when it increases.
// Every trial goes to best +- delta along one joint (one command from wherever the robot is);
// an improving trial becomes the new best. A joint is settled when both of its directions
// failed from the current best; the search ends when both joints are settled and neither
// has seen the best move since it settled (neither joint improves at this increment), after
// a final command back to the best point. With halvings > 0 the increment is then halved
// and the search resumes, that many times. The number of rotation steps grows in proportion
// to the initial misalignment (about |d alpha| + |d beta| over delta, plus a few trials).
#include "control/search/SearchStrategy.h"

namespace vrcm {

class FixedStrategy : public SearchStrategy {
public:
    explicit FixedStrategy(const FixedParameters& p);
    StrategyKind kind() const override { return StrategyKind::Fixed; }
    void start(const Joint2& x, const Evaluation& e) override;
    StrategyDecision decide() override;
    void observe(const Joint2& x, const Evaluation& e) override;
    void reevaluate(const Evaluation& e) override;
    void refused() override;
    void beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                    bool sameHeuristic) override;

    double incrementDeg() const { return delta_; }

private:
    StrategyDecision decideNext();
    void failTrial();
    FixedParameters p_;
    double delta_ = 1.0;
    int halvingsLeft_ = 0;
    Joint2 x_ = Joint2::Zero();      // where the robot is
    Joint2 best_ = Joint2::Zero();
    double bestF_ = 0.0;
    int dir_[2] = {1, 1};
    int failMask_[2] = {0, 0};       // bit 0: + failed, bit 1: - failed (from the current best)
    long acceptsAtSettle_[2] = {-1, -1};
    long accepts_ = 0;
    int nextJoint_ = 0;
    int trialJoint_ = -1;            // joint of the trial under way, -1 none
    bool returning_ = false;
    bool inTransit_ = false;
    Joint2 target_ = Joint2::Zero();
};

}  // namespace vrcm
