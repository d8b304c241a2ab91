#pragma once
// Device time. Every timestamp a device reports (TrackerSample::acquiredAtS,
// MotionResult::completedAtS) is on its Clock, in seconds. The simulator runs on a SimClock:
// simulated time advances only when something takes time (a robot motion takes
// robot.step_time_s; Tracker::nextSample advances to the delivery time of the next sample),
// so runs are reproducible and independent of the machine's speed. Real-time pacing (sleeping
// so that simulated time follows wall time) is optional and off by default.
//
// Devices without a shared Clock (a PLUS tracker, a real robot) each stamp on their own clock.
// The run session then decides on one time base, this machine's monotonic clock
// (monotonicNowS): a sample is stamped on arrival (TrackerSample::receivedAtS) and the
// tracker's offset is estimated from those stamps (issue 12, defect 5).
#include <atomic>
#include <chrono>
#include <functional>

namespace vrcm {

// This machine's monotonic clock in seconds (steady_clock; the epoch is arbitrary).
inline double monotonicNowS() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

class Clock {
public:
    virtual ~Clock() = default;
    virtual double nowS() const = 0;
};

// Simulated time. nowS() is safe from any thread; advancing is done by the simulator's
// devices (one controlling thread).
class SimClock : public Clock {
public:
    SimClock() = default;
    double nowS() const override { return now_.load(std::memory_order_acquire); }

    // Moves simulated time forward to tS (never backward). With pacing on, sleeps until wall
    // time has caught up (speed times faster than real time), checking `abort` every few
    // milliseconds; if it returns true, time stops where wall time had got to. Returns the
    // simulated time reached.
    double advanceTo(double tS, const std::function<bool()>& abort = {});
    double advanceBy(double dtS, const std::function<bool()>& abort = {}) {
        return advanceTo(nowS() + dtS, abort);
    }

    // Real-time pacing: off by default (the default path never sleeps). speed > 0.
    void setRealTimePacing(bool on, double speed = 1.0);
    bool realTimePacing() const { return pacing_; }

private:
    std::atomic<double> now_{0.0};
    bool pacing_ = false;
    double speed_ = 1.0;
    double wallAnchorS_ = 0.0;  // steady-clock seconds at which pacing started
    double simAnchorS_ = 0.0;   // simulated time at that moment
};

}  // namespace vrcm
