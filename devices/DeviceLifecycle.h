#pragma once
// The one lifecycle base of the devices (the table in devices/DeviceState.h, applied here and
// nowhere else): SimulatedTracker, SimulatedRobot, IgtlTrackerClient and IgtlRobotClient
// derive from LifecycleDevice<Tracker> or LifecycleDevice<Robot> and write only what a valid
// request does (onRequest). request():
//   - looks the request up in the (state, request) table; an invalid one is answered
//     Refused with one wording, "robot: 'enable' is not valid while disconnected", and
//     nothing is done (IGSTK: answered, ignored, never acted upon). Refused may be retried
//     once the state allows it;
//   - otherwise runs onRequest(request, from, to): its failure is returned as it is
//     (Network when a connection cannot be made, Refused when the device declines, Fault...);
//   - on success moves the state from `from` to `to`, unless the device changed state meanwhile
//     on its own (a fault seen by a reader thread, a stop): then that change stands and the
//     request fails with it.
// A fault is not a refusal: a device that fails (a lost link, a timeout, a protocol violation,
// a robot reporting one) enters Fault with the reason (enterFault), refuses every motion with it
// until Reset, and fault() tells it (kinds Fault, Network, Protocol; ros2_control's ERROR as
// opposed to its retryable FAILURE).
// Threads: state() and fault() from any thread; requests are serialised; the state may be
// changed from any thread with changeState()/enterFault() (a stop, a reader thread).
#include <atomic>
#include <mutex>
#include <string>

#include "control/core/Error.h"
#include "control/core/Motion.h"
#include "devices/DeviceState.h"

namespace vrcm {

template <class Interface>
class LifecycleDevice : public Interface {
public:
    DeviceState state() const final { return state_.load(); }

    Status request(DeviceRequest r) final {
        std::lock_guard<std::mutex> lk(requestMu_);
        const DeviceState from = state_.load();
        const std::optional<DeviceState> to = nextState(from, r);
        if (!to) return refusedRequest(device_, r, from);
        if (Status s = onRequest(r, from, *to); !s) return s;
        DeviceState now = from;
        if (!state_.compare_exchange_strong(now, *to) && now != *to) {
            if (now == DeviceState::Fault) return fault();
            return Status::refused(std::string(device_) + ": '" + toString(r) + "' was overtaken: the " +
                                   device_ + " is " + toString(now) + " now");
        }
        if (*to == DeviceState::Fault) {
            enterFault(ErrorKind::Fault, "");  // requested: no reason of its own
        } else if (*to == DeviceState::Disconnected) {
            std::lock_guard<std::mutex> f(faultMu_);
            fault_.reset();
        }
        return {};
    }

    // Why the device is in Fault: ok when it is not. "robot is in fault" (requested) or
    // "robot is in fault: REASON", of the kind the failure was.
    Status fault() const {
        if (state_.load() != DeviceState::Fault) return {};
        std::lock_guard<std::mutex> f(faultMu_);
        const std::string why = fault_ && !fault_->message.empty() ? ": " + fault_->message : std::string();
        return Status::failure(fault_ ? fault_->kind : ErrorKind::Fault, std::string(device_) + " is in fault" + why);
    }

protected:
    explicit LifecycleDevice(const char* device) : device_(device) {}

    // What a valid request does, before the state moves from `from` to `to`. The device may
    // set the state itself meanwhile (e.g. Connected during a handshake).
    virtual Status onRequest(DeviceRequest r, DeviceState from, DeviceState to) = 0;

    // A change the device sees itself; true when the state was `from`.
    bool changeState(DeviceState from, DeviceState to) { return state_.compare_exchange_strong(from, to); }
    void setState(DeviceState s) { state_.store(s); }
    // Enters Fault; the first reason since the last reset is kept unless `replace` (a cause
    // found after a consequence was recorded).
    void enterFault(ErrorKind kind, const std::string& why, bool replace = false) {
        {
            std::lock_guard<std::mutex> f(faultMu_);
            if (replace || !fault_ || state_.load() != DeviceState::Fault) fault_ = Error{kind, oneLine(why)};
        }
        state_.store(DeviceState::Fault);
    }
    // The fault's own reason and kind, without "robot is in fault: " (empty when none).
    Error faultReason() const {
        std::lock_guard<std::mutex> f(faultMu_);
        return fault_ ? *fault_ : Error{ErrorKind::Fault, ""};
    }
    // The refusal of a motion in the present state (meaningful when not Enabled): RefusedFault
    // with fault()'s text, or RefusedNotEnabled "robot is not enabled (connected)".
    MotionResult refusedMotion(double nowS) const {
        MotionResult m;
        m.completedAtS = nowS;
        const DeviceState s = state_.load();
        if (s == DeviceState::Fault) {
            m.outcome = MotionOutcome::RefusedFault;
            m.reason = fault().message();
        } else {
            m.outcome = MotionOutcome::RefusedNotEnabled;
            m.reason = std::string(device_) + " is not enabled (" + toString(s) + ")";
        }
        return m;
    }
    const char* device() const { return device_; }

private:
    const char* device_;
    std::atomic<DeviceState> state_{DeviceState::Disconnected};
    std::mutex requestMu_;
    mutable std::mutex faultMu_;
    std::optional<Error> fault_;
};

}  // namespace vrcm
