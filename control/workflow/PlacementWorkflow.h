#pragma once
// The three workflows of ../shared/method.md as ONE stepper (control/workflow/Workflow.h):
// the state machine of control/workflow/WorkflowStateMachine.h walking the workflow's phase
// sequence of control/workflow/WorkflowPhases.h (Align/Move, Virtual RCM and Hybrid differ
// only by that sequence). step() turns the outcome into an input and runs what the table
// says; each action either issues the next request or pushes the verdict of a decision,
// which the table resolves in turn.
//
// A refused rotation is first handed to the search strategy, which may try another way;
// three refusals in a row end the run ("limit"). Any other refused motion ends the run with
// its reason. An input the table refuses ends the run as bad-input with the refusal's text.
#include <memory>
#include <vector>

#include "control/heuristic/Heuristic.h"
#include "control/search/SearchSafety.h"
#include "control/search/SearchStrategy.h"
#include "control/sensing/SampleScatter.h"
#include "control/workflow/Workflow.h"
#include "control/workflow/WorkflowPhases.h"
#include "control/workflow/WorkflowStateMachine.h"

namespace vrcm {

class PlacementWorkflow : public Workflow {
public:
    // Throws Failure (BadInput) when the plan, the knowledge or the parameters are unusable.
    PlacementWorkflow(const Plan& plan, const ControllerKnowledge& knowledge,
                      const RunParameters& params);

    WorkflowRequest step(const WorkflowOutcome& outcome) override;
    WorkflowProgress progress() const override;

    WorkflowState state() const { return state_; }
    const std::vector<WorkflowPhase>& phases() const { return phases_; }
    const SearchStrategy& strategy() const { return *strategy_; }
    const ExcursionEstimator& excursion() const { return excursion_; }

private:
    // What a verification refines: both, the tip only, or the axis only (before a step that
    // moves the tip). Room: not a verification, the tip at the same pose read to what a reading
    // at the entry asks, when the excursion bound leaves no room (decideAlignment). Steer: not
    // one either, the axis at the same pose read to what a reading at the entry asks before the
    // alignment there begins (the approach's readings steer the tip only: beginAlignment).
    enum class Refine { Both, Tip, Axis, Room, Steer };

    // The machine.
    void run(WorkflowInput input);
    void push(WorkflowInput verdict);
    void end(RunStatus status, std::string why = {});
    void perform(WorkflowAction action);

    // The actions of the table (WorkflowAction).
    void requestFirstReading();
    void takeFirstReading();
    void beginAlignment();
    void commandRotation();
    void readAfterRotation();
    void takeRotationReading();
    void takeRotationRefusal();
    void commandCompensation();
    void readAfterCompensation();
    void takeCompensationReading();
    void commandRecentring();
    void readAfterRecentring();
    void takeRecentringReading();
    void verify(Refine what);  // one more verification, of `what`: the Verify verdict
    void requestVerification();
    void takeVerification();
    void advancePhase();
    void checkEntry();
    void commandEntryMove();
    void readAfterEntryMove();
    void takeEntryReading();
    void checkPath();
    void commandInsertion();
    void readAfterInsertion();
    void checkDepth();
    void commandDepthCorrection();
    void finishAfterCorrection();
    void finishAsDecided();
    void finishTrackerLost();
    void finishOnMotion();

    // The alignment decision (the verdict of the aligning state).
    void decideAlignment();

    // Requests. A reading's role sets its standard-error targets (docs/controller.md,
    // "Noise-aware sensing"): Search in free space, Entry at the entry, Final for the readings an
    // alignment or the insertion is decided on, Check for the one after the insertion (the
    // safety supervisor's check that the holder stood still: minSamples). `known` is what earlier
    // readings at the same orientation already tell (null: nothing), `knownPosition` whether they
    // also saw the same position (no motion since): the reading then needs only what is missing.
    // `capMm`: the new reading's own position standard error at most this (the stall test of
    // a carried position, readAfterTranslation). `axisOnly`: no target for the position.
    void read(int samples, ReadPurpose role, const TrackerReading* known = nullptr,
              bool knownPosition = false, double capMm = 1e3, bool axisOnly = false);
    ReadPurpose phaseRole() const;
    // The calibration-floor rule is on (sensing.floorFraction and a known floor).
    bool floorRule() const;
    // The alignment's next step should come from a refined reading (near the end, in a verified
    // phase, the last reading not yet refined).
    bool refinesBeforeStep() const;
    // A reading after a translation (commanded by the last move()): it starts from `before`,
    // carried through the move with SensingParameters::moveErrorFraction where that is known
    // (its position then counts too), else from `before`'s orientation only; mergedAfterMove()
    // is the whole once the reading is in.
    void readAfterTranslation(int samples, ReadPurpose role, const TrackerReading& before);
    TrackerReading mergedAfterMove();
    // A reading after a rotation at the entry with the tip before it carried through
    // (sensing.carryRotations): the tip's two estimates merged as a carried position is
    // (mergedPoint); the orientation is r's.
    // *carried: whether the carried tip counted (false: r's alone, a disagreement).
    TrackerReading withCarriedTip(const TrackerReading& r, bool* carried) const;
    void move(const Vector3d& dpTrackerMm);
    void finish(RunStatus s, std::string why = {});

