#include "app/planner/logic/RunLogic.h"

#include <QDateTime>
#include <QDir>
#include <QMetaObject>

#include "app/Version.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunController.h"
#include "control/core/Text.h"
#include "control/workflow/WorkflowPhases.h"
#include "devices/session/SessionLog.h"
#include "devices/session/Station.h"

namespace vrcm {

RunLogic::RunLogic(RunController& jobs, DevicesLogic& devices, CalibrationLogic& calibration, PlanningLogic& planning,
                   ResultsLogic& results, const Scenario& scenario, LogSink log, QObject* parent)
    : QObject(parent),
      jobs_(jobs),
      devices_(devices),
      calibration_(calibration),
      planning_(planning),
      results_(results),
      scenario_(scenario),
      log_(std::move(log)) {
    qRegisterMetaType<vrcm::RunRecord>();
    connect(&jobs_, &RunController::runFinished, this, [this](const RunResult& r) { onFinished(r); });
    connect(&jobs_, &RunController::runFailed, this, [this](const QString& why) {
        // Refused on the worker before it began (unusable parameters, unreachable devices):
        // nothing to keep, as `vrcm run --record` keeps nothing for bad input.
        dropSessionLog();
        if (log_) log_(LogLevel::Error, "Run refused: " + why.toStdString());
        emit failed(why);
    });
    connect(&jobs_, &RunController::pausedChanged, this, [this](bool p) {
        if (jobs_.job() == RunController::Job::Run && log_)
            log_(LogLevel::Info, p ? "Paused (after the present step)." : "Resumed.");
        emit pausedChanged(p);
    });
}

RunLogic::~RunLogic() = default;

void RunLogic::setChoice(const RunChoice& choice) {
    const bool same = choice.workflow == choice_.workflow && choice.strategy == choice_.strategy &&
                      choice.heuristic == choice_.heuristic && choice.parameters == choice_.parameters &&
                      choice.insert == choice_.insert && choice.confirmInsertion == choice_.confirmInsertion;
    choice_ = choice;
    if (!same) emit choiceChanged();
}

Status RunLogic::refuse(const std::string& why) {
    if (log_) log_(LogLevel::Warning, "Run refused: " + why);
    emit refused(QString::fromStdString(why));
    return Status::refused(why);
}

std::string RunLogic::blockedReason() const {
    if (!devices_.isConnected()) return "Devices not connected (Devices: Connect).";
    if (std::string missing = calibration_.missingText(); !missing.empty()) return missing;
    if (const std::string reach = planning_.reachProblem(planning_.plan()); !reach.empty())
        return "Plan out of reach (Planning): " + reach;
    if (planCheck_)
        if (std::string problem = planCheck_(); !problem.empty()) return problem;
    return {};
}

Status RunLogic::start() {
    if (jobs_.busy()) return refuse("a run or calibration is already under way");
    if (!planning_.haveScenario()) return refuse("no plan: set an entry and a target first");
    if (!devices_.isConnected()) return refuse("devices not connected (Devices: Connect)");
    if (!calibration_.ready()) return refuse(calibration_.missingText());
    const Plan plan = planning_.plan();
    if (const std::string reach = planning_.reachProblem(plan); !reach.empty()) return refuse(reach);
    if (planCheck_)
        if (const std::string problem = planCheck_(); !problem.empty()) return refuse(problem);
    const Result<RunParameters> params = runParametersFor(choice_);
    if (!params) return refuse(params.message());
    if (const Status s = devices_.prepareRun(); !s) return refuse(s.message());
    if (const Status s = openSessionLog(plan); !s) return refuse(s.message());

    DeviceHub& hub = devices_.hub();
    if (choice_.confirmInsertion) {
        // Runs on the controlling thread: asks the GUI, waits for the answer (or a stop).
        hub.setInsertionGate([this] {
            return devices_.hub().robot()->waitForAnswer(
                [this] { QMetaObject::invokeMethod(this, [this] { askInsertion(); }, Qt::QueuedConnection); });
        });
    } else {
        hub.setInsertionGate({});
    }

    // The station builder assembles the run on the worker (devices/session/Station.h): a fresh
    // world when each run restarts it (where the devices offer a simulator), the robot
    // enabled, the calibration (the accepted ones, or the ideal from the truth), the session
    // on the devices' truth and clock, driving the monitored tracker and the guarded robot.
    RunController::RunSetup setup;
    setup.devices = hub.devices();
    setup.station.plan = plan;
    setup.station.params = *params;
    setup.station.scenarioName = scenario_.name;
    setup.station.calibration = calibration_.sourceForRun();
    setup.station.resetSimulator = devices_.restartEachRun();
    setup.station.seed = scenario_.seed;
    setup.station.tracker = hub.tracker();
    setup.station.robot = hub.robot();
    setup.station.faults = scenario_.faults;  // the scenario's injected faults, if any
    if (recorder_) setup.station.observers.push_back(recorder_.get());
    runCalibration_ = calibration_.nameForRun();
    // The seed goes with the run's record only when the world restarts with it (Station.h):
    // otherwise the run went on from the previous run's world, which no seed reproduces.
    runSeed_.reset();
    if (setup.station.resetSimulator && hub.simulator()) runSeed_ = scenario_.seed;
    progress_.begin(plan, *params);
    if (!jobs_.startRun(setup)) {
        dropSessionLog();
        return refuse("the controller is busy");
    }
    ++runIndex_;
    if (log_)
        log_(LogLevel::Info, "Run " + std::to_string(runIndex_) + ": " + workflowLabel(params->workflow) + " / " +
                                 toString(params->strategy) + " / " + toString(params->heuristic) + " on '" +
                                 scenario_.name + "' (" + runCalibration_ + " calibration).");
    for (const FaultSpec& f : scenario_.faults) {
        if (log_)
            log_(LogLevel::Warning, std::string("Injected fault from the scenario: ") +
                                        toString(f.kind) + " after motion " +
                                        std::to_string(f.atMotion) + ".");
    }
    if (recorder_ && log_)
        log_(LogLevel::Info, "Recording the session log " + sessionLogPath_ + ".");
    emit started();
    return {};
}

void RunLogic::dropSessionLog() {
    if (recorder_) recorder_->abandon();
    recorder_.reset();
    sessionLogPath_.clear();
}

Status RunLogic::openSessionLog(const Plan& plan) {
    recorder_.reset();
    sessionLogPath_.clear();
    if (sessionsFolder_.empty()) return {};
    const QString folder = QString::fromStdString(sessionsFolder_);
    if (!QDir().mkpath(folder))
        return Status::failure(
            ErrorKind::Io, "the session log cannot be written: cannot create the sessions folder " +
                               sessionsFolder_ + " (File > Sessions folder... chooses another)");
    const std::string name =
        "vrcm-planner-" + QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss").toStdString() +
        "-run" + std::to_string(runIndex_ + 1) + ".jsonl";
    SessionLogContext context;
    context.program = "vrcm-planner";
    context.version = VRCM_VERSION;
    context.scenario = scenario_;
    context.scenario->plan.entryMm = plan.entryMm;
    context.scenario->plan.targetMm = plan.targetMm;
    Result<std::unique_ptr<SessionRecorder>> rec = SessionRecorder::open(
        QDir(folder).filePath(QString::fromStdString(name)).toStdString(), context);
    if (!rec)
        return Status::failure(ErrorKind::Io,
                               "the session log cannot be written: " + rec.message() +
                                   " (File > Sessions folder... chooses another)");
    recorder_ = std::move(rec).value();
    sessionLogPath_ = recorder_->path();
    return {};
}

void RunLogic::noteOperator(OperatorAction action, const std::string& detail) {
    if (!recorder_ || !running()) return;
    const Clock* clock = devices_.hub().clock();
    recorder_->onOperator(action, detail, clock ? clock->nowS() : 0.0);
}

bool RunLogic::running() const { return jobs_.job() == RunController::Job::Run; }
bool RunLogic::paused() const { return jobs_.paused(); }

void RunLogic::pause() {
    if (!running() || paused()) return;
    noteOperator(OperatorAction::Pause);
    jobs_.pause();
}

void RunLogic::resume() {
    if (paused()) noteOperator(OperatorAction::Resume);
    jobs_.resume();
}
void RunLogic::stop() { jobs_.stop(); }

void RunLogic::emergencyStop() {
    GuardedRobot* robot = devices_.hub().robot();
    estopCounts_ = robot ? EstopCounts{robot->motionsStarted(), robot->motionsEnded(), robot->motionsCarriedOut(),
                                       robot->motionsCompleted()}
                         : EstopCounts{0, 0, 0, 0};
    estopMotions_ = estopCounts_.completed;
    jobs_.emergencyStop();
    if (robot) robot->stop();
    if (log_) log_(LogLevel::Error, "E-STOP pressed: robot halted.");
    emit emergencyStopped();
}

void RunLogic::askInsertion() {
    if (!running() || !waitingForInsertion()) return;
    emit insertionRequested(progress_.plannedDepthMm());
}

bool RunLogic::waitingForInsertion() const {
    const GuardedRobot* r = devices_.hub().robot();
    return r && r->waitingForInsertion();
}

void RunLogic::answerInsertion(bool insert) {
    noteOperator(insert ? OperatorAction::InsertionConfirmed : OperatorAction::InsertionDeclined);
    if (GuardedRobot* r = devices_.hub().robot()) r->answerInsertion(insert);
    if (log_) log_(LogLevel::Info, insert ? "Insertion confirmed." : "Insertion declined.");
}

void RunLogic::clearProgress() {
    if (running()) return;
    progress_ = RunProgress{};
    undelivered_.clear();
    emit progressCleared();
}

std::vector<ProgressUpdate> RunLogic::takeUpdates() {
    std::vector<ProgressUpdate> out = std::move(undelivered_);
    undelivered_.clear();
    std::vector<StepEvent> events = jobs_.takeEvents();
    if (!events.empty() && !progress_.hasStart()) {
        // The rotation stage's angles where the session started (after the world's reset),
        // from the truth; without one, the scenario's.
        const std::optional<JointValues> j = jobs_.startJoints();
        progress_.setStart(j ? j->alphaDeg : scenario_.robot.rotationStage.startAlphaDeg,
                           j ? j->betaDeg : scenario_.robot.rotationStage.startBetaDeg);
    }
    for (const StepEvent& e : events) {
        out.push_back(progress_.apply(e));
        if (stepObserver_) stepObserver_(e);
    }
    return out;
}

void RunLogic::onFinished(const RunResult& r) {
    // The run's last steps reach the progress and the step observer before its end does (the
    // display's next frame still gets their updates).
    std::vector<ProgressUpdate> last = takeUpdates();
    undelivered_ = std::move(last);
    RunRecord record;
    record.number = runIndex_;
    record.result = r;
    record.when = localTimeOfDay();
    record.calibration = runCalibration_;
    record.plan = progress_.plan();
    if (recorder_) {
        // The worker has ended: the log is complete. A write error met on the way is said here
        // (the run itself went on: recording never stops a robot).
        const long long events = recorder_->events(), bytes = recorder_->bytes();  // open still
        const Status s = recorder_->commit();
        if (s) record.sessionLog = recorder_->path();
        if (log_)
            log_(s ? LogLevel::Info : LogLevel::Error,
                 s ? "Session log written: " + recorder_->path() + " (" + std::to_string(events) +
                         " events, " + std::to_string((bytes + 1023) / 1024) + " KiB)."
                   : "Session log incomplete: " + s.message() + "; what was written is in " +
                         recorder_->recordingPath() + ".");
        recorder_.reset();
    }
    record.seed = runSeed_;
    results_.add(record);
    const bool ok = r.status == RunStatus::Ok;
    std::string summary = "Run " + std::to_string(runIndex_) + " " + toString(r.status) + ": " +
                          std::to_string(r.steps.rotation) + " rotation, " + std::to_string(r.steps.translation) +
                          " translation, " + std::to_string(r.steps.insertion) + " insertion steps";
    if (r.haveTruth)
        summary += "; angle error " + fixed(r.finalAngleErrorDeg, 2) + "°, target displacement " +
                   fixed(r.finalTargetDisplacementMm, 2) + " mm";
    if (!r.message.empty() && !ok) summary += " (" + r.message + ")";
    if (log_) log_(ok ? LogLevel::Info : LogLevel::Warning, summary);
    emit finished(record);
}

}  // namespace vrcm
