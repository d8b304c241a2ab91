#include "app/planner/logic/ScriptedRun.h"

namespace vrcm {

const std::vector<ScriptedRun::Transition>& ScriptedRun::table() {
    using S = State;
    using I = Input;
    using A = Action;
    static const std::vector<Transition> t = {
        {S::Idle, I::Start, S::Connecting, A::Connect, 0},
        {S::Idle, I::Refused, S::Done, A::Fail, 2},
        {S::Connecting, I::DevicesConnected, S::Preparing, A::PrepareCalibrations, 0},
        {S::Connecting, I::DevicesFailed, S::Done, A::Fail, 2},
        {S::Connecting, I::JobFailed, S::Done, A::Fail, 1},
        {S::Preparing, I::CalibrationsToRun, S::CalibratingPivot, A::Calibrate, 0},
        {S::Preparing, I::CalibrationsReady, S::Running, A::StartRun, 0},
        {S::Preparing, I::Refused, S::Done, A::Fail, 2},
        {S::CalibratingPivot, I::CalibrationSucceeded, S::CalibratingSpin, A::AcceptAndCalibrate, 0},
        {S::CalibratingPivot, I::CalibrationRefused, S::Done, A::Fail, 1},
        {S::CalibratingPivot, I::Refused, S::Done, A::Fail, 1},
        {S::CalibratingPivot, I::JobFailed, S::Done, A::Fail, 1},
        {S::CalibratingSpin, I::CalibrationSucceeded, S::CalibratingStage, A::AcceptAndCalibrate, 0},
        {S::CalibratingSpin, I::CalibrationRefused, S::Done, A::Fail, 1},
        {S::CalibratingSpin, I::Refused, S::Done, A::Fail, 1},
        {S::CalibratingSpin, I::JobFailed, S::Done, A::Fail, 1},
        {S::CalibratingStage, I::CalibrationSucceeded, S::Running, A::AcceptAndRun, 0},
        {S::CalibratingStage, I::CalibrationRefused, S::Done, A::Fail, 1},
        {S::CalibratingStage, I::Refused, S::Done, A::Fail, 1},
        {S::CalibratingStage, I::JobFailed, S::Done, A::Fail, 1},
        {S::Running, I::RunFinished, S::Done, A::Finish, 0},
        {S::Running, I::Refused, S::Done, A::Fail, 2},
    };
    return t;
}

std::optional<ScriptedRun::Transition> ScriptedRun::apply(Input input) {
    for (const Transition& t : table())
        if (t.from == state_ && t.input == input) {
            state_ = t.to;
            return t;
        }
    return std::nullopt;
}

const char* ScriptedRun::toString(State s) {
    switch (s) {
        case State::Idle: return "idle";
        case State::Connecting: return "connecting";
        case State::Preparing: return "preparing";
        case State::CalibratingPivot: return "calibrating-pivot";
        case State::CalibratingSpin: return "calibrating-spin";
        case State::CalibratingStage: return "calibrating-stage";
        case State::Running: return "running";
        case State::Done: return "done";
    }
    return "?";
}

const char* ScriptedRun::toString(Action a) {
    switch (a) {
        case Action::Connect: return "connect";
        case Action::PrepareCalibrations: return "prepareCalibrations";
        case Action::Calibrate: return "calibrate";
        case Action::AcceptAndCalibrate: return "acceptAndCalibrate";
        case Action::AcceptAndRun: return "acceptAndRun";
        case Action::StartRun: return "startRun";
        case Action::Finish: return "finish";
        case Action::Fail: return "fail";
    }
    return "?";
}

std::string ScriptedRun::markdown() {
    std::string out = "| state | input | next state | action | exit code |\n|---|---|---|---|---|\n";
    for (const Transition& t : table()) {
        const std::string code = t.action == Action::Fail     ? std::to_string(t.exitCode)
                                 : t.action == Action::Finish ? "the run's"
                                                              : "";
        out += std::string("| ") + toString(t.from) + " | " + toString(t.input) + " | " + toString(t.to) + " | " +
               toString(t.action) + " | " + code + " |\n";
    }
    return out;
}

const char* ScriptedRun::toString(Input i) {
    switch (i) {
        case Input::Start: return "start";
        case Input::Refused: return "refused";
        case Input::DevicesConnected: return "devices-connected";
        case Input::DevicesFailed: return "devices-failed";
        case Input::CalibrationsToRun: return "calibrations-to-run";
        case Input::CalibrationsReady: return "calibrations-ready";
        case Input::CalibrationSucceeded: return "calibration-succeeded";
        case Input::CalibrationRefused: return "calibration-refused";
        case Input::JobFailed: return "job-failed";
        case Input::RunFinished: return "run-finished";
    }
    return "?";
}

}  // namespace vrcm
