#pragma once
// The safety supervisor: a state machine between the controller and the robot, independent of
// the workflow and of the search strategy (issue 11). Every motion request is checked before
// it is sent, every reading after a motion is checked against what was commanded, and the first
// failed check halts the run: no motion is sent after it. devices/session/RunSession puts it
// between every workflow and every robot (the CLI, the planner, network runs, the studies).
//
// Before a motion (refused: status "limit", nothing is sent):
//   - finite increments; at most maxRotationStepDeg per rotation axis; a stage step or the
//     commanded excursion since the run's start no larger than the axis's whole travel (when
//     the robot's ranges are known: nothing else can be right, wherever the axis started);
//   - no stage or rotation motion once the needle is inserted (depth > 0);
//   - the no-go region: the skin surface is the plane through the entry perpendicular to the
//     planned path, the patient on the target's side. A stage move whose calibrated prediction
//     (tip + M dq) ends deeper than boundMm plus three standard errors beyond it, and deeper
//     than the tip is now, is refused. The only way in is the insertion, and only along the
//     planned path: the measured tip within boundMm of the entry (two standard errors
//     included), the measured axis within acceptAngleDeg of the path, and the total depth at
//     most the planned depth plus twice boundMm.
// After a motion (the first reading after it; halted with the status named):
//   - tracker-frozen: the samples after the motion are bit-identical to the last one before it
//     while the motion must have moved the sensor. (A noise-free tracker cannot tell a frozen
//     stream from a robot that did not move at all; either way the run halts.)
//   - motion-mismatch: a stage move whose observed sensor displacement differs from the
//     calibrated prediction M dq by more than kSigma standard deviations of the model (the
//     readings' standard errors, the robot's execution error times the displacement, the
//     stage calibration's residual and the relative error of its matrix); a rotation the
//     tracker does not see at all; a tool holder that moved during an insertion. Without a
//     known robot model (execution error) only the "did not move" part is checked.
//   - tracker-jump: two readings with no motion between them further apart than kSigma
//     standard errors, or (tracker noise model known) two consecutive samples of one reading,
//     taken while the robot stands still, further apart than kSampleSigma times their noise.
//   - tracker-invalid: a sample reported OK whose pose is not finite (NaN, infinity).
//   - limit: after a rotation the measured tip is deeper in the no-go region than the bound
//     allows and deeper than before it.
// The state table (safetyTransitions()) is the specification; docs/safety.md shows it and its
// Graphviz rendering, generated from this file. Poses and points are in the tracker frame.
#include <limits>
#include <string>
#include <vector>

#include "control/core/Motion.h"
#include "control/workflow/Workflow.h"

namespace vrcm {

// What the supervisor may know of the devices: models and specifications, never the truth.
struct SafetyModel {
    Plan plan;
    ControllerKnowledge knowledge;   // the calibrations the controller uses
    double boundMm = 2.0;            // the tip's allowed distance from the entry at the skin
    double acceptAngleDeg = 3.0;     // insertion only this close to the path
    double maxRotationStepDeg = 45.0;  // per rotation axis and command
    // Whole travel per axis (range width; infinite when unknown).
    Vector3d stageTravelMm = Vector3d::Constant(std::numeric_limits<double>::infinity());
    double alphaTravelDeg = std::numeric_limits<double>::infinity();
    double betaTravelDeg = std::numeric_limits<double>::infinity();
    // The robot's motion model: sigma of the relative execution error per move (contract:
    // dq_i (1 + e_i), e_i ~ N(0, sigma^2)); negative: unknown.
    double stageExecutionError = -1.0;
    double rotationExecutionError = -1.0;
    // The stage calibration's 3-D RMS fit residual of a position (mm; a per-move fit's residual
    // of a displacement divided by sqrt(2)) and the half-span of its pattern (mm):
    // the matrix's relative error is taken as residual / span. 0: an exact (ideal) matrix;
    // negative: unknown.
    double stageResidualMm = -1.0;
    double stageSpanMm = 40.0;
    // The tracker's noise per sample (3-D RMS, RMS angle); negative: unknown (no sample checks).
    double trackerPositionRmsMm = -1.0;
    double trackerOrientationRmsDeg = -1.0;
    // Lag-1 correlation of consecutive samples' jitter (AR(1)); 0: independent samples.
    double trackerSampleCorrelation = 0.0;
    // A static error of the tracker (field distortion): bounds the error of a measured
    // displacement by twice this (mm); negative: unknown (local metal).
    double trackerStaticErrorMm = 0.0;
    // Its orientation part (deg): a translation may turn the reported orientation by twice this;
    // negative: unknown (local metal), and a stage move's turn is not judged.
    double trackerStaticErrorDeg = 0.0;
};

// The model of a run with nothing known of the devices: the plan, the calibrations and the
// run's own parameters (excursionBoundMm, acceptAngleDeg, maxStepDeg); robot and tracker
// models unknown. The station adds what the devices and the calibration report say.
SafetyModel safetyModelFor(const Plan& plan, const ControllerKnowledge& knowledge, const RunParameters& params);

// A reading as the supervisor judges it: the average and the samples it was made of.
struct SafetyReading {
    TrackerReading reading;
    std::vector<Pose> samples;  // the samples used, in order (robot standing still)
    int nonFinite = 0;          // samples reported OK whose pose was not finite
};

enum class SafetyState {
    Idle,           // no reading yet: no motion is allowed
    Watching,       // a reference reading; no motion out
    CheckingMotion, // decision: is the requested motion safe?
    Moving,         // the motion was sent
    Verifying,      // the motion completed; the next reading must show it
    JudgingFirst,   // decision: the first reading
    JudgingStill,   // decision: a reading with no motion since the reference
    JudgingMotion,  // decision: the reading after a motion
    Halted          // final: every motion is refused
};

enum class SafetyInput {
    // What the session reports.
    Reading, MotionRequest, MotionDone, MotionEnded,
    // Verdicts of the supervisor's decisions.
    Allow, Refuse, Agrees, Frozen, Jump, Mismatch, Invalid, NoGo
};

enum class SafetyAction {
    JudgeFirst, JudgeStill, JudgeMotion, KeepReference, CheckMotion, SendMotion, RefuseMotion,
    ExpectObservation, ForgetMotion, AcceptMotion, HaltFrozen, HaltJump, HaltMismatch,
    HaltInvalid, HaltNoGo, RefuseHalted
};

const char* toString(SafetyState s);
const char* toString(SafetyInput i);
const char* toString(SafetyAction a);
const char* describe(SafetyState s);
const char* describe(SafetyAction a);
bool isDecision(SafetyState s);

struct SafetyTransition {
    SafetyState state;
    SafetyInput input;
    SafetyState next;
    SafetyAction action;
};
// The table in reading order; pairs it does not list are refused (the run halts, bad-input).
const std::vector<SafetyTransition>& safetyTransitions();
std::string safetyStateMachineDot();
std::string safetyStateMachineMarkdown();

// The statistical margins: a check fails beyond kSigma standard deviations of its model
// (3-D: chi-square(3) > 36, about 1e-7 per check), a sample pair beyond kSampleSigma
// (chi-square(3) > 49, about 1e-10 per pair; there are many more pairs than checks).
constexpr double kSafetySigma = 6.0;
constexpr double kSafetySampleSigma = 7.0;

class SafetySupervisor {
public:
    explicit SafetySupervisor(SafetyModel model);

