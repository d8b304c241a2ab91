#pragma once
// The scripted mode's state machine (vrcm-planner --autorun), in the manner of IGSTK: every
// state, every input and the action of each (state, input) pair in one table (table() in
// ScriptedRun.cpp; docs/state-machines.md shows it, generated and checked by a test). Inputs
// are all the machine knows of the world; an input the table does not list for the present
// state is answered "ignored" and changes nothing. The happy path:
//   Idle -Start-> Connecting -DevicesConnected-> Preparing -CalibrationsToRun-> Calibrating
//   pivot, spin, stage (each accepted as the next starts) -> Running -RunFinished-> Done;
// Preparing goes straight to Running for the ideal calibration or a calibration file; every
// refusal and failure goes to Done with its exit code (2 bad input, 1 a stopped script). Plain
// C++; ScriptedMode.h executes the actions.
#include <optional>
#include <string>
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
    static const char* toString(Action a);
    // The table as docs/state-machines.md shows it (Markdown).
    static std::string markdown();

private:
    State state_ = State::Idle;
};

}  // namespace vrcm