    const WorkflowPhase& phase() const { return phases_[phaseIndex_]; }
    bool readingIsFinal() const { return requestedFinal_; }
    int phaseSamples() const;
    HeuristicKind phaseHeuristic() const;
    Evaluation evaluate(const TrackerReading& r);
    Vector3d tipOf(const TrackerReading& r) const;
    Vector3d axisOf(const TrackerReading& r) const;
    double tipStdErrMm(const TrackerReading& r) const;
    // How far the measured tip may be from where it is wanted: entryToleranceMm, or `sigmas`
    // of its standard errors where those are larger.
    double entryTolerance(const TrackerReading& r, double sigmas) const;
    // The tip's standard error a reading at the entry asks for in this phase (fineStdErrMm;
    // Hybrid's: times sensing.approachFraction or sensing.finalFraction,
    // WorkflowPhase::tipFraction).
    double entryStdErrMm() const;
    // What may lie between the measured and the true tip near the patient: the reading's,
    // the tool calibration's and the tracker's static error (SearchSafety.h).
    ExcursionMargin excursionMargin(const TrackerReading& r) const;
    // The tip's distance from the entry plus two standard errors: what the insert check and
    // the re-approach compare with the acceptance threshold (excursionBoundMm).
    double entryUpperBoundMm(const TrackerReading& r) const;

    // Set up once.
    Plan plan_;
    ControllerKnowledge k_;
    RunParameters p_;
    std::vector<WorkflowPhase> phases_;
    std::unique_ptr<SearchStrategy> strategy_;
    ExcursionEstimator excursion_;

    // The machine's state and what the current input carries.
    WorkflowState state_ = WorkflowState::Idle;
    std::vector<WorkflowInput> verdicts_;  // pushed by the running action, run next
    bool insertionPending_ = false;        // an insertion was requested, its motion not yet told
    bool issued_ = false;                  // the running action issued the request below
    WorkflowRequest request_;
    TrackerReading reading_;               // input reading
    MotionOutcome motion_ = MotionOutcome::Completed;  // input motion outcome
    std::string motionMessage_;
    RunStatus endStatus_ = RunStatus::Running;  // the End verdict's status and reason
    std::string endMessage_;

    // The phase sequence.
    std::size_t phaseIndex_ = 0;
    bool verifying_ = false;        // the phase's final verification readings have begun
    bool lastFinal_ = false;        // the last reading of this phase was final (refined)
    bool stepFromFinal_ = false;    // the last rotation was commanded from a final reading
    Refine refine_ = Refine::Both;  // what the verification out refines
    bool axisRefined_ = false;      // the axis is refined since the last rotation, the tip not
    int verifications_ = 0;
    int entryMoves_ = 0;
    bool reapproaching_ = false;    // the entry phase re-approaches (a move missed the entry)
    bool steered_ = false;          // this phase's alignment has had its axis read (Steer)
    bool searchStarted_ = false;
    HeuristicKind searchHeuristic_ = HeuristicKind::Cross;  // what the search's values meant

    // Measurements and motions.
    bool requestedFinal_ = false;  // the reading out (or last taken) has the Final role
    TrackerReading last_;
    bool haveReading_ = false;
    TrackerReading afterRotation_;
    Vector3d lastMoveMm_ = Vector3d::Zero();  // the last translation commanded (tracker frame)
    TrackerReading beforeMove_;               // what a reading after a translation starts from
    bool carryPosition_ = false;              // ... its position carried through the move
    bool stallTest_ = false;                  // ... with the move tested for a stall
    bool acrossField_ = false;                // ... across a field's change: nothing carried
    // last_'s position was carried through a move no reading tested for a stall (one that did not
    // happen may hide in it): it is not carried again until a reading on its own has counted.
    bool lastCarried_ = false;
    // The run's readings' pooled scatter: what a reading of few samples is not trusted below.
    SampleScatter scatter_;
    // A reading as it arrives, pooled into scatter_, with its standard errors raised to the
    // pool's floor for its size (control/sensing/SampleScatter.h).
    TrackerReading trusted(TrackerReading r);
    Evaluation lastEval_;
    bool haveEval_ = false;
    Joint2 x_ = Joint2::Zero();
    Joint2 pendingRotation_ = Joint2::Zero();
    Vector3d pendingMove_ = Vector3d::Zero();
    Vector3d tipBeforeRotation_ = Vector3d::Zero();
    double tipStdErrBeforeRotation_ = 0.0;
    Matrix3d rotationBeforeRotation_ = Matrix3d::Identity();
    double rotationStdErrBeforeRotation_ = 0.0;
    // The reading out after a rotation starts from the tip before it (sensing.carryRotations),
    // known to this standard error: the tip's before and the rotation's largest displacement.
    bool carryTip_ = false;
    double carriedTipStdErrMm_ = 0.0;
    // Swept compensation (docs/controller.md): where the tip was put relative to the entry
    // (zero: onto it), where the compensation after a rotation puts it, the increment the
    // search asked for before the bound shortened it, and whether this decision has moved the
    // tip to sweep already.
    Vector3d aimMm_ = Vector3d::Zero();
    Vector3d compensationTargetMm_ = Vector3d::Zero();
    Joint2 desiredRotation_ = Joint2::Zero();
    bool rotationShortened_ = false;
    bool aimedThisDecision_ = false;
    bool sweepsAcross() const;
    double moveErrorBound() const;
    // Near the patient: the longer readings taken once the margin left too little room (0: the
    // phase's own sample size).
    int fineSamplesNow_ = 0;
    double depthMm_ = 0.0;
    double pendingDepth_ = 0.0;
    StepCounts counts_;
    int refusals_ = 0;
    bool anyRefusal_ = false;
    int recentrings_ = 0;
    int corrections_ = 0;
    bool converged_ = false;
    bool alignmentEnded_ = false;
    // Largest measured tip-to-entry distance in the phases that hold the tip at the entry.
    double maxEstimatedExcursionMm_ = 0.0;
    void noteExcursion(const TrackerReading& r);
    WorkflowRequest finished_;
};

}  // namespace vrcm
