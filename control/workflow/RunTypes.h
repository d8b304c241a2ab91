#pragma once
// Value types shared by the controller (control/), the run session (devices/RunSession), the
// command line and the GUI: the plan, the workflow / strategy / heuristic choices with their
// string names, every tunable parameter with its default and documented range, the per-step
// event a GUI draws from, and the run result with the contract's metrics
// (../shared/contract.md, "vrcm run"). Plain data, copyable, no I/O. Units: mm and degrees.
// Every point and direction is in the TRACKER frame unless its name says otherwise.
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

// ---- choices ------------------------------------------------------------------------------

// Align/Move: align away from the patient, one Cartesian move to the entry, insert.
// Virtual RCM: move to the entry, then align with a compensating Cartesian move after every
// rotation increment, insert. Hybrid: coarse Align/Move alignment, move to the entry, fine
// Virtual RCM alignment, insert.
enum class WorkflowKind { AlignMove, VirtualRcm, Hybrid };
// A search strategy by its registered name (control/search/StrategyRegistry.h: name, label,
// parameters and tolerance rule of each). Built in: "fixed" (the article's fixed-increment
// alternating search), "adaptive" (the same search whose increment adapts to the
// misalignment), "jacobian" (Broyden-updated Jacobian with damped Gauss-Newton steps in a
// trust region: uncalibrated visual servoing).
class StrategyName {
public:
    explicit StrategyName(std::string name) : name_(std::move(name)) {}
    const std::string& str() const { return name_; }
    bool operator==(const StrategyName& o) const { return name_ == o.name_; }
    bool operator!=(const StrategyName& o) const { return name_ != o.name_; }

private:
    std::string name_;
};
// cross: |(base - tip) x (entry - target)| (spatially invariant). distance: tip-to-entry
// distance d, then needle-line-to-target distance d_normal with the tip held at the entry.
enum class HeuristicKind { Cross, Distance };

// Contract names: "align-move", "virtual-rcm", "hybrid"; "fixed", "adaptive", "jacobian"
// (and any other registered strategy); "cross", "distance".
const char* toString(WorkflowKind k);
const char* toString(const StrategyName& s);
const char* toString(HeuristicKind k);
std::optional<WorkflowKind> workflowFromString(const std::string& s);
std::optional<StrategyName> strategyFromString(const std::string& s);  // registered names only
std::optional<HeuristicKind> heuristicFromString(const std::string& s);
// All values, in display order (for combo boxes and help texts); the strategies are the
// registered ones, in registration order.
const std::vector<WorkflowKind>& allWorkflows();
std::vector<StrategyName> allStrategies();
const std::vector<HeuristicKind>& allHeuristics();

// ---- plan and the controller's knowledge --------------------------------------------------

struct Plan {
    Vector3d entryMm = Vector3d::Zero();
    Vector3d targetMm = Vector3d::Zero();
    double depthMm() const { return (targetMm - entryMm).norm(); }
    // Unit path direction entry -> target (the direction the needle must point, base to tip).
    Vector3d direction() const { return (targetMm - entryMm).normalized(); }
};

// What the controller knows besides tracker readings: the tool calibration (tip and base in
// the SENSOR frame, depth 0) and the stage calibration (dp_tracker = stageMatrix * dq, tracker
// mm per commanded mm). Filled from control/Calibration.h's ToolCalibration and
// StageCalibration (calibrated or ideal).
struct ControllerKnowledge {
    Vector3d tipInSensorMm = Vector3d::Zero();
    Vector3d baseInSensorMm{0, 0, -100};
    Matrix3d stageMatrix = Matrix3d::Identity();
};

// ---- parameters (defaults and ranges documented; docs/controller.md explains them) -------

