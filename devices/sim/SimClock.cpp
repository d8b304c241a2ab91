#include <algorithm>
#include <chrono>
#include <thread>

#include "devices/Clock.h"

namespace vrcm {

namespace {
double wallNowS() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void SimClock::setRealTimePacing(bool on, double speed) {
    pacing_ = on;
    speed_ = speed > 0 ? speed : 1.0;
    wallAnchorS_ = wallNowS();
    simAnchorS_ = nowS();
}

double SimClock::advanceTo(double tS, const std::function<bool()>& abort) {
    const double start = nowS();
    if (!(tS > start)) return start;
    if (pacing_) {
        for (;;) {
            const double simByWall = simAnchorS_ + (wallNowS() - wallAnchorS_) * speed_;
            if (simByWall >= tS) break;
            // Simulated time follows wall time while it waits, so other threads see it move.
            if (simByWall > nowS()) now_.store(simByWall, std::memory_order_release);
            if (abort && abort()) {
                const double reached = std::clamp(simByWall, start, tS);
                now_.store(reached, std::memory_order_release);
                return reached;
            }
            const double waitS = std::min(0.005, (tS - simByWall) / speed_);
            std::this_thread::sleep_for(std::chrono::duration<double>(waitS));
        }
    }
    now_.store(tS, std::memory_order_release);
    return tS;
}

}  // namespace vrcm
