#include "app/planner/logic/DeviceHub.h"

#include "devices/DeviceUrl.h"
#include "devices/sim/SimulatedWorld.h"

#include <stdexcept>

namespace vrcm {

// ---- MonitoredTracker -------------------------------------------------------------------

std::optional<TrackerSample> MonitoredTracker::nextSample(double timeoutS) {
    std::optional<TrackerSample> s = inner_.nextSample(timeoutS);
    if (s) {
        ++samples_;
        if (s->status == ToolStatus::Ok) ++okSamples_;
        std::lock_guard<std::mutex> lock(mutex_);
        last_ = s;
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
    return r;
}

MotionResult GuardedRobot::moveStage(const Vector3d& dqMm) {
    ++started_;
    return count(inner_.moveStage(dqMm));
}

MotionResult GuardedRobot::rotate(double dAlphaDeg, double dBetaDeg) {
    ++started_;
    return count(inner_.rotate(dAlphaDeg, dBetaDeg));
}

MotionResult GuardedRobot::insert(double dDepthMm) {
    if (gate_ && !confirmedThisRun_) {
        if (!gate_()) {
            MotionResult r;
            r.outcome = MotionOutcome::Stopped;
            r.reason = "insertion declined by the operator";
            return r;
        }
        confirmedThisRun_ = true;
    }
    ++started_;
    return count(inner_.insert(dDepthMm));
}

void GuardedRobot::stop() {
    inner_.stop();
    answerInsertion(false);
}

void GuardedRobot::setInsertionGate(std::function<bool()> askOperator) { gate_ = std::move(askOperator); }

void GuardedRobot::newRun() {
    confirmedThisRun_ = false;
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
    std::unique_ptr<SimulatedWorld> world;
    std::unique_ptr<Tracker> ownedTracker;
    std::unique_ptr<Robot> ownedRobot;
    std::unique_ptr<MonitoredTracker> tracker;
    std::unique_ptr<GuardedRobot> robot;
    std::function<bool()> gate;
    double speed = 0.0;
    std::string description;
    std::string trackerUrl, robotUrl;

    void applySpeed() {
        if (world) world->clock().setRealTimePacing(speed > 0.0, speed > 0.0 ? speed : 1.0);
    }
};

DeviceHub::DeviceHub() : d(std::make_unique<Impl>()) {}
DeviceHub::~DeviceHub() { disconnect(); }

bool DeviceHub::isSimulatorUrl(const std::string& url) { return url.empty() || url == "sim" || url == "sim://"; }

std::string DeviceHub::urlHelp() {
    return "sim: the loaded scenario's simulated tracker and robot.\n"
           "igtl://HOST[:PORT][/TOOL][?mode=stream|poll&rate=HZ&validity=N&timeout=S]: an OpenIGTLink tracker "
           "(port 18944, tool NeedleToTracker by default)\n"
           "igtl://HOST[:PORT][?ack_timeout=S&result_timeout=S&timeout=S]: a robot speaking the vrcm robot "
           "protocol (port 18946 by default)";
}

std::string DeviceHub::connect(const std::string& trackerUrl, const std::string& robotUrl, const Scenario& scenario) {
    disconnect();
    if (!isSimulatorUrl(trackerUrl) || !isSimulatorUrl(robotUrl))
        return isSimulatorUrl(trackerUrl) != isSimulatorUrl(robotUrl)
                   ? "the tracker and the robot must both be sim, or both igtl:// devices"
                   : "network devices are opened with openNetworkDevices()";
    d->trackerUrl = "sim";
    d->robotUrl = "sim";
    return restartSimulation(scenario);
}

NetworkDevices DeviceHub::openNetworkDevices(const std::string& trackerUrl, const std::string& robotUrl) {
    if (isSimulatorUrl(trackerUrl) || isSimulatorUrl(robotUrl))
        throw std::runtime_error("the tracker and the robot must both be sim, or both igtl:// devices");
    NetworkDevices n;
    n.tracker = makeTracker(parseTrackerUrl(trackerUrl));  // throws DeviceUrlError naming the URL
    n.robot = makeRobot(parseRobotUrl(robotUrl));
    if (DeviceAnswer a = n.tracker->request(DeviceRequest::Connect); !a.ok)
        throw std::runtime_error("tracker " + trackerUrl + ": " + a.reason);
    if (DeviceAnswer a = n.robot->request(DeviceRequest::Connect); !a.ok) {
        n.tracker->request(DeviceRequest::Disconnect);
        throw std::runtime_error("robot " + robotUrl + ": " + a.reason);
    }
    if (DeviceAnswer a = n.robot->request(DeviceRequest::Enable); !a.ok) {
        n.robot->request(DeviceRequest::Disconnect);
        n.tracker->request(DeviceRequest::Disconnect);
        throw std::runtime_error("robot " + robotUrl + ": cannot enable: " + a.reason);
    }
    n.description = "OpenIGTLink: tracker " + trackerUrl + ", robot " + robotUrl;
    return n;
}

void DeviceHub::adopt(NetworkDevices devices) {
    disconnect();
    d->ownedTracker = std::move(devices.tracker);
    d->ownedRobot = std::move(devices.robot);
    d->tracker = std::make_unique<MonitoredTracker>(*d->ownedTracker);
    d->robot = std::make_unique<GuardedRobot>(*d->ownedRobot);
    d->robot->setInsertionGate(d->gate);
    d->description = devices.description;
    d->trackerUrl.clear();
    d->robotUrl.clear();
}

std::string DeviceHub::restartSimulation(const Scenario& scenario) {
    if (d->trackerUrl != "sim" || d->robotUrl != "sim") return {};
    d->robot.reset();
    d->tracker.reset();
    d->world.reset();
    try {
        d->world = std::make_unique<SimulatedWorld>(scenario);
        d->world->connectAndEnable();
    } catch (const std::exception& e) {
        d->world.reset();
        return std::string("cannot start the simulation: ") + e.what();
    }
    d->tracker = std::make_unique<MonitoredTracker>(d->world->tracker());
    d->robot = std::make_unique<GuardedRobot>(d->world->robot());
    d->robot->setInsertionGate(d->gate);
    d->applySpeed();
    d->description = "simulated (" + scenario.name + ", tracker " + scenario.tracker.preset + ")";
    return {};
}

void DeviceHub::disconnect() {
    if (d->robot) {
        d->robot->stop();
        d->robot->request(DeviceRequest::Disable);
        d->robot->request(DeviceRequest::Disconnect);
    }
    if (d->tracker) d->tracker->request(DeviceRequest::Disconnect);
    d->robot.reset();
    d->tracker.reset();
    d->ownedRobot.reset();
    d->ownedTracker.reset();
    d->world.reset();
    d->description.clear();
}

bool DeviceHub::connected() const { return d->tracker && d->robot; }
MonitoredTracker* DeviceHub::tracker() const { return d->tracker.get(); }
GuardedRobot* DeviceHub::robot() const { return d->robot.get(); }
SimulatedWorld* DeviceHub::world() const { return d->world.get(); }
const GroundTruth* DeviceHub::truth() const { return d->world.get(); }
const Clock* DeviceHub::clock() const { return d->world ? &d->world->clock() : nullptr; }
bool DeviceHub::simulated() const { return d->world != nullptr; }
std::string DeviceHub::description() const { return d->description; }

void DeviceHub::setInsertionGate(std::function<bool()> askOperator) {
    d->gate = std::move(askOperator);
    if (d->robot) d->robot->setInsertionGate(d->gate);
}

void DeviceHub::setPlaybackSpeed(double factor) {
    d->speed = factor;
    d->applySpeed();
}

}  // namespace vrcm
