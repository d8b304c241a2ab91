#include "devices/DeviceSet.h"

namespace vrcm {

namespace {
// The device's own answer, of its own kind, prefixed with what and where.
Status answered(const Status& s, const std::string& what) {
    if (s) return {};
    return Status::failure(s.kind(), what + ": " + s.message());
}
}  // namespace

Status DeviceSet::connectRobot() {
    if (robot().state() != DeviceState::Disconnected) return {};
    Status s = answered(robot().request(DeviceRequest::Connect), "robot " + robotUrl_);
    if (!s) return s;
    s = robotConnected();
    if (!s) (void)robot().request(DeviceRequest::Disconnect);
    return s;
}

Status DeviceSet::connectTracker() {
    if (tracker().state() != DeviceState::Disconnected) return {};
    return answered(tracker().request(DeviceRequest::Connect), "tracker " + trackerUrl_);
}

Status DeviceSet::enableRobot() {
    if (Status s = connectRobot(); !s) return s;
    if (robot().state() == DeviceState::Enabled) return {};
    return answered(robot().request(DeviceRequest::Enable), "robot " + robotUrl_ + ": cannot enable");
}

void DeviceSet::disconnect() {
    (void)tracker().request(DeviceRequest::Disconnect);
    (void)robot().request(DeviceRequest::Disconnect);
}

}  // namespace vrcm