// Noise-aware sensing. A reading averages up to N samples (N depends on the phase), skipping
// samples that are not OK; it ends early, after minSamples, once the standard errors of the
// mean are below the phase's targets (so a noise-free tracker costs minSamples per reading and
// a noisy one spends samples where they buy accuracy: few in free space, enough near the
// patient to know the tip within a fraction of the excursion bound, many in the final check).
struct SensingParameters {
    int samples = 8;              // [1, 2000] search phases (Align/Move, Hybrid coarse)
    int fineSamples = 200;        // [1, 5000] Virtual RCM phases (tip at the entry)
    int finalSamples = 400;       // [1, 10000] final verification readings
    int minSamples = 3;           // [1, 100] lower bound before early stopping
    double fineStdErrDeg = 0.05;  // (0, 10] search and fine readings end at this orientation SE
    double fineStdErrMm = 0.2;    // (0, 10] ... and this position SE
    double targetStdErrDeg = 0.003;  // (0, 10] final readings end at this orientation SE
    double targetStdErrMm = 0.01;    // (0, 10] ... and this position SE
    double timeoutS = 0.5;        // (0, 60] device-clock time without an OK sample -> tracker-lost
    // Temporally correlated jitter (control/sensing/PoseAverage.h): the standard errors, and
    // so the early stop, use the effective sample size of AR(1) jitter with this correlation
    // time. [-1, 60] s; 0: independent samples; negative: the tracker model's
    // jitter_correlation_s where the devices know it (the station resolves it; 0 elsewhere).
    double jitterCorrelationS = -1.0;
    int estimateCorrelation = 0;  // [0, 1] 1: also estimate the correlation from each reading
    // The calibration floor (docs/controller.md, "Noise-aware sensing"): no reading can know the
    // needle better than the calibrations it is seen through (pivot: the tip, spin: the axis)
    // and the tracker's static field, so a reading at the entry stops once it adds no more than
    // floorFraction of that floor, in quadrature: tip standard error <= floorFraction * floorMm
    // and axis standard error <= floorFraction * floorDeg (counting the samples already taken
    // at the same pose). The absolute targets above still hold where they are looser; a floor
    // of 0 (unknown, or an exact calibration) leaves them alone. floorFraction is the time
    // budget: larger is faster and less accurate (`vrcm timebudget` draws the curve).
    double floorFraction = 1.75;  // [0, 10] 0: no floor rule (the absolute targets only)
    // The tip's own fraction (its final readings), where the rule is on: the tip's readings
    // cost most with the trackers whose position jitter dominates (aurora-6dof), and the
    // target displacement, of which the tip is one part beside the axis times the depth, stays
    // within the time budget's accuracy at 2 (docs/controller.md, "The time budget").
    double floorFractionMm = 2.0;  // [-1, 10] negative: floorFraction; 0: the absolute target
    // [-1, 100] mm, [-1, 90] deg; negative: from the run's calibrations (the pivot's tip and the
    // spin's axis standard errors) and the tracker model's static field, where the station
    // knows them (0 elsewhere); 0: none.
    double floorMm = -1.0;
    double floorDeg = -1.0;
    // A stage translation's 1-sigma error relative to its length (3-D): the open-loop execution
    // error and the calibrated stage matrix's own error. A reading after a translation starts
    // from the one before it carried through the commanded move with that uncertainty, so it
    // needs only what the two together still lack (docs/controller.md, "Noise-aware sensing").
    // [-1, 1]; negative: from the run's stage calibration (its moves' estimate of the execution
    // error and of the fitted matrix's error; 0.05 without a stage calibration),
    // where the station resolves it; left negative: no carrying (each reading on its own).
    double moveErrorFraction = -1.0;
    // [0, 1] 1: a reading after a rotation at the entry starts from the tip before it, with the
    // most the excursion estimator lets the rotation move the tip as added uncertainty (a stalled
    // or partial rotation moves it less), so that it needs only what the two together still lack;
    // the axis is always read afresh (docs/controller.md, "Noise-aware sensing").
    int carryRotations = 1;
    // [1, 10] The approach after a coarse alignment in free space (Hybrid) asks its tip for
    // approachFraction times fineStdErrMm: what is left to turn at the entry is then within
    // coarseToleranceDeg, and the final entry check reads the tip that decides the entry and the
    // depth, so the approach's tip only steers its own correction (docs/controller.md,
    // "Noise-aware sensing"). 1: as every reading at the entry.
    double approachFraction = 2.0;
    // [1, 10] After the coarse alignment (Hybrid) the fine alignment at the entry and the final
    // entry check ask their tip for finalFraction times fineStdErrMm, and the final readings'
    // floor rule stops there too: what is left to turn at the entry is within
    // coarseToleranceDeg, so their tip steers little room, and the final entry check moves the
    // tip onto the entry whenever it is off by more than it is known (docs/controller.md,
    // "Noise-aware sensing"). 1: as Virtual RCM's.
    double finalFraction = 1.25;
    // The relative error taken when no stage calibration tells (ideal, a calibration file):
    // above the open-loop steppers' execution errors the contract's robots have (a few per cent).
    static constexpr double kUnknownMoveErrorFraction = 0.05;
};

