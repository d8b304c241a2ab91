#pragma once
// The scripted mode's state machine (vrcm-planner --autorun), in the manner of IGSTK: every
// state, every input and the action of each (state, input) pair in one table. Inputs are all
// the machine knows of the world; an input the table does not list for the present state is
// answered "ignored" and changes nothing. Plain C++; ScriptedMode.h executes the actions.
//
//   state             input                 next              action
//   Idle              Start                 Connecting        Connect
//   Idle              Refused               Done              Fail (2: bad options)
//   Connecting        DevicesConnected      Preparing         PrepareCalibrations
//   Connecting        DevicesFailed         Done              Fail (2)
//   Connecting        JobFailed             Done              Fail (1)
//   Preparing         CalibrationsToRun     CalibratingPivot  Calibrate (pivot)
//   Preparing         CalibrationsReady     Running           StartRun
//   Preparing         Refused               Done              Fail (2: unusable --calibration)
//   CalibratingPivot  CalibrationSucceeded  CalibratingSpin   AcceptAndCalibrate (pivot; spin)
//   CalibratingSpin   CalibrationSucceeded  CalibratingStage  AcceptAndCalibrate (spin; stage)
//   CalibratingStage  CalibrationSucceeded  Running           AcceptAndRun (stage)
//   Calibrating*      CalibrationRefused    Done              Fail (1)
//   Calibrating*      Refused               Done              Fail (1: could not start)
//   Calibrating*      JobFailed             Done              Fail (1)
//   Running           RunFinished           Done              Finish (0 ok, 2 bad input, else 1)
//   Running           Refused               Done              Fail (2: the run was refused)
//   Done              (any)                 Done              (ignored)
#include <optional>
#include <vector>

namespace vrcm {

class ScriptedRun {
public:
    enum class State { Idle, Connecting, Preparing, CalibratingPivot, CalibratingSpin, CalibratingStage, Running, Done };
    enum class Input {
        Start,                 // the options are valid
        Refused,               // something asked for was refused (options, calibration file, run)
        DevicesConnected,
        DevicesFailed,
        CalibrationsToRun,     // --calibration simulate on the simulator
        CalibrationsReady,     // ideal or a calibration file: nothing to calibrate
        CalibrationSucceeded,  // the calibration under way may be accepted
        CalibrationRefused,    // the calibration under way refused its data
        JobFailed,             // the worker failed (an exception)
        RunFinished,
    };
    enum class Action { Connect, PrepareCalibrations, Calibrate, AcceptAndCalibrate, AcceptAndRun, StartRun, Finish, Fail };

    struct Transition {
        State from;
        Input input;
        State to;
        Action action;
        int exitCode;  // of Fail (Finish takes the run's)
    };
    static const std::vector<Transition>& table();

    State state() const { return state_; }
    // Takes the transition the table gives for (state, input), or returns nullopt (ignored).
    std::optional<Transition> apply(Input input);

    static const char* toString(State s);
    static const char* toString(Input i);

private:
    State state_ = State::Idle;
};

}  // namespace vrcm
