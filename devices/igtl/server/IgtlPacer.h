#pragma once
// Plays device (simulated) time in wall-clock time for the network servers: an event that
// happens at device time t is released when the wall clock reaches start + t / speed. Both
// servers of one simulated world share one pacer, so the tracker stream and the robot's
// completions keep the simulator's timing. Waits are cancellable.
#include <atomic>
#include <condition_variable>
#include <mutex>

#include "devices/igtl/IgtlSocket.h"

namespace vrcm {

class DevicePacer {
public:
    explicit DevicePacer(double speed = 1.0) : speed_(speed > 0.0 ? speed : 1.0) {}
    // Anchors device time `deviceNowS` (the simulator's clock when serving starts) to the wall
    // clock now; first call only. Unanchored, the first wait anchors at its own device time.
    void anchor(double deviceNowS);
    // Re-anchors unconditionally (a new simulated world whose clock restarts).
    void reanchor(double deviceNowS);
    // Waits until device time t is due; false when cancelled first (cancel() or *flag set).
    bool waitUntil(double deviceTimeS, const std::atomic<bool>* flag = nullptr);
    void cancel();  // wakes every waiter for good (server shutdown)
    double speed() const { return speed_; }

private:
    const double speed_;
    std::mutex mu_;
    std::condition_variable cv_;
    bool anchored_ = false;
    bool cancelled_ = false;
    SteadyClock::time_point wallAtZero_{};
};

}  // namespace vrcm
