#include "app/planner/Diagnostics.h"

#include <sys/resource.h>

#include <algorithm>

#include "control/core/Text.h"

namespace vrcm {

DiagnosticsMonitor::DiagnosticsMonitor(Source source, QObject* parent)
    : QObject(parent), src_(std::move(source)) {
    wall_.start();
    lastCpuS_ = processCpuS();
    lastRenders_ = src_.renders ? src_.renders() : 0;
    lastRenderMs_ = src_.renderMsTotal ? src_.renderMsTotal() : 0.0;
    timer_.setInterval(1000);
    connect(&timer_, &QTimer::timeout, this, [this] { sample(); });
    timer_.start();
}

double DiagnosticsMonitor::processCpuS() {
    rusage u{};
    if (getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
    return u.ru_utime.tv_sec + u.ru_utime.tv_usec / 1e6 + u.ru_stime.tv_sec +
           u.ru_stime.tv_usec / 1e6;
}

void DiagnosticsMonitor::noteTick(double ms) {
    ++pendingTicks_;
    pendingTickMs_ += ms;
    pendingTickMsMax_ = std::max(pendingTickMsMax_, ms);
}

void DiagnosticsMonitor::sample() {
    const double wallS = wall_.nsecsElapsed() / 1e9, cpuS = processCpuS();
    const long long renders = src_.renders ? src_.renders() : 0;
    const double renderMs = src_.renderMsTotal ? src_.renderMsTotal() : 0.0;
    const double dWall = wallS - lastWallS_;
    if (dWall <= 0.0) return;
    // The second just past counts as busy when a job is under way now (a job that started or
    // ended within it is split no finer).
    Totals& t = src_.busy && src_.busy() ? busy_ : idle_;
    t.wallS += dWall;
    t.cpuS += cpuS - lastCpuS_;
    t.renders += renders - lastRenders_;
    t.renderMs += renderMs - lastRenderMs_;
    t.ticks += pendingTicks_;
    t.tickMs += pendingTickMs_;
    t.tickMsMax = std::max(t.tickMsMax, pendingTickMsMax_);
    lastCpuPercent_ = 100.0 * (cpuS - lastCpuS_) / dWall;
    lastRendersPerS_ = (renders - lastRenders_) / dWall;
    lastWallS_ = wallS;
    lastCpuS_ = cpuS;
    lastRenders_ = renders;
    lastRenderMs_ = renderMs;
    pendingTicks_ = 0;
    pendingTickMs_ = pendingTickMsMax_ = 0.0;
    emit updated();
}

std::string DiagnosticsMonitor::report() const {
    const auto line = [](const char* name, const Totals& t) {
        if (t.wallS <= 0.0) return std::string(name) + ": not seen yet\n";
        const double mean = t.renders > 0 ? t.renderMs / t.renders : 0.0;
        const double tickMean = t.ticks > 0 ? t.tickMs / t.ticks : 0.0;
        return std::string(name) + ": " + fixed(t.wallS, 0) + " s, CPU " +
               fixed(100.0 * t.cpuS / t.wallS, 1) + " % of a core, 3D renders " +
               fixed(t.renders / t.wallS, 1) + " /s (mean " + fixed(mean, 1) +
               " ms), display ticks " + fixed(t.ticks / t.wallS, 1) + " /s (mean " +
               fixed(tickMean, 2) + " ms, max " + fixed(t.tickMsMax, 1) + " ms)\n";
    };
    const double maxRender = src_.renderMsMax ? src_.renderMsMax() : 0.0;
    return "now: CPU " + fixed(lastCpuPercent_, 1) + " % of a core, " + fixed(lastRendersPerS_, 1) +
           " 3D renders/s\n" + line("idle", idle_) + line("busy (run or calibration)", busy_) +
           "longest 3D render: " + fixed(maxRender, 1) + " ms\n";
}

}  // namespace vrcm
