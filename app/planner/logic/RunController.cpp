#include "app/planner/logic/RunController.h"

#include <QMetaObject>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "devices/session/RunSession.h"
#include "devices/session/Station.h"

namespace vrcm {

struct RunController::Impl {
    std::thread worker;
    std::atomic<Job> job{Job::None};

    std::mutex mutex;  // guards session, robot, events, flags below
    RunSession* session = nullptr;
    Robot* robot = nullptr;
    std::vector<StepEvent> events;
    std::optional<JointValues> startJoints;
    bool notified = false;
    bool stopWanted = false;
    bool estopWanted = false;
    bool paused = false;
    std::condition_variable pauseCv;
};

RunController::RunController(QObject* parent) : QObject(parent), d(std::make_unique<Impl>()) {}

RunController::~RunController() {
    emergencyStop();
    if (d->worker.joinable()) d->worker.join();
}

RunController::Job RunController::job() const { return d->job.load(); }

bool RunController::startRun(const RunSetup& setup) {
    if (busy() || !setup.devices || !setup.station.tracker || !setup.station.robot) return false;
    if (d->worker.joinable()) d->worker.join();
    {
        std::lock_guard<std::mutex> lock(d->mutex);
        d->events.clear();
        d->startJoints.reset();
        d->notified = false;
        d->stopWanted = d->estopWanted = d->paused = false;
        d->robot = setup.station.robot;
        d->session = nullptr;
    }
    d->job = Job::Run;
    emit jobChanged(Job::Run);
    d->worker = std::thread([this, setup] {
        const auto fail = [this](const std::string& reason) {
            {
                std::lock_guard<std::mutex> lock(d->mutex);
                d->session = nullptr;
            }
            const QString why = QString::fromStdString(reason);
            QMetaObject::invokeMethod(this, [this, why] {
                finishJob();
                emit runFailed(why);
            }, Qt::QueuedConnection);
        };
        try {
            Result<PreparedRun> prepared = prepareRun(*setup.devices, setup.station);
            if (!prepared) return fail(prepared.message());
            PreparedRun run = std::move(prepared).value();
            RunSession* session = run.session();
            {
                std::lock_guard<std::mutex> lock(d->mutex);
                if (const GroundTruth* t = setup.devices->truth()) d->startJoints = t->joints();
                d->session = session;
                if (session && d->estopWanted) session->emergencyStop();
                else if (session && d->stopWanted) session->requestStop();
            }
            while (session && !session->finished()) {
                bool waited = false;
                {
                    std::unique_lock<std::mutex> lock(d->mutex);
                    waited = d->paused;
                    d->pauseCv.wait(lock, [this] { return !d->paused || d->stopWanted || d->estopWanted; });
                }
                // Pacing goes on from now, not from before the pause (which it would replay at
                // full speed).
                if (waited)
                    if (SimulatorControl* sim = setup.devices->simulator()) sim->restartPacing();
                StepEvent e = session->step();
                bool notify = false;
                {
                    std::lock_guard<std::mutex> lock(d->mutex);
                    d->events.push_back(std::move(e));
                    notify = !d->notified;
                    d->notified = true;
                }
                if (notify) QMetaObject::invokeMethod(this, [this] { emit eventsReady(); }, Qt::QueuedConnection);
            }
            // The session's result, or (no session: a calibration refused its data) calibration-failed.
            const RunResult result = session ? session->result() : run.run();
            {
                std::lock_guard<std::mutex> lock(d->mutex);
                d->session = nullptr;
            }
            QMetaObject::invokeMethod(this, [this, result] {
                finishJob();
                emit runFinished(result);
            }, Qt::QueuedConnection);
        } catch (const std::exception& ex) {
            fail(ex.what());
        }
    });
    return true;
}

bool RunController::startBackground(std::function<std::function<void()>()> work, Robot* robot) {
    if (busy()) return false;
    if (d->worker.joinable()) d->worker.join();
    {
        std::lock_guard<std::mutex> lock(d->mutex);
        d->stopWanted = d->estopWanted = d->paused = false;
        d->robot = robot;
        d->session = nullptr;
    }
    d->job = Job::Background;
    emit jobChanged(Job::Background);
    d->worker = std::thread([this, work] {
        std::function<void()> then;
        try {
            then = work();
        } catch (const std::exception& ex) {
            const QString why = QString::fromStdString(ex.what());
            then = [this, why] { emit backgroundFailed(why); };
        }
        QMetaObject::invokeMethod(this, [this, then] {
            finishJob();
            if (then) then();
            emit backgroundFinished();
        }, Qt::QueuedConnection);
    });
    return true;
}

void RunController::finishJob() {
    if (d->worker.joinable()) d->worker.join();
    {
        std::lock_guard<std::mutex> lock(d->mutex);
        d->robot = nullptr;
        const bool wasPaused = d->paused;
        d->paused = false;
        if (wasPaused) QMetaObject::invokeMethod(this, [this] { emit pausedChanged(false); }, Qt::QueuedConnection);
    }
    d->job = Job::None;
    emit jobChanged(Job::None);
}

void RunController::pause() {
    if (job() != Job::Run) return;
    {
        std::lock_guard<std::mutex> lock(d->mutex);
        if (d->paused) return;
        d->paused = true;
    }
    emit pausedChanged(true);
}

void RunController::resume() {
    {
        std::lock_guard<std::mutex> lock(d->mutex);
        if (!d->paused) return;
        d->paused = false;
    }
    d->pauseCv.notify_all();
    emit pausedChanged(false);
}

bool RunController::paused() const {
    std::lock_guard<std::mutex> lock(d->mutex);
    return d->paused;
}

void RunController::stop() {
    {
        std::lock_guard<std::mutex> lock(d->mutex);
        if (job() == Job::None) return;
        d->stopWanted = true;
        if (d->session) d->session->requestStop();
        else if (d->robot) d->robot->stop();
    }
    d->pauseCv.notify_all();
}

void RunController::emergencyStop() {
    {
        std::lock_guard<std::mutex> lock(d->mutex);
        d->estopWanted = true;
        if (d->session) d->session->emergencyStop();
        if (d->robot) d->robot->stop();
    }
    d->pauseCv.notify_all();
}

bool RunController::emergencyStopped() const {
    std::lock_guard<std::mutex> lock(d->mutex);
    return d->estopWanted;
}

std::optional<JointValues> RunController::startJoints() const {
    std::lock_guard<std::mutex> lock(d->mutex);
    return d->startJoints;
}

std::vector<StepEvent> RunController::takeEvents() {
    std::lock_guard<std::mutex> lock(d->mutex);
    std::vector<StepEvent> out;
    out.swap(d->events);
    d->notified = false;
    return out;
}

}  // namespace vrcm
