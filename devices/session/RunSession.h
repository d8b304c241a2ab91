#pragma once
// RunSession drives a control/ workflow stepper (control/Workflow.h) against a Tracker and a
// Robot: it averages tracker samples into readings (skipping samples that are not OK; status
// tracker-lost after sensing.timeoutS of device-clock time without an OK one), executes
// motions (a refusal is fed back to the workflow, which ends the run with its reason), counts
// motions, measures the controller's compute time, and, when a GroundTruth is given
// (simulation), computes the contract's metrics from it. The controller never sees the truth.
//
// Threading: one thread (the CLI's main thread, the GUI's worker) calls step() / run() /
// result() / finished(). requestStop() and emergencyStop() may be called from any thread at
// any time: they set a flag and call Robot::stop() at once, so a motion under way ends as
// Stopped without waiting for the step; the next (or current) step then finishes the run with
// status "stopped" or "estop". The session never sleeps and owns no thread; real-time pacing,
// if any, is the devices' business (SimClock).
//
// Safety: every motion passes the safety supervisor (control/safety/SafetySupervisor.h) before
// it is sent, and every reading after a motion is checked against it; a failed check halts the
// run with the supervisor's status (limit, tracker-frozen, tracker-jump, motion-mismatch,
// tracker-invalid) and message, calls Robot::stop(), and no motion is sent after it. `safety`
// is the model it judges by (the station builds it from the devices' models and the
// calibration report); absent: safetyModelFor(plan, calibrations, params), devices unknown.
//
// Device state: the caller connects and enables the devices; the session does not change
// their lifecycle (a robot that is not enabled refuses motions: status "not-enabled").
//
// Observers (devices/session/SessionObserver.h, e.g. the session-log recorder) are told every
// sample drawn, reading formed, decision, motion, step, operator action and the result; they
// are added before the first step and must outlive the session.
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "control/calibration/Calibration.h"
#include "control/core/Error.h"
#include "control/safety/SafetySupervisor.h"
#include "control/workflow/RunTypes.h"
#include "control/workflow/Workflow.h"
#include "devices/Clock.h"
#include "devices/GroundTruth.h"
#include "devices/Robot.h"
#include "devices/Tracker.h"
#include "devices/session/SessionObserver.h"

namespace vrcm {

// The controller's knowledge from calibration results.
ControllerKnowledge knowledgeFrom(const ToolCalibration& tool, const StageCalibration& stage);

// Angle (deg) between a needle axis and the plan's direction, and the contract's
// initial target displacement |entry + D u0 - target|, D = |target - entry|.
double angleErrorDeg(const Vector3d& axis, const Plan& plan);
double predictedTargetDisplacementMm(const Vector3d& axis, const Plan& plan);

class RunSession {
public:
    // All references must outlive the session. `truth` and `clock` may be null (real devices).
    // `clock` gives simulated time; without it time is taken from device timestamps.
    // `truthPlan`: the plan's entry and target in the undistorted world, which the
    // ground-truth metrics measure against (absent: the plan itself; they differ for a plan
    // digitised through a distorted tracker, docs/scenario-format.md, plan.frame).
    // Throws a BadInput Failure (message naming the field) for an unusable plan or parameters.
    RunSession(Tracker& tracker, Robot& robot, const Plan& plan, const ToolCalibration& tool,
               const StageCalibration& stage, const RunParameters& params,
               const GroundTruth* truth = nullptr, const Clock* clock = nullptr,
               std::string scenarioName = {}, std::optional<Plan> truthPlan = std::nullopt,
               std::optional<SafetyModel> safety = std::nullopt);
    ~RunSession();
    RunSession(const RunSession&) = delete;
    RunSession& operator=(const RunSession&) = delete;

    // Executes the workflow's next request (one averaged reading, one motion, or the finish)
    // and returns the event describing the state after it. Once finished() is true, returns
    // the final event again.
    StepEvent step();
    bool finished() const;
    // Steps until finished, calling onEvent after each step; returns result().
    RunResult run(const std::function<void(const StepEvent&)>& onEvent = {});
    // The result so far; complete once finished().
    RunResult result() const;
    const RunParameters& parameters() const;
    // The safety supervisor of this run (its state, the model it judges by).
    const SafetySupervisor& safety() const;

    // Any thread: stop now (Robot::stop() is called immediately). Status "stopped".
    void requestStop();
    // Any thread: emergency stop (Robot::stop() immediately). Status "estop".
    void emergencyStop();

    // Before the first step: one more observer (not owned; null is ignored).
    void addObserver(SessionObserver* observer);
    // Any thread: tells the observers what the operator did (Stop and E-STOP are noted by
    // requestStop() and emergencyStop() themselves; pause, resume and the insertion answer
    // come from the caller that handles them).
    void noteOperator(OperatorAction action, const std::string& detail = {});
    // Any thread: an extension event for the observers (SessionObserver::onEvent): `type` and
    // one JSON object of fields, e.g. publish("safety.excursion", R"({"value_mm": 2.1})").
    void publish(const std::string& type, const std::string& fieldsJson);

private:
    struct Impl;
    std::unique_ptr<Impl> d_;
};

}  // namespace vrcm
