#include "app/planner/logic/DeviceHub.h"

#include "devices/DeviceFactory.h"

namespace vrcm {

// ---- MonitoredTracker -------------------------------------------------------------------

std::optional<TrackerSample> MonitoredTracker::nextSample(double timeoutS) {
    std::optional<TrackerSample> s = target().nextSample(timeoutS);
    if (s) {
        ++samples_;
        if (s->status == ToolStatus::Ok) ++okSamples_;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            last_ = s;
        }
        hub_.refreshTruth();  // a simulated person may have moved the tool
    }
    return s;
}

std::optional<TrackerSample> MonitoredTracker::lastSample() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
}

// ---- GuardedRobot -----------------------------------------------------------------------

MotionResult GuardedRobot::count(MotionResult r) {
    if (r.outcome == MotionOutcome::Completed) ++completed_;
    if (r.outcome == MotionOutcome::Completed || r.outcome == MotionOutcome::Stopped) ++carriedOut_;
    ++ended_;
    hub_.refreshTruth();
    return r;
}

MotionResult GuardedRobot::moveStage(const Vector3d& dqMm) {
    ++started_;
    return count(target().moveStage(dqMm));
}

MotionResult GuardedRobot::rotate(double dAlphaDeg, double dBetaDeg) {
    ++started_;
    return count(target().rotate(dAlphaDeg, dBetaDeg));
}

MotionResult GuardedRobot::insert(double dDepthMm) {
    if (gate_ && !confirmedThisRun_) {
        if (!gate_()) {
            MotionResult r;
            r.outcome = MotionOutcome::Stopped;
            r.reason = "insertion declined by the operator";
            r.started = false;
            return r;
        }
        confirmedThisRun_ = true;
    }
    ++started_;
    return count(target().insert(dDepthMm));
}

void GuardedRobot::stop() {
    target().stop();
    long long none = 0;
    const long long now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              std::chrono::steady_clock::now().time_since_epoch()).count();
    firstStopNs_.compare_exchange_strong(none, now);
    answerInsertion(false);
}

std::optional<std::chrono::steady_clock::time_point> GuardedRobot::firstStopTime() const {
    const long long ns = firstStopNs_.load();
    if (ns == 0) return std::nullopt;
    return std::chrono::steady_clock::time_point(
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::nanoseconds(ns)));
}

void GuardedRobot::setInsertionGate(std::function<bool()> askOperator) { gate_ = std::move(askOperator); }

void GuardedRobot::newRun() {
    confirmedThisRun_ = false;
    firstStopNs_ = 0;
    std::lock_guard<std::mutex> lock(mutex_);
    answer_.reset();
}

void GuardedRobot::answerInsertion(bool insert) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!waiting_.load() && insert) return;  // only a "no" may arrive early (a stop)
        answer_ = insert;
    }
    cv_.notify_all();
}

bool GuardedRobot::waitForAnswer(const std::function<void()>& ask) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (answer_.has_value() && !*answer_) {  // stopped before we asked
        answer_.reset();
        return false;
    }
    answer_.reset();
    waiting_ = true;
    lock.unlock();
    if (ask) ask();
    lock.lock();
    cv_.wait(lock, [this] { return answer_.has_value(); });
    waiting_ = false;
    const bool yes = *answer_;
    answer_.reset();
    return yes;
}

// ---- DeviceHub --------------------------------------------------------------------------

struct DeviceHub::Impl {
    std::unique_ptr<DeviceSet> set;
    std::unique_ptr<MonitoredTracker> tracker;
    std::unique_ptr<GuardedRobot> robot;
    std::function<bool()> gate;
    double speed = 0.0;
    mutable std::mutex truthMutex;  // guards snapshot
    std::optional<TruthSnapshot> snapshot;

    void applySpeed() {
        // A simulator paced elsewhere (vrcm-sim-server's --pace) refuses: its pace stays.
        if (SimulatorControl* sim = set ? set->simulator() : nullptr) (void)sim->setPlaybackSpeed(speed);
    }
};

DeviceHub::DeviceHub() : d(std::make_unique<Impl>()) {}
DeviceHub::~DeviceHub() { disconnect(); }

std::string DeviceHub::urlHelp() { return deviceUrlHelp(); }

Status DeviceHub::connect(DeviceSet& devices) {
    // The tracker is tried even when the robot failed: the user then learns of both problems at
    // once, not of the second after fixing the first (issue 16 defect 13).
    const Status robot = devices.connectRobot();
    const Status tracker = devices.connectTracker();
    Status s = robot;
    if (!robot && !tracker)
        s = Status::failure(robot.kind(), robot.message() + "; and " + tracker.message());
    else if (robot)
        s = tracker;
    if (s) s = devices.enableRobot();
    if (!s) devices.disconnect();
    return s;
}

void DeviceHub::adopt(std::unique_ptr<DeviceSet> devices) {
    disconnect();
    d->set = std::move(devices);
    d->tracker = std::make_unique<MonitoredTracker>(d->set->tracker(), *this);
    d->robot = std::make_unique<GuardedRobot>(d->set->robot(), *this);
    d->robot->setInsertionGate(d->gate);
    d->applySpeed();
    refreshTruth();
}

void DeviceHub::disconnect() {
    if (d->robot) {
        d->robot->stop();
        (void)d->robot->request(DeviceRequest::Disable);
    }
    if (d->set) d->set->disconnect();
    d->robot.reset();
    d->tracker.reset();
    d->set.reset();
    std::lock_guard<std::mutex> lock(d->truthMutex);
    d->snapshot.reset();
}

bool DeviceHub::connected() const { return d->tracker && d->robot; }
DeviceSet* DeviceHub::devices() const { return d->set.get(); }
MonitoredTracker* DeviceHub::tracker() const { return d->tracker.get(); }
GuardedRobot* DeviceHub::robot() const { return d->robot.get(); }
const GroundTruth* DeviceHub::truth() const { return d->set ? d->set->truth() : nullptr; }
const Clock* DeviceHub::clock() const { return d->set ? d->set->clock() : nullptr; }
HandHeldMotion* DeviceHub::handHeld() const { return d->set ? d->set->handHeld() : nullptr; }
SimulatorControl* DeviceHub::simulator() const { return d->set ? d->set->simulator() : nullptr; }
const TrackerSpec* DeviceHub::trackerModel() const { return d->set ? d->set->trackerModel() : nullptr; }
std::string DeviceHub::description() const { return d->set ? d->set->description() : std::string(); }

void DeviceHub::refreshTruth() {
    const GroundTruth* t = truth();
    std::optional<TruthSnapshot> s;
    if (t) {
        s.emplace();
        s->sensorToTracker = t->sensorToTracker();
        s->rcmToTracker = t->rcmToTracker();
        s->tipMm = t->tipInTracker();
        s->baseMm = t->baseInTracker();
        s->joints = t->joints();
        s->stageMatrix = t->stageMatrix();
    }
    std::lock_guard<std::mutex> lock(d->truthMutex);
    d->snapshot = s;
}

std::optional<TruthSnapshot> DeviceHub::truthSnapshot() const {
    std::lock_guard<std::mutex> lock(d->truthMutex);
    return d->snapshot;
}

void DeviceHub::setInsertionGate(std::function<bool()> askOperator) {
    d->gate = std::move(askOperator);
    if (d->robot) d->robot->setInsertionGate(d->gate);
}

void DeviceHub::setPlaybackSpeed(double factor) {
    d->speed = factor;
    d->applySpeed();
}

}  // namespace vrcm