struct RunParameters {
    WorkflowKind workflow = WorkflowKind::Hybrid;
    StrategyName strategy{"jacobian"};
    HeuristicKind heuristic = HeuristicKind::Cross;
    SensingParameters sensing;
    // The registered strategies' parameters that were set (key "<strategy>.<name>", e.g.
    // "fixed.incrementDeg" -> value); a key not here has its registered default. Read and
    // write them with getParameter / setParameter.
    std::map<std::string, double> strategyParameters;
    // Safety near the patient: bound on the tip's excursion from the entry before the
    // compensating move, estimated online from observed tip displacements.
    double excursionBoundMm = 2.0;        // [0.05, 50]
    // Prior upper bound on the tip's distance from either rotation axis: while a joint's lever
    // is not yet observed, its step is limited to excursionBoundMm / (safety * maxLeverMm) rad.
    double maxLeverMm = 200.0;            // [1, 2000]
    double excursionSafetyFactor = 1.25;  // [1, 10] margin on the estimated lever
    // Swept compensation (docs/controller.md, "Safety near the patient"): the step rule also
    // bounds the tip's path with the displacement predicted as a vector, and, with the cross
    // heuristic, the tip is put half the predicted displacement before the entry so that the
    // rotation sweeps it across. 0: off (the lever bound only, the tip compensated onto the
    // entry).
    int sweptCompensation = 1;  // [0, 1]
    // The static errors in the excursion margin (negative: resolved by the station from the
    // calibration and the tracker model, 0 where nothing is known; docs/controller.md, "Safety
    // near the patient"): the calibrated tool tip's standard error (the pivot fit's; 0 for the
    // true tool), the tracker's static error at the tip (a field's 3-D RMS) and the distance
    // over which that error changes (the field's correlation length; 0: unknown, two poses'
    // errors independent). They shift where the tip rests; a motion suffers their change.
    double toolTipUncertaintyMm = -1.0;   // [-1, 50]
    double trackerStaticErrorMm = -1.0;   // [-1, 50]
    double trackerStaticLengthMm = -1.0;  // [-1, 100000]
    // A stage translation's error relative to its length, bounded (an upper bound on its 1-sigma
    // 3-D error in the worst direction, StageAxisCalibrationResult::moveErrorBound): the margin of
    // the move that puts the tip where a rotation sweeps it across the entry. Negative: from the
    // run's stage calibration, SensingParameters::kUnknownMoveErrorFraction without one.
    double moveErrorBound = -1.0;         // [-1, 1]
    double maxStepDeg = 90.0;             // [0.01, 90] cap on each joint in one rotation command
    // Hybrid: the coarse (free-space) phase ends at this tolerance; the fine phase finishes.
    double coarseToleranceDeg = 1.0;      // [1e-6, 20]
    // The tip counts as at the entry within this distance (approach and final check).
    double entryToleranceMm = 0.05;       // [1e-6, 10]
    int maxEntryMoves = 4;                // [1, 20] Cartesian moves allowed to reach the entry
    double depthToleranceMm = 0.5;        // [0, 20] depth check: correct only above this
    int maxRotationSteps = 400;           // [1, 100000] alignment gives up: not-converged
    // The needle is inserted only if the final reading shows at most this misalignment (deg);
    // otherwise the run ends "not-converged" (or "limit" when the rotation stage refused).
    double acceptAngleDeg = 3.0;          // [0.001, 180]
    bool insert = true;                   // insert to the planned depth after alignment
};

