#include "devices/DeviceState.h"

namespace vrcm {

const char* toString(DeviceState s) {
    switch (s) {
        case DeviceState::Disconnected: return "disconnected";
        case DeviceState::Connected: return "connected";
        case DeviceState::Enabled: return "enabled";
        case DeviceState::Fault: return "fault";
    }
    return "?";
}

const char* toString(DeviceRequest r) {
    switch (r) {
        case DeviceRequest::Connect: return "connect";
        case DeviceRequest::Enable: return "enable";
        case DeviceRequest::Disable: return "disable";
        case DeviceRequest::Disconnect: return "disconnect";
        case DeviceRequest::Fault: return "fault";
        case DeviceRequest::Reset: return "reset";
    }
    return "?";
}

Status refusedRequest(const char* device, DeviceRequest r, DeviceState s) {
    return Status::refused(std::string(device) + ": '" + toString(r) + "' is not valid while " + toString(s));
}

std::optional<DeviceState> nextState(DeviceState s, DeviceRequest r) {
    using S = DeviceState;
    using R = DeviceRequest;
    if (r == R::Fault) return S::Fault;
    switch (s) {
        case S::Disconnected:
            if (r == R::Connect) return S::Connected;
            break;
        case S::Connected:
            if (r == R::Enable) return S::Enabled;
            if (r == R::Disconnect) return S::Disconnected;
            break;
        case S::Enabled:
            if (r == R::Disable) return S::Connected;
            if (r == R::Disconnect) return S::Disconnected;
            break;
        case S::Fault:
            if (r == R::Reset) return S::Disconnected;
            break;
    }
    return std::nullopt;
}

}  // namespace vrcm

#include "devices/Robot.h"
#include "devices/Tracker.h"

namespace vrcm {

const char* toString(ToolStatus s) {
    switch (s) {
        case ToolStatus::Ok: return "OK";
        case ToolStatus::Missing: return "MISSING";
        case ToolStatus::OutOfView: return "OUT_OF_VIEW";
        case ToolStatus::OutOfVolume: return "OUT_OF_VOLUME";
        case ToolStatus::Invalid: return "INVALID";
    }
    return "?";
}

}  // namespace vrcm
