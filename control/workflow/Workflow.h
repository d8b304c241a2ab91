#pragma once
// A workflow is an I/O-free stepper (../shared/architecture.md): each call to step() takes the
// outcome of the previous request and returns the next request: read the tracker, move the
// stage, rotate, insert, or finished. It never sleeps, owns no thread, draws nothing and knows
// no device; devices/RunSession executes its requests against a Tracker and a Robot.
//
//   Workflow& w = ...;                       // makeWorkflow(...)
//   WorkflowRequest r = w.step(WorkflowOutcome::start());
//   while (r.kind != RequestKind::Finished) r = w.step(execute(r));
//
// Readings are sensorToTracker poses (averaged over samples by the session) plus the
// standard errors of that average; the workflow derives tip, base and needle direction in
// the tracker frame from them and its ControllerKnowledge.
#include <memory>
#include <string>

#include "control/core/Motion.h"
#include "control/workflow/RunTypes.h"

namespace vrcm {

enum class RequestKind { ReadTracker, MoveStage, Rotate, Insert, Finished };
const char* toString(RequestKind k);

struct WorkflowRequest {
    RequestKind kind = RequestKind::Finished;
    // ReadTracker: average up to `samples` OK samples; the session may stop after
    // `minSamples` once both standard errors are below the targets.
    int samples = 1;
    int minSamples = 1;
    double targetStdErrDeg = 0.0;
    double targetStdErrMm = 0.0;
    double timeoutS = 0.5;
    ReadPurpose purpose = ReadPurpose::Search;  // ReadTracker: what it is for (time accounting)
    Vector3d dqMm = Vector3d::Zero();    // MoveStage: commanded stage increment
    double dAlphaDeg = 0.0;              // Rotate: commanded increments
    double dBetaDeg = 0.0;
    double dDepthMm = 0.0;               // Insert: commanded depth increment
    RunStatus status = RunStatus::Running;  // Finished: Ok or the reason it stopped
    bool converged = false;                 // Finished: alignment ended by its criterion
    std::string message;                    // Finished: detail for a non-ok status
};

// An averaged tracker reading. ok == false means no OK sample arrived within the timeout.
struct TrackerReading {
    bool ok = false;
    Pose sensorToTracker = Pose::Identity();
    int samplesUsed = 0;
    double positionStdErrMm = 0.0;   // 3-D standard error of the mean translation
    double rotationStdErrDeg = 0.0;  // RMS-angle standard error of the mean rotation
};

struct WorkflowOutcome {
    enum class Kind { Start, Reading, Motion };
    Kind kind = Kind::Start;
    TrackerReading reading;                         // Kind::Reading
    MotionOutcome motion = MotionOutcome::Completed;  // Kind::Motion
    std::string motionMessage;                      // refusal reason
    bool motionStarted = true;                      // MotionResult::started
    static WorkflowOutcome start() { return {}; }
    static WorkflowOutcome of(const TrackerReading& r) {
        WorkflowOutcome o;
        o.kind = Kind::Reading;
        o.reading = r;
        return o;
    }
    static WorkflowOutcome of(MotionOutcome m, std::string why = {}, bool started = true) {
        WorkflowOutcome o;
        o.kind = Kind::Motion;
        o.motion = m;
        o.motionMessage = std::move(why);
        o.motionStarted = started;
        return o;
    }
};

// What the workflow knows after its last decision (the session adds truth and time).
struct WorkflowProgress {
    std::string phase;
    HeuristicKind heuristic = HeuristicKind::Cross;  // the heuristic of the current phase
    StepCounts steps;                 // rotation / translation / insertion commands issued
    double heuristicValue = 0.0;      // NaN before the first reading
    bool haveMeasurement = false;
    Vector3d measuredTipMm = Vector3d::Zero();
    Vector3d measuredDirection = Vector3d::UnitZ();
    double measuredTipStdErrMm = 0.0;  // the measured tip's 3-D standard error
    double alphaCommandedDeg = 0.0;
    double betaCommandedDeg = 0.0;
    double depthCommandedMm = 0.0;
    bool alignmentEnded = false;      // true once alignment is over (entry error is final)
    // The current phase holds the tip at the entry while rotating (an alignment at the entry),
    // and the largest tip-to-entry distance the controller measured in such phases so far.
    bool holdingEntry = false;
    double maxEstimatedExcursionMm = 0.0;
};

class Workflow {
public:
    virtual ~Workflow() = default;
    // Feeds the outcome of the previous request (start() the first time) and returns the
    // next request. After a Finished request, further calls return it again. An outcome
    // that does not fit the request that is out (a reading while a motion is out, a second
    // start) is refused, never acted upon: Finished with status bad-input and a message
    // naming the outcome and the workflow's state (control/workflow/WorkflowStateMachine.h).
    virtual WorkflowRequest step(const WorkflowOutcome& outcome) = 0;
    virtual WorkflowProgress progress() const = 0;
};

// Builds the workflow params.workflow with strategy params.strategy on params.heuristic.
// Throws Failure (BadInput) with validate()'s message when the parameters are unusable.
std::unique_ptr<Workflow> makeWorkflow(const Plan& plan, const ControllerKnowledge& knowledge,
                                       const RunParameters& params);

}  // namespace vrcm
