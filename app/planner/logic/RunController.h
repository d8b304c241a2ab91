#pragma once
// Runs the controller off the GUI thread. One job at a time on a std::thread: a workflow run
// (the station builder, devices/session/Station.h, prepares it on the worker: the world
// reset, the robot enabled, the session built; then the session is stepped until it
// finishes) or a generic background job (a calibration, connecting devices). The worker never touches a widget: each StepEvent (a plain value) goes into a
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

#include <optional>

#include "control/workflow/RunTypes.h"
#include "devices/DeviceSet.h"
#include "devices/GroundTruth.h"
#include "devices/Robot.h"
#include "devices/session/Station.h"

namespace vrcm {

class RunController : public QObject {
    Q_OBJECT
public:
    enum class Job { None, Run, Background };

    struct RunSetup {
        DeviceSet* devices = nullptr;  // must outlive the job
        StationSetup station;          // its tracker and robot: what the session drives
    };

    explicit RunController(QObject* parent = nullptr);
    ~RunController() override;

    Job job() const;
    bool busy() const { return job() != Job::None; }

    // Starts a run; false when busy or without devices. The run is prepared on the worker; a
    // refusal there (unusable parameters, unreachable devices) ends the job with runFailed().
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
    // The true joint values when the present run's session started (prepared: the world
    // reset), nullopt before that or without a truth. Any thread.
    std::optional<JointValues> startJoints() const;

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
