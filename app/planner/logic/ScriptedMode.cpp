#include "app/planner/logic/ScriptedMode.h"

#include <QMetaObject>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/ImageLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"

namespace vrcm {

using Input = ScriptedRun::Input;
using State = ScriptedRun::State;
using Action = ScriptedRun::Action;

namespace {

std::optional<CalibrationKind> kindOf(State s) {
    switch (s) {
        case State::CalibratingPivot: return CalibrationKind::Pivot;
        case State::CalibratingSpin: return CalibrationKind::Spin;
        case State::CalibratingStage: return CalibrationKind::Stage;
        default: return std::nullopt;
    }
}

}  // namespace

ScriptedMode::ScriptedMode(PlannerLogic& logic, QObject* parent) : QObject(parent), logic_(logic) {
    connect(&logic_.devices(), &DevicesLogic::connected, this, [this] { push(Input::DevicesConnected); });
    connect(&logic_.devices(), &DevicesLogic::connectFailed, this,
            [this](const QString& why) { push(Input::DevicesFailed, "cannot connect: " + why.toStdString()); });
    connect(&logic_.calibration(), &CalibrationLogic::finished, this, [this](CalibrationKind kind, bool ok) {
        push(ok ? Input::CalibrationSucceeded : Input::CalibrationRefused,
             std::string(toString(kind)) + " calibration refused");
    });
    connect(&logic_.jobs(), &RunController::backgroundFailed, this,
            [this](const QString& why) { push(Input::JobFailed, why.toStdString()); });
    connect(&logic_.run(), &RunLogic::refused, this, [this](const QString& why) { push(Input::Refused, why.toStdString()); });
    connect(&logic_.run(), &RunLogic::failed, this, [this](const QString& why) { push(Input::Refused, why.toStdString()); });
    connect(&logic_, &PlannerLogic::touchFinished, this,
            [this](int index, bool ok, const QString& text) {
                if (!active()) return;
                if (!ok) {
                    push(Input::Refused, "touching the fiducials: " + text.toStdString());
                    return;
                }
                QMetaObject::invokeMethod(
                    this, [this, index] { touchNext(index + 1); }, Qt::QueuedConnection);
            });
    connect(&logic_.run(), &RunLogic::finished, this, [this](const RunRecord& r) {
        const RunStatus s = r.result.status;
        push(Input::RunFinished, {}, s == RunStatus::Ok ? 0 : s == RunStatus::BadInput ? 2 : 1);
    });
}

ScriptedMode::~ScriptedMode() = default;

bool ScriptedMode::active() const { return state() != State::Idle && state() != State::Done; }

void ScriptedMode::start(const ScriptedOptions& options) {
    options_ = options;
    std::string bad;
    if (std::string e = unknownChoice(workflowChoices(), "workflow", options.workflow); !e.empty()) bad = "--workflow: " + e;
    else if (e = unknownChoice(strategyChoices(), "strategy", options.strategy); !e.empty()) bad = "--strategy: " + e;
    else if (e = unknownChoice(heuristicChoices(), "heuristic", options.heuristic); !e.empty()) bad = "--heuristic: " + e;
    push(bad.empty() ? Input::Start : Input::Refused, bad);
}

void ScriptedMode::push(Input input, const std::string& why, int runExitCode) {
    QMetaObject::invokeMethod(this, [this, input, why, runExitCode] { take(input, why, runExitCode); },
                              Qt::QueuedConnection);
}

void ScriptedMode::take(Input input, const std::string& why, int runExitCode) {
    const State from = machine_.state();
    const std::optional<ScriptedRun::Transition> t = machine_.apply(input);
    if (!t) {
        if (from != State::Idle && from != State::Done)
            logic_.log(LogLevel::Warning, std::string("Scripted run: ") + ScriptedRun::toString(input) + " ignored while " +
                                              ScriptedRun::toString(from) + ".");
        return;
    }
    switch (t->action) {
        case Action::Connect: {
            RunChoice c = logic_.run().choice();
            c.workflow = options_.workflow;
            c.strategy = options_.strategy;
            c.heuristic = options_.heuristic;
            c.confirmInsertion = false;  // a script does not ask
            logic_.run().setChoice(c);
            logic_.devices().setPlaybackSpeed(options_.speed);
            if (logic_.devices().isConnected()) {
                push(Input::DevicesConnected);
                break;
            }
            // Failures other than "busy" come back through connectFailed().
            if (const Status s = logic_.devices().connectDevices(); !s && s.kind() == ErrorKind::Refused)
                push(Input::DevicesFailed, "cannot connect: " + s.message());
            break;
        }
        case Action::PrepareCalibrations: {
            // What the devices offer decides: the ideal calibration needs their ground truth,
            // the simulated ones a simulated person to move the tool.
            const std::string& c = options_.calibration;
            const DeviceHub& hub = logic_.devices().hub();
            if (c == "ideal") {
                if (!hub.truth()) push(Input::Refused, "--calibration ideal: these devices offer no ground truth (a simulator does)");
                else if (const Status s = logic_.calibration().setIdealSelected(true); !s)
                    push(Input::Refused, "--calibration ideal: " + s.message());
                else push(Input::CalibrationsReady);
            } else if (c == "simulate") {
                if (!hub.handHeld())
                    push(Input::Refused, "--calibration simulate: these devices have no simulated person to move the "
                                         "tool (the in-process simulator does); give a calibration file");
                else push(Input::CalibrationsToRun);
            } else if (const Status s = logic_.calibration().load(c); !s) {
                push(Input::Refused, "--calibration: " + s.message());
            } else {
                push(Input::CalibrationsReady);
            }
            break;
        }
        case Action::Calibrate: calibrate(t->to); break;
        case Action::AcceptAndCalibrate:
            logic_.calibration().accept(*kindOf(t->from));
            calibrate(t->to);
            break;
        case Action::AcceptAndRun:
            logic_.calibration().accept(*kindOf(t->from));
            startRun();
            break;
        case Action::StartRun: startRun(); break;
        case Action::Finish:
            emit showModuleRequested(QString::fromStdString(options_.module.empty() ? "Results" : options_.module));
            emit finished(runExitCode, true, {});
            break;
        case Action::Fail:
            logic_.log(LogLevel::Error, "Scripted run failed: " + why);
            emit finished(t->exitCode, false, QString::fromStdString(why));
            break;
    }
}

void ScriptedMode::calibrate(State state) {
    const CalibrationKind kind = *kindOf(state);
    emit showModuleRequested("Calibration");
    if (const Status s = logic_.calibration().run(kind); !s)
        push(Input::Refused, std::string(toString(kind)) + " calibration: " + s.message());
}

void ScriptedMode::startRun() {
    // A plan on the sample phantom that is not registered yet: the simulated person touches
    // every fiducial first, then the image is registered (as an operator does in the Image
    // module); a real device set has no person to play, and the run's refusal says why.
    ImageLogic& image = logic_.image();
    if (!image.registration() && image.planOnImage() && image.simulatedPhantom() &&
        logic_.devices().hub().handHeld()) {
        emit showModuleRequested("Image");
        touchNext(0);
        return;
    }
    emit showModuleRequested("Workflow");
    (void)logic_.run().start();  // a refusal comes back through RunLogic::refused()
}

void ScriptedMode::touchNext(int index) {
    ImageLogic& image = logic_.image();
    if (index >= int(image.fiducials().size())) {
        if (const Status s = image.registerFiducials(); !s) {
            push(Input::Refused, "registration: " + s.message());
            return;
        }
        startRun();
        return;
    }
    if (const Status s = logic_.touchFiducial(index); !s)
        push(Input::Refused, "touching the fiducials: " + s.message());
    // touchFinished() goes on with the next one.
}

}  // namespace vrcm