    // The reading the workflow is about to be handed. False: the run must halt (status()).
    bool observe(const SafetyReading& r);
    // Before a motion request (MoveStage, Rotate, Insert) is sent. False: do not send it; the
    // run halts with status().
    bool allow(const WorkflowRequest& q);
    // The motion's outcome.
    void motionEnded(MotionOutcome outcome);

    bool halted() const { return state_ == SafetyState::Halted; }
    RunStatus status() const { return status_; }  // Running until halted
    const std::string& message() const { return message_; }
    SafetyState state() const { return state_; }
    const SafetyModel& model() const { return model_; }
    int checkedMotions() const { return checkedMotions_; }

private:
    void run(SafetyInput input);
    void perform(SafetyAction a);
    void halt(RunStatus s, std::string why);
    SafetyInput judge(bool afterMotion);
    SafetyInput judgeSamples() const;
    SafetyInput judgeMotionKind();
    SafetyInput checkRequest();
    double tipStdErrMm(const TrackerReading& r) const;
    // The standard errors a comparison uses: the larger of the reading's own (a reading that
    // stopped after three samples estimates its scatter from two degrees of freedom, a 6-sigma
    // check on it alone fails a healthy run a few times in a hundred) and those of the tracker's
    // noise model and of the scatter pooled over every reading of the run, for its sample count
    // (and the jitter's correlation).
    double positionStdErrMm(const TrackerReading& r) const;
    double rotationStdErrDeg(const TrackerReading& r) const;
    void poolScatter(const SafetyReading& r);
    Vector3d tipOf(const TrackerReading& r) const;
    double depthBeyondSkinMm(const Vector3d& tip) const;

    SafetyModel model_;
    SafetyState state_ = SafetyState::Idle;
    std::vector<SafetyInput> verdicts_;
    RunStatus status_ = RunStatus::Running;
    std::string message_;
    std::string why_;  // the verdict's detail
    // The current input.
    SafetyReading in_;
    WorkflowRequest request_;
    // The reference reading (the last one judged) and its last sample.
    TrackerReading ref_;
    Pose refLastSample_ = Pose::Identity();
    bool refHasSample_ = false;
    // The motion out or last completed.
    WorkflowRequest motion_;
    // Commanded totals since the run's start.
    Vector3d stageTotalMm_ = Vector3d::Zero();
    double alphaTotalDeg_ = 0.0, betaTotalDeg_ = 0.0, depthTotalMm_ = 0.0;
    int checkedMotions_ = 0;
    // Within-reading scatter pooled over the run: sums of squared deviations and their
    // degrees of freedom (3-D position mm^2, rotation deg^2).
    double pooledPosition2_ = 0.0, pooledRotation2_ = 0.0;
    int pooledDof_ = 0;
};

}  // namespace vrcm
