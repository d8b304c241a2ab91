#pragma once
// Runs the controller off the GUI thread. One job at a time on a std::thread: a workflow run
// (a devices/RunSession stepped until it finishes) or a generic background job (a
// calibration). The worker never touches a widget: each StepEvent (a plain value) goes into a
// queue, and the GUI is told at most once per drain that events are waiting, so a fast run
// cannot flood the event loop; the GUI drains the queue at its display rate. Results come
// back through queued calls carrying values.
//
// Pause takes effect between steps. Stop and E-STOP act at once from the GUI thread: they go
// straight to RunSession::requestStop()/emergencyStop() (which call Robot::stop()), never
// through the worker's queue, so they do not wait behind a running step.
//
// QtCore only: the planner's logic (app/planner/logic) and its headless tests use it as the
// main window does.
#include <QObject>
#include <QString>
#include <functional>
#include <memory>
#include <vector>

#include "control/calibration/Calibration.h"
#include "control/workflow/RunTypes.h"
#include "devices/Clock.h"
#include "devices/GroundTruth.h"
#include "devices/Robot.h"
#include "devices/Tracker.h"

namespace vrcm {

class RunController : public QObject {
    Q_OBJECT
public:
    enum class Job { None, Run, Background };

    struct RunSetup {
        Tracker* tracker = nullptr;
        Robot* robot = nullptr;
        Plan plan;
        ToolCalibration tool;
        StageCalibration stage;
        RunParameters params;
        const GroundTruth* truth = nullptr;
        const Clock* clock = nullptr;
        std::string scenario;
    };

    explicit RunController(QObject* parent = nullptr);
    ~RunController() override;

    Job job() const;
    bool busy() const { return job() != Job::None; }

    // Starts a run; false when busy. The session is built on the worker; a construction
    // error ends the job with runFailed().
    bool startRun(const RunSetup& setup);
    // Runs `work` on the worker; the function it returns is then called on the GUI thread.
    // `robot` (may be null) is what Stop and E-STOP halt meanwhile.
    bool startBackground(std::function<std::function<void()>()> work, Robot* robot);

    void pause();
    void resume();
    bool paused() const;
    void stop();
    void emergencyStop();
    bool emergencyStopped() const;

    // GUI thread: the events produced since the last call, in order.
    std::vector<StepEvent> takeEvents();

signals:
    void eventsReady();
    void runFinished(const vrcm::RunResult& result);
    void runFailed(const QString& why);
    void backgroundFinished();
    void backgroundFailed(const QString& why);
    void pausedChanged(bool paused);
    // A job started (Run or Background) or ended (None); emitted on the GUI thread, before the
    // job's own finished or failed signal.
    void jobChanged(vrcm::RunController::Job job);

private:
    void finishJob();
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