// A parameter as a GUI or `--param key=value` edits it: dotted key (e.g. "sensing.samples",
// "fixed.incrementDeg", "excursionBoundMm"), label, unit, range and default. A key whose
// prefix is a strategy's name belongs to that strategy (its registration declares it).
struct ParameterInfo {
    std::string key;
    std::string label;
    std::string unit;
    double minValue = 0.0;
    double maxValue = 0.0;
    double defaultValue = 0.0;
    bool integer = false;
    std::string help;
};
// Every numeric parameter: sensing, then each registered strategy's, then the workflow's
// (the choices and `insert` are not in this list).
std::vector<ParameterInfo> runParameterInfo();
std::optional<double> getParameter(const RunParameters& p, const std::string& key);
// Sets one parameter; BadInput naming the key when it is unknown or out of its range (p
// unchanged then).
Status setParameter(RunParameters& p, const std::string& key, double value);
// Checks the strategy name, every parameter, each strategy's own checks and the combination
// (e.g. Align/Move refuses the distance heuristic, which needs the tip at the entry).
// Success, or BadInput with one message naming the field.
Status validate(const RunParameters& p);

// ---- run status ------------------------------------------------------------------------

enum class RunStatus {
    Running,       // not finished yet
    Ok,            // aligned, inserted, depth checked
    NotConverged,  // alignment gave up (maxRotationSteps) or ended on a wrong-way minimum
    TrackerLost,   // no OK sample within sensing.timeoutS
    Limit,         // a motion was refused at a stage, joint or insertion limit
    NotEnabled,    // a motion was refused because the robot is not enabled
    Fault,         // a device fault
    Stopped,       // requestStop(): stopped by the user
    Estop,         // emergencyStop()
    BadInput,      // the plan, calibration or parameters are unusable
    CalibrationFailed,  // a calibration run before the workflow refused its data
    // Halts of the safety supervisor (control/safety/SafetySupervisor.h), after a motion:
    TrackerFrozen,   // the pose did not change, to the bit, when the motion must have moved it
    TrackerJump,     // the pose changed while the robot stood still
    MotionMismatch,  // the observed motion disagrees with the commanded one beyond the model
    TrackerInvalid   // a sample reported OK had a non-finite pose
};
// "running", "ok", "not-converged", "tracker-lost", "limit", "not-enabled", "fault",
// "stopped", "estop", "bad-input", "calibration-failed", "tracker-frozen", "tracker-jump",
// "motion-mismatch", "tracker-invalid".
const char* toString(RunStatus s);

// ---- counts, events, results -----------------------------------------------------------

// Motion accounting exactly as the contract defines it: every commanded rotation-stage
// motion (probes and rejected trial moves included, refused ones too), every Cartesian
// motion of the workflow (calibration motions are not part of a run), every insertion the
// robot was asked for (not one the operator declined: MotionResult::started).
struct StepCounts {
    int rotation = 0;
    int translation = 0;
    int insertion = 0;
    int coarseRotation = 0;  // Hybrid: rotations in the coarse phase (the rest are fine)
    int readings = 0;        // averaged tracker readings
    int samples = 0;         // tracker samples drawn (OK or not)
};

// What a tracker reading is for (WorkflowRequest::purpose; docs/controller.md, "Noise-aware
// sensing"): Search in free space (Hybrid's coarse phase, Align/Move's alignment), Entry at the
// entry (Virtual RCM, Hybrid's fine phase), Final the refined readings an alignment or the
// insertion is decided on (verifications, the entry checks), Check the one after the insertion
// (the safety supervisor's check that the holder stood still).
enum class ReadPurpose { Search, Entry, Final, Check };
constexpr int kReadPurposes = 4;
// "coarse", "fine", "final", "post_insertion": the names `vrcm run --json` "time" uses.
const char* toString(ReadPurpose p);

// Where a run's simulated time went (`vrcm run --json` "time", `vrcm timebudget --breakdown`):
// tracker readings by purpose (from the request to the averaged reading: the samples' arrival),
// motions by kind as the robot executes them (robot.step_time_s each in the simulator), and the
// rest (the session's own waiting, nothing in the simulator). Sums to RunResult::simTimeS.
struct TimeBreakdown {
    double readingS[kReadPurposes] = {0.0, 0.0, 0.0, 0.0};
    int readings[kReadPurposes] = {0, 0, 0, 0};
    int samples[kReadPurposes] = {0, 0, 0, 0};  // OK samples averaged
    double rotationS = 0.0, translationS = 0.0, insertionS = 0.0;
    double otherS = 0.0;
    double readingTotalS() const { return readingS[0] + readingS[1] + readingS[2] + readingS[3]; }
    double motionTotalS() const { return rotationS + translationS + insertionS; }
};

