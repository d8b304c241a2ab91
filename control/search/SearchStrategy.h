#pragma once
// A search strategy chooses rotation-stage targets (alpha, beta) from heuristic evaluations.
// It is uncalibrated: it never uses the kinematics, only what it has commanded and what the
// tracker showed. Positions are COMMANDED degrees relative to where the run started (the
// robot has no encoders; a commanded increment executes with the stage's unknown scale and
// execution error, which the strategies must tolerate).
//
// Protocol (driven by a workflow, control/workflow/PlacementWorkflow.h):
//   s.start(x0, e0);
//   loop { d = s.decide(); if (d.done) break;
//          the workflow commands d.targetDeg - x (possibly shortened for safety) and
//          s.observe(xReached, eAtX)   or   s.refused() when the robot refused the motion; }
// reevaluate(e) replaces the evaluation at the current position by a better reading (more
// samples) without a motion; beginPhase() starts a new phase (Hybrid's fine phase) keeping
// what the strategy has learnt where that is still valid.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "control/heuristic/Heuristic.h"
#include "control/workflow/RunTypes.h"

namespace vrcm {

using Joint2 = Eigen::Vector2d;  // (alpha, beta), commanded degrees

struct StrategyDecision {
    bool done = false;
    Joint2 targetDeg = Joint2::Zero();
    // The step is a last correction that this reading cannot place within the tolerance: in a
    // verified phase whose reading is not final-size yet, the workflow first takes the final
    // reading (reevaluate) and asks again, so that the correction is made once.
    bool finalReadingFirst = false;
};

class SearchStrategy {
public:
    virtual ~SearchStrategy() = default;
    virtual void start(const Joint2& x, const Evaluation& e) = 0;
    virtual StrategyDecision decide() = 0;
    virtual void observe(const Joint2& x, const Evaluation& e) = 0;
    virtual void reevaluate(const Evaluation& e) = 0;
    virtual void refused() = 0;
    // New phase at x with evaluation e. toleranceDeg: the phase's convergence tolerance (an
    // angle). sameHeuristic: the evaluations keep their meaning (a learnt model stays valid).
    virtual void beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                            bool sameHeuristic) = 0;
};

// The registered strategy params.strategy (control/search/StrategyRegistry.h) with its
// parameters; toleranceDeg is the first phase's convergence tolerance. Throws a BadInput
// Failure for a strategy that is not registered (validate() refuses it first).
std::unique_ptr<SearchStrategy> makeStrategy(const RunParameters& params, double toleranceDeg);

}  // namespace vrcm
