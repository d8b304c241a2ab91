#include "app/planner/logic/DevicesLogic.h"

#include <memory>

#include "app/planner/logic/RunController.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm {

DevicesLogic::DevicesLogic(RunController& jobs, LogSink log, QObject* parent)
    : QObject(parent), jobs_(jobs), log_(std::move(log)) {}

DevicesLogic::~DevicesLogic() = default;

void DevicesLogic::setUrls(const std::string& trackerUrl, const std::string& robotUrl) {
    trackerUrl_ = trackerUrl;
    robotUrl_ = robotUrl;
}

void DevicesLogic::setScenario(const Scenario& scenario) {
    scenario_ = scenario;
    haveScenario_ = true;
    // Reconnect simulated devices to the new world (or connect them the first time).
    if (DeviceHub::isSimulatorUrl(trackerUrl_)) (void)connectDevices();
}

Status DevicesLogic::fail(const std::string& why) {
    if (log_) log_(LogLevel::Error, "Cannot connect: " + why);
    emit connectFailed(QString::fromStdString(why));
    return Status::failure(ErrorKind::Network, why);
}

Status DevicesLogic::connectDevices() {
    if (jobs_.busy()) return Status::refused("busy");
    if (!haveScenario_) return fail("no scenario loaded");
    const bool simTracker = DeviceHub::isSimulatorUrl(trackerUrl_), simRobot = DeviceHub::isSimulatorUrl(robotUrl_);
    if (simTracker && simRobot) {
        const std::string err = hub_.connect(trackerUrl_, robotUrl_, scenario_);
        if (!err.empty()) return fail(err);
        onConnected();
        return {};
    }
    if (simTracker != simRobot) return fail("the tracker and the robot must both be sim, or both igtl:// devices");
    // Network devices: connecting may take up to their timeouts, so it runs off the GUI thread.
    hub_.disconnect();
    emit connecting();
    if (log_) log_(LogLevel::Info, "Connecting to " + trackerUrl_ + " and " + robotUrl_ + "...");
    const std::string trackerUrl = trackerUrl_, robotUrl = robotUrl_;
    jobs_.startBackground(
        [this, trackerUrl, robotUrl]() -> std::function<void()> {
            try {
                auto opened = std::make_shared<NetworkDevices>(DeviceHub::openNetworkDevices(trackerUrl, robotUrl));
                return [this, opened] {
                    hub_.adopt(std::move(*opened));
                    onConnected();
                };
            } catch (const std::exception& e) {
                const std::string why = e.what();
                return [this, why] { (void)fail(why); };
            }
        },
        nullptr);
    return {};
}

void DevicesLogic::onConnected() {
    hub_.setPlaybackSpeed(speed_);
    if (log_) log_(LogLevel::Info, "Connected: " + hub_.description());
    emit connected();
}

Status DevicesLogic::disconnectDevices() {
    if (jobs_.busy()) return Status::refused("a run or calibration is under way");
    hub_.disconnect();
    if (log_) log_(LogLevel::Info, "Devices disconnected.");
    emit disconnected();
    return {};
}

Status DevicesLogic::prepareRun(const Scenario& scenario) {
    // A fresh simulated world for each run, as `vrcm run` has, unless told otherwise.
    if (hub_.simulated() && restartEachRun_) {
        const std::string err = hub_.restartSimulation(scenario);
        if (!err.empty()) return Status::fault(err);
        hub_.setPlaybackSpeed(speed_);
    }
    GuardedRobot* robot = hub_.robot();
    if (!robot) return Status::refused("devices not connected (Devices: Connect)");
    if (robot->state() == DeviceState::Connected) (void)robot->request(DeviceRequest::Enable);
    robot->newRun();
    return {};
}

void DevicesLogic::setPlaybackSpeed(double factor) {
    const bool changed = factor != speed_;
    speed_ = factor;
    hub_.setPlaybackSpeed(factor);
    if (changed) emit speedChanged(factor);
}

std::optional<DeviceStatus> DevicesLogic::trackerStatus() const {
    const MonitoredTracker* t = hub_.tracker();
    if (!t) return std::nullopt;
    const std::optional<TrackerSample> s = t->lastSample();
    if (!s) return std::nullopt;
    if (s->status == ToolStatus::Ok) return DeviceStatus{DeviceStatus::Level::Ok, "OK"};
    if (s->status == ToolStatus::OutOfView) return DeviceStatus{DeviceStatus::Level::Warning, "out of view"};
    return DeviceStatus{DeviceStatus::Level::Error, toString(s->status)};
}

std::optional<DeviceStatus> DevicesLogic::robotStatus() const {
    const GuardedRobot* r = hub_.robot();
    if (!r) return std::nullopt;
    const DeviceState st = r->state();
    const DeviceStatus::Level level = st == DeviceState::Enabled ? DeviceStatus::Level::Ok
                                      : st == DeviceState::Fault ? DeviceStatus::Level::Error
                                                                 : DeviceStatus::Level::Warning;
    return DeviceStatus{level, toString(st)};
}

long long DevicesLogic::samplesDrawn() const {
    if (const SimulatedWorld* w = hub_.world()) return w->samplesDrawn();
    if (const MonitoredTracker* t = hub_.tracker()) return t->samples();
    return 0;
}

}  // namespace vrcm
