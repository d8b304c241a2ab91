#include "devices/DeviceSet.h"

namespace vrcm {

namespace {
Status answered(const DeviceAnswer& a, ErrorKind kind, const std::string& what) {
    if (a.ok) return {};
    return Status::failure(kind, what + ": " + a.reason);
}
}  // namespace

Status DeviceSet::connectRobot() {
    if (robot().state() != DeviceState::Disconnected) return {};
    Status s = answered(robot().request(DeviceRequest::Connect), ErrorKind::Network, "robot " + robotUrl_);
    if (!s) return s;
    s = robotConnected();
    if (!s) robot().request(DeviceRequest::Disconnect);
    return s;
}

Status DeviceSet::connectTracker() {
    if (tracker().state() != DeviceState::Disconnected) return {};
    return answered(tracker().request(DeviceRequest::Connect), ErrorKind::Network, "tracker " + trackerUrl_);
}

Status DeviceSet::enableRobot() {
    if (Status s = connectRobot(); !s) return s;
    if (robot().state() == DeviceState::Enabled) return {};
    return answered(robot().request(DeviceRequest::Enable), ErrorKind::Refused,
                    "robot " + robotUrl_ + ": cannot enable");
}

void DeviceSet::disconnect() {
    tracker().request(DeviceRequest::Disconnect);
    robot().request(DeviceRequest::Disconnect);
}

}  // namespace vrcm
