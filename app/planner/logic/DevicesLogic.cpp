#include "app/planner/logic/DevicesLogic.h"

#include <memory>

#include "app/planner/logic/RunController.h"
#include "devices/DeviceFactory.h"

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
    // The scenario is the factory's context: devices that connect without waiting (an
    // in-process simulator, built from it) are made again from the new one, at the first
    // scenario too; devices that may keep the station waiting are the user's to (re)connect.
    (void)connectWith(true);
}

Status DevicesLogic::fail(const std::string& why) {
    if (log_) log_(LogLevel::Error, "Cannot connect: " + why);
    emit connectFailed(QString::fromStdString(why));
    return Status::failure(ErrorKind::Network, why);
}

Status DevicesLogic::connectDevices() { return connectWith(false); }

Status DevicesLogic::connectWith(bool onlyWithoutWaiting) {
    if (jobs_.busy()) return Status::refused("busy");
    DeviceContext context;
    if (haveScenario_) context.scenario = scenario_;
    Result<std::unique_ptr<DeviceSet>> made = makeDevices(trackerUrl_, robotUrl_, context);
    if (!made) return onlyWithoutWaiting ? made.status() : fail(made.message());
    // Shared only to cross to the worker and back; the hub then owns the set.
    auto set = std::make_shared<std::unique_ptr<DeviceSet>>(std::move(made).value());
    const bool atOnce = (*set)->connectsWithoutWaiting();
    if (onlyWithoutWaiting && !atOnce) return Status::refused("these devices connect when asked to");
    hub_.disconnect();
    if (atOnce) {
        if (const Status s = DeviceHub::connect(**set); !s) return fail(s.message());
        adopt(std::move(*set));
        return {};
    }
    emit connecting();
    if (log_) log_(LogLevel::Info, "Connecting to " + trackerUrl_ + " and " + robotUrl_ + "...");
    jobs_.startBackground(
        [this, set]() -> std::function<void()> {
            const Status s = DeviceHub::connect(**set);
            if (!s) return [this, s] { (void)fail(s.message()); };
            return [this, set] { adopt(std::move(*set)); };
        },
        nullptr);
    return {};
}

void DevicesLogic::adopt(std::unique_ptr<DeviceSet> set) {
    hub_.adopt(std::move(set));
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

Status DevicesLogic::prepareRun() {
    GuardedRobot* robot = hub_.robot();
    if (!robot) return Status::refused("devices not connected (Devices: Connect)");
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
    const MonitoredTracker* t = hub_.tracker();
    return t ? t->samples() : 0;
}

void DevicesLogic::refreshTruth() {
    if (!jobs_.busy()) hub_.refreshTruth();
}

void DevicesLogic::readTrackerWhileIdle() {
    MonitoredTracker* t = hub_.tracker();
    if (jobs_.busy() || !t || hub_.truth()) return;
    // Queued samples (a streaming tracker) up to the present: each was received before this
    // call; the first one received after it (a polled tracker's answer) or none ends it.
    const double started = monotonicNowS();
    for (int i = 0; i < 10000; ++i) {
        const std::optional<TrackerSample> s = t->nextSample(0.0);
        if (!s || !(s->receivedAtS < started)) break;
    }
}

}  // namespace vrcm
