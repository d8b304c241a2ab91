#pragma once
// The Workflow module's logic: starting a run (the checks that may refuse it, the devices
// prepared, the controller's knowledge from the Calibration module, the session started on
// the worker), pause, resume, stop and E-STOP, the operator's insertion question, the run's
// progress as the display shows it (RunProgress.h) and, when it ends, its record in the
// results (ResultsLogic.h). QtCore only: the signals come on the GUI thread.
#include <QObject>
#include <QString>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/planner/logic/PlannerLog.h"
#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunChoices.h"
#include "app/planner/logic/RunProgress.h"
#include "control/core/Error.h"
#include "devices/files/Scenario.h"

namespace vrcm {

class RunController;
class DevicesLogic;
class CalibrationLogic;
class PlanningLogic;
class SessionRecorder;
enum class OperatorAction;  // devices/session/SessionObserver.h

class RunLogic : public QObject {
    Q_OBJECT
public:
    // `scenario` is the loaded scenario (with the present plan), owned by the caller.
    RunLogic(RunController& jobs, DevicesLogic& devices, CalibrationLogic& calibration, PlanningLogic& planning,
             ResultsLogic& results, const Scenario& scenario, LogSink log, QObject* parent = nullptr);
    ~RunLogic() override;

    // Where every run's session log goes (docs/session-log.md; one file a run, named for the
    // time and run number: vrcm-planner-YYYYMMDD-HHMMSS-runN.jsonl), "" for none (the headless
    // logic's default; the main window sets the user's folder). A log that cannot be created
    // refuses the run: no run goes unrecorded once a folder is set.
    void setSessionsFolder(const std::string& folder) { sessionsFolder_ = folder; }
    const std::string& sessionsFolder() const { return sessionsFolder_; }
    // The present (or last) run's session log, "" when none.
    const std::string& sessionLogPath() const { return sessionLogPath_; }

    // The choice the next run uses (the Workflow panel's, or the scripted mode's).
    void setChoice(const RunChoice& choice);
    const RunChoice& choice() const { return choice_; }

    // Starts the chosen run. Refused (and refused() emitted, the reason logged) while a job is
    // under way, without a plan, devices or calibrations, for a plan out of reach and for
    // unusable choices or parameters; the reason names what is missing.
    Status start();
    // Why a run is not possible now (devices, calibrations, a plan out of reach), or "".
    std::string blockedReason() const;
    bool running() const;
    bool paused() const;
    void pause();
    void resume();
    void stop();
    // Halts the robot at once (any time, also without a run).
    void emergencyStop();
    // Robot motions completed when the E-STOP was last pressed (-1 before any).
    long long motionsAtEmergencyStop() const { return estopMotions_; }
    // The robot's motion counts (DeviceHub.h, GuardedRobot) when the E-STOP was last pressed,
    // taken before the stop: what came after is measured against them (the E-STOP latency).
    struct EstopCounts {
        long long started = -1, ended = -1, carriedOut = -1, completed = -1;
        long long underWay() const { return started - ended; }  // 0, or 1: the motion under way
    };
    const EstopCounts& countsAtEmergencyStop() const { return estopCounts_; }

    // The operator's answer to insertionRequested().
    void answerInsertion(bool insert);
    bool waitingForInsertion() const;

    // The present (or last) run's progress, and the updates of the events since the last call.
    const RunProgress& progress() const { return progress_; }
    // Forgets the last run's progress (a new scenario, another plan: the last run's overlay,
    // plots and counts were of the old one) and says so (progressCleared()). Not during a run.
    void clearProgress();
    std::vector<ProgressUpdate> takeUpdates();
    // Told every step event takeUpdates() hands on, in order (the Slicer link, the BRP
    // endpoint); all of a run's before its finished().
    // A further check of the plan before a run ("" when it may run, else why not): the Image
    // module's (a plan on an image that is not registered to the tracker may not run).
    void setPlanCheck(std::function<std::string()> check) { planCheck_ = std::move(check); }
    void setStepObserver(std::function<void(const StepEvent&)> observer) {
        stepObserver_ = std::move(observer);
    }
    int runsStarted() const { return runIndex_; }

signals:
    void choiceChanged();
    void started();
    void refused(const QString& why);
    // The session could not be built on the worker (e.g. unusable parameters).
    void failed(const QString& why);
    void finished(const vrcm::RunRecord& record);
    void pausedChanged(bool paused);
    // The needle is aligned at the entry: insert `depthMm`? Answer with answerInsertion().
    void insertionRequested(double depthMm);
    void emergencyStopped();
    // The last run's progress was forgotten (clearProgress()): the display clears what it drew.
    void progressCleared();

  private:
    Status refuse(const std::string& why);
    Status openSessionLog(const Plan& plan);
    void dropSessionLog();  // the run never began: its log is removed
    void noteOperator(OperatorAction action, const std::string& detail = {});
    void askInsertion();
    void onFinished(const RunResult& r);

    RunController& jobs_;
    DevicesLogic& devices_;
    CalibrationLogic& calibration_;
    PlanningLogic& planning_;
    ResultsLogic& results_;
    const Scenario& scenario_;
    LogSink log_;
    std::function<void(const StepEvent&)> stepObserver_;
    std::function<std::string()> planCheck_;
    std::vector<ProgressUpdate> undelivered_;  // taken when the run ended, for the display
    RunChoice choice_;
    RunProgress progress_;
    int runIndex_ = 0;
    std::string runCalibration_;
    std::optional<unsigned long long> runSeed_;
    long long estopMotions_ = -1;
    std::string sessionsFolder_;
    std::string sessionLogPath_;
    std::unique_ptr<SessionRecorder> recorder_;  // the run's, between start() and its end
    EstopCounts estopCounts_;
};

}  // namespace vrcm

Q_DECLARE_METATYPE(vrcm::RunRecord)