// What a GUI shows after each step. Values that are not known yet are NaN (doubles) or
// flagged by the have* booleans.
struct StepEvent {
    int index = 0;                    // 0-based step number within the run
    std::string phase;                // e.g. "approach", "coarse", "fine", "insert", "done"
    std::string action;               // what this step did: "read", "rotate", "translate",
                                      // "insert", "finish"
    StepCounts steps;                 // totals so far
    HeuristicKind heuristic = HeuristicKind::Cross;
    double heuristicValue = 0.0;      // normalised cross (sin of angle) or d_normal in mm; NaN if none
    bool haveMeasurement = false;
    Vector3d measuredTipMm = Vector3d::Zero();       // last reading, tracker frame
    Vector3d measuredDirection = Vector3d::UnitZ();  // last reading, unit base -> tip
    double alphaCommandedDeg = 0.0;   // sum of commanded alpha increments so far
    double betaCommandedDeg = 0.0;    // sum of commanded beta increments so far
    double depthCommandedMm = 0.0;    // sum of commanded insertion increments so far
    double simTimeS = 0.0;            // device clock (simulated time for the simulator)
    double computeTimeMs = 0.0;       // controller compute time so far
    // Present only when the session has a GroundTruth (simulation):
    bool haveTruth = false;
    double trueAngleErrorDeg = 0.0;   // angle(true axis, entry -> target)
    double trueTipToEntryMm = 0.0;    // |true tip - entry|
    Vector3d trueTipMm = Vector3d::Zero();
    Vector3d trueDirection = Vector3d::UnitZ();
    bool finished = false;
    RunStatus status = RunStatus::Running;
    std::string message;              // human-readable detail (refusal reason, ...)
};

// The contract's run result. initial / final metrics exist only with a GroundTruth.
struct RunResult {
    std::string scenario;
    WorkflowKind workflow = WorkflowKind::Hybrid;
    StrategyName strategy{"jacobian"};
    HeuristicKind heuristic = HeuristicKind::Cross;
    RunStatus status = RunStatus::Running;
    bool converged = false;           // the alignment ended by its convergence criterion
    std::string message;
    StepCounts steps;
    // With ground truth (a simulator) the figures below are true; without, they are what the
    // tracker measured through the calibration (first and last readings; the tip carried along
    // the needle by the commanded depth), 0 where nothing was measured.
    bool haveTruth = false;
    double initialAngleErrorDeg = 0.0;
    double initialTargetDisplacementMm = 0.0;  // |entry + D u0 - target|
    double finalAngleErrorDeg = 0.0;           // when alignment ended (insertion keeps the axis)
    double finalEntryErrorMm = 0.0;            // |true tip - entry| when alignment ended
    double finalTargetDisplacementMm = 0.0;    // |true tip - target| after insertion
    double simTimeS = 0.0;
    TimeBreakdown time;  // where simTimeS went
    double computeTimeMs = 0.0;
    // The excursion bound at the skin (`vrcm run --json` "safety", docs/controller.md): over the
    // phases that hold the tip at the entry while rotating (Virtual RCM's and Hybrid's fine
    // alignment), the largest distance of the tip from the entry. haveVirtualRcm: the workflow
    // has such a phase (Align/Move has none: the figures stay 0). The estimated one is the
    // controller's (its readings through its calibration); the true ones come from the
    // GroundTruth, at the end of every motion of those phases (meaningful only with haveTruth):
    // maxExcursionMm from the true entry (the contract's X: it includes the tracker's static
    // error and the tool calibration's at the entry, which no tracker reading can see), and
    // maxExcursionFromRestMm from the point of the skin the tip rested on when the motion began
    // (the true point the tracker and the calibrated tool read as the entry there): what the
    // controller bounds.
    double excursionBoundMm = 0.0;  // RunParameters::excursionBoundMm of the run
    bool haveVirtualRcm = false;
    double maxEstimatedExcursionMm = 0.0;
    double maxExcursionMm = 0.0;
    double maxExcursionFromRestMm = 0.0;
};

}  // namespace vrcm
