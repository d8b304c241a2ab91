#pragma once
// What a run does, as it happens, for whoever wants to keep or check it: the station builder
// (devices/session/Station.h) and the run session (devices/session/RunSession.h) call a
// SessionObserver at each point of a run, so one recorder (devices/session/SessionLog.h) serves
// the planner and `vrcm run` alike, and later observers (a safety supervisor, a Slicer link)
// hook in the same way without copying code into callers.
//
// Order of the calls for one run (the station's, then the session's):
//   onDevices, onPlan, onCalibration, onParameters   prepareRun, before the session exists
//   onStart                                          the session's first step
//   { onSample* onReading | onMotion } onDecision onStep   one session step each
//   onOperator                                       whenever the operator acts (any thread)
//   onEvent                                          extension events (issue 10, 11, ...)
//   onResult                                         once, when the run is over
// A run refused at calibration has onDevices, onPlan, onCalibration, onParameters and onResult
// only.
//
// Threads: every call but onOperator and onEvent comes on the controlling thread (the CLI's,
// the planner's worker). onOperator and onEvent may come from any thread (Stop and E-STOP come
// from the GUI thread while a step runs): an observer that keeps state must lock.
// Frames: every pose is in the tracker frame (sensorToTracker), as the devices report it.
#include <optional>
#include <string>

#include "control/core/Motion.h"
#include "control/workflow/RunTypes.h"
#include "control/workflow/Workflow.h"
#include "devices/DeviceSet.h"
#include "devices/GroundTruth.h"
#include "devices/Tracker.h"

namespace vrcm {

struct CalibrationReport;

// What the devices of a run are and offer (DeviceSet).
struct SessionDevices {
    std::string trackerUrl, robotUrl;
    std::string description;
    bool truth = false;  // the devices offer ground truth (a simulator)
    bool clock = false;  // ... and a device clock
    std::optional<SimulatorInfo> simulator;
};

// The state when the session starts: device time, and the truth when the devices offer it.
struct SessionStart {
    double timeS = 0.0;
    bool haveTruth = false;
    double initialAngleErrorDeg = 0.0;
    double initialTargetDisplacementMm = 0.0;
    Vector3d tipMm = Vector3d::Zero();
    Vector3d direction = Vector3d::UnitZ();
    JointValues joints;
};

// Why the session drew a tracker sample and did not use it.
enum class SampleUse { Used, NotOk, Stale, NonFinite };
// "used", "not-ok", "stale" (acquired before the last motion completed), "non-finite".
const char* toString(SampleUse u);

// One decision of the workflow: the request it returned (numbered from 0) and its progress then.
struct SessionDecision {
    int number = 0;
    double timeS = 0.0;
    WorkflowRequest request;
    WorkflowProgress progress;
    double computeMs = 0.0;  // this decision's controller compute time
};

// One robot command and what became of it.
struct SessionMotion {
    WorkflowRequest command;   // kind MoveStage, Rotate or Insert with its increments
    double sentAtS = 0.0;      // device time when it was sent
    MotionResult result;       // outcome, reason, completedAtS (device time)
};

enum class OperatorAction { Pause, Resume, Stop, EmergencyStop, InsertionConfirmed, InsertionDeclined };
// "pause", "resume", "stop", "estop", "insertion-confirmed", "insertion-declined".
const char* toString(OperatorAction a);
std::optional<OperatorAction> operatorActionFromString(const std::string& s);

class SessionObserver {
public:
    virtual ~SessionObserver() = default;
    virtual void onDevices(const SessionDevices&) {}
    virtual void onPlan(const Plan&) {}
    virtual void onCalibration(const CalibrationReport&) {}
    // The parameters the run uses (`used`: every "from the devices" value resolved from the
    // calibration report and the devices, devices/session/Station.h resolveRunParameters) and
    // those it was asked for (`requested`); after onCalibration, since what is resolved may
    // come from it. A run refused at calibration uses what it was asked for.
    virtual void onParameters(const RunParameters& /*used*/, const RunParameters& /*requested*/) {}
    virtual void onStart(const SessionStart&) {}
    virtual void onSample(const TrackerSample&, SampleUse) {}
    virtual void onReading(const TrackerReading&, double /*timeS*/) {}
    virtual void onMotion(const SessionMotion&) {}
    virtual void onDecision(const SessionDecision&) {}
    // `trueJoints` when the devices offer the truth.
    virtual void onStep(const StepEvent&, const JointValues* /*trueJoints*/) {}
    virtual void onOperator(OperatorAction, const std::string& /*detail*/, double /*timeS*/) {}
    // An event of a type this interface does not name: `fieldsJson` is one JSON object (its
    // fields, without "type"), e.g. the safety supervisor's {"rule": "...", "value_mm": 2.1}.
    virtual void onEvent(const std::string& /*type*/, const std::string& /*fieldsJson*/, double /*timeS*/) {}
    virtual void onResult(const RunResult&) {}
};

}  // namespace vrcm
