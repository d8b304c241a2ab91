#pragma once
// The three workflows of ../shared/method.md as steppers (control/Workflow.h), built from
// the same phases:
//   coarse  : alignment where the robot is (away from the patient), no compensation, cross
//             product heuristic (spatially invariant), no excursion limit (maxStepDeg only);
//   approach: Cartesian moves of the measured tip to the entry (dq = M^-1 (entry - tip));
//   fine    : Virtual RCM alignment: every rotation increment (shortened so the estimated tip
//             excursion stays under excursionBoundMm) is followed by a compensating Cartesian
//             move back onto the entry; the heuristic is params.heuristic;
//   final   : a verification reading with finalSamples (and, if it shows a correction is
//             still worth making, more steps with finalSamples), then a last entry check;
//   insert  : insertion along the measured needle axis by (target - tip).u, a depth check
//             from the tracker, at most one correction.
// AlignMoveWorkflow   = coarse (+ final verification), ONE approach move, insert.
// VirtualRcmWorkflow  = approach, fine, final, insert.
// HybridWorkflow      = coarse (to coarseToleranceDeg), approach, fine, final, insert.
// A refused motion ends the run with its reason (a refused rotation is first handed to the
// strategy, which may try another way; three refusals in a row end the run: "limit").
#include <memory>

#include "control/heuristic/Heuristic.h"
#include "control/search/SearchSafety.h"
#include "control/search/SearchStrategy.h"
#include "control/workflow/Workflow.h"

namespace vrcm {

class PlacementWorkflow : public Workflow {
public:
    WorkflowRequest step(const WorkflowOutcome& outcome) override;
    WorkflowProgress progress() const override;
    const SearchStrategy& strategy() const { return *strategy_; }
    const ExcursionEstimator& excursion() const { return excursion_; }

protected:
    PlacementWorkflow(WorkflowKind kind, const Plan& plan, const ControllerKnowledge& knowledge,
                      const RunParameters& params);

private:
    enum class Phase { Coarse, Approach, Fine, Final, Insert, Done };
    enum class Pending {
        None, StartRead, RotateMotion, ReadAfterRotate, CompensateMotion, ReadAfterCompensate,
        PreCompensateMotion, ReadAfterPreCompensate, VerifyRead, ApproachMotion,
        ReadAfterApproach, FinalMoveMotion, ReadAfterFinalMove, InsertMotion, ReadAfterInsert,
        CorrectionMotion
    };

    WorkflowRequest onReading(const TrackerReading& r);
    WorkflowRequest onMotion(MotionOutcome s, const std::string& why);
    WorkflowRequest decideAlign();
    WorkflowRequest alignDone();
    WorkflowRequest decideApproach();
    WorkflowRequest beginFine();
    WorkflowRequest finalEntryCheck();
    WorkflowRequest startInsert();
    WorkflowRequest depthCheck(const TrackerReading& r);
    WorkflowRequest finish(RunStatus s, std::string why = {});
    WorkflowRequest read(int samples, Pending then);
    WorkflowRequest move(const Vector3d& dpTrackerMm, Pending then);
    WorkflowRequest rotate(const Joint2& d);
    WorkflowRequest insert(double dDepthMm, Pending then);

    int phaseSamples() const;
    HeuristicKind phaseHeuristic() const;
    Evaluation evaluate(const TrackerReading& r);
    Vector3d tipOf(const TrackerReading& r) const;
    double tipStdErrMm(const TrackerReading& r) const;
    double entryTolerance(const TrackerReading& r) const;

    WorkflowKind kind_;
    Plan plan_;
    ControllerKnowledge k_;
    RunParameters p_;
    std::unique_ptr<SearchStrategy> strategy_;
    ExcursionEstimator excursion_;
    double fineTolerance_ = 0.0;

    Phase phase_ = Phase::Coarse;
    Pending pending_ = Pending::None;
    int requestedSamples_ = 0;
    bool lastReadingFinal_ = false;
    bool finalMode_ = false;
    TrackerReading last_;
    bool haveReading_ = false;
    TrackerReading afterRotate_;
    Evaluation lastEval_;
    bool haveEval_ = false;
    Joint2 x_ = Joint2::Zero();
    Joint2 pendingRotation_ = Joint2::Zero();
    Vector3d tipBeforeRotation_ = Vector3d::Zero();
    double tipStdErrBeforeRotation_ = 0.0;
    double depthMm_ = 0.0;
    double pendingDepth_ = 0.0;
    StepCounts counts_;
    int refusals_ = 0;
    bool anyRefusal_ = false;
    int verifyCount_ = 0;
    int approachMoves_ = 0;
    int finalMoves_ = 0;
    int corrections_ = 0;
    int preCompensations_ = 0;
    bool converged_ = false;
    bool alignmentEnded_ = false;
    bool done_ = false;
    WorkflowRequest finished_;
};

class AlignMoveWorkflow : public PlacementWorkflow {
public:
    AlignMoveWorkflow(const Plan& plan, const ControllerKnowledge& k, const RunParameters& p)
        : PlacementWorkflow(WorkflowKind::AlignMove, plan, k, p) {}
};

class VirtualRcmWorkflow : public PlacementWorkflow {
public:
    VirtualRcmWorkflow(const Plan& plan, const ControllerKnowledge& k, const RunParameters& p)
        : PlacementWorkflow(WorkflowKind::VirtualRcm, plan, k, p) {}
};

class HybridWorkflow : public PlacementWorkflow {
public:
    HybridWorkflow(const Plan& plan, const ControllerKnowledge& k, const RunParameters& p)
        : PlacementWorkflow(WorkflowKind::Hybrid, plan, k, p) {}
};

}  // namespace vrcm
