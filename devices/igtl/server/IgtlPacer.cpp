#include "devices/igtl/server/IgtlPacer.h"

#include <chrono>

namespace vrcm {

void DevicePacer::anchor(double deviceNowS) {
    std::lock_guard<std::mutex> lk(mu_);
    if (anchored_) return;
    anchored_ = true;
    wallAtZero_ = SteadyClock::now() - std::chrono::duration_cast<SteadyClock::duration>(
                                           std::chrono::duration<double>(deviceNowS / speed_));
}

void DevicePacer::reanchor(double deviceNowS) {
    std::lock_guard<std::mutex> lk(mu_);
    anchored_ = true;
    wallAtZero_ = SteadyClock::now() - std::chrono::duration_cast<SteadyClock::duration>(
                                           std::chrono::duration<double>(deviceNowS / speed_));
    cv_.notify_all();
}

bool DevicePacer::waitUntil(double deviceTimeS, const std::atomic<bool>* flag) {
    std::unique_lock<std::mutex> lk(mu_);
    if (!anchored_) {
        anchored_ = true;
        wallAtZero_ = SteadyClock::now() - std::chrono::duration_cast<SteadyClock::duration>(
                                               std::chrono::duration<double>(deviceTimeS / speed_));
    }
    const auto due = wallAtZero_ + std::chrono::duration_cast<SteadyClock::duration>(
                                       std::chrono::duration<double>(deviceTimeS / speed_));
    while (!cancelled_ && !(flag && flag->load())) {
        if (SteadyClock::now() >= due) return true;
        // Short slices so a raised flag (which has no condition variable) is seen quickly.
        cv_.wait_until(lk, std::min(due, SteadyClock::now() + std::chrono::milliseconds(20)));
    }
    return false;
}

void DevicePacer::cancel() {
    std::lock_guard<std::mutex> lk(mu_);
    cancelled_ = true;
    cv_.notify_all();
}

}  // namespace vrcm
