#pragma once
// The article's search, with a pluggable step law (control/search/StepLaw.h): alpha and beta
// are moved alternately; every trial goes to best +- delta_j along one joint (one command
// from wherever the robot is); an improving trial becomes the new best and keeps that
// joint's direction, a worsening one reverses it. The step law says how long delta_j is and
// when the search is over; the strategies "fixed" (a constant law) and "adaptive" (an
// adaptive one) are this one class.
//
// Near the patient the workflow may shorten a move for safety: a trial the robot did not
// reach is not judged where a point short of the best lies (the robot coming from the other
// side is in transit); a point past the best toward the trial is a shortened trial, taken if
// it improves and counted as failed if it is worse and at least half way. When the law says
// the search is over the robot is sent back to the best point (one command) and the fresh
// reading there replaces the old one; a refused return ends the search where the robot is.
// A refused trial counts as a worsening one.
//
// A resumed phase whose law says onePass (the constant law in Hybrid's fine phase) takes one
// trial per joint: toward the side whose failed trial from the present best showed the lower
// value (both sides failed when the previous phase ended; the optimum lies toward the lower
// one), the joint whose two sides differ most first; then it returns to the best point if
// the robot is not there. A joint with no such record keeps its last direction.
//
// With a fixed increment the number of rotation steps grows in proportion to the initial
// misalignment (about |d alpha| + |d beta| over delta, plus a few trials).
#include "control/search/SearchStrategy.h"
#include "control/search/StepLaw.h"

namespace vrcm {

// The registrations of the strategies "fixed" (constant law) and "adaptive" (adaptive law)
// (control/search/StrategyRegistry.h).
struct StrategyInfo;
StrategyInfo fixedStrategyInfo();
StrategyInfo adaptiveStrategyInfo();

class CoordinateSearch : public SearchStrategy {
public:
    // toleranceDeg: the first phase's convergence tolerance (used by the atTolerance rule).
    explicit CoordinateSearch(const StepLaw& law, double toleranceDeg = 0.0);
    void start(const Joint2& x, const Evaluation& e) override;
    StrategyDecision decide() override;
    void observe(const Joint2& x, const Evaluation& e) override;
    void reevaluate(const Evaluation& e) override;
    void refused() override;
    void beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                    bool sameHeuristic) override;

    const StepLaw& law() const { return law_; }
    // The length the next trial of `joint` would have (deg).
    double incrementDeg(int joint) const;

private:
    StrategyDecision decideNext();
    StrategyDecision trial(int joint);
    StrategyDecision endAtBest();
    bool spent(int joint) const;
    void acceptTrial(const Joint2& x, const Evaluation& e);
    // A worsening (or refused: +infinity) trial with the objective it showed.
    void failTrial(double objective);
    void forgetSides();

    StepLaw law_;
    double tolerance_ = 0.0;
    Joint2 x_ = Joint2::Zero();      // where the robot is
    Joint2 best_ = Joint2::Zero();
    double bestF_ = 0.0;
    double bestAngle_ = 0.0;         // the misalignment shown at the best point (deg)
    double noiseDeg_ = 0.0;          // the last reading's noise as an angle
    int dir_[2] = {1, 1};
    int failMask_[2] = {0, 0};       // bit 0: + failed, bit 1: - failed (from the current best)
    int fails_[2] = {0, 0};          // failures in a row since the best last moved
    long acceptsAtSettle_[2] = {-1, -1};
    // The objective a failed trial of joint j showed from the present best, [j][0] in +,
    // [j][1] in - (NaN: not tried since the best last moved).
    double sideF_[2][2];
    bool tried_[2] = {false, false};  // onePass: the joint's trial of this phase was made
    long accepts_ = 0;
    int nextJoint_ = 0;
    int trialJoint_ = -1;            // joint of the trial under way, -1 none
    bool returning_ = false;
    bool inTransit_ = false;
    bool stuck_ = false;             // the return to the best point was refused
    Joint2 target_ = Joint2::Zero();
};

}  // namespace vrcm
