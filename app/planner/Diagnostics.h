#pragma once
// What the station costs while it works (issue 16, defect 9: an idle window used to repaint at
// 31 fps and take 45 % of a core): the process's CPU time, the 3D view's renders and their
// time, the display ticks and their time, split into idle (no job) and busy (a run or a
// calibration under way), sampled once a second on the GUI thread. Help > Diagnostics shows
// it live; `vrcm-planner --profile` prints it on stderr at exit. Figures, never assertions:
// the machine it runs on decides them.
#include <QElapsedTimer>
#include <QObject>
#include <QTimer>
#include <functional>
#include <string>

namespace vrcm {

class DiagnosticsMonitor : public QObject {
    Q_OBJECT
  public:
    struct Source {
        std::function<bool()> busy;             // a run or a calibration under way
        std::function<long long()> renders;     // the 3D view's renders so far
        std::function<double()> renderMsTotal;  // their time so far
        std::function<double()> renderMsMax;
    };
    explicit DiagnosticsMonitor(Source source, QObject* parent = nullptr);

    // A display tick took `ms` (the main window's timer: progress, needle, status).
    void noteTick(double ms);

    struct Totals {
        double wallS = 0.0, cpuS = 0.0;
        long long renders = 0, ticks = 0;
        double renderMs = 0.0, tickMs = 0.0, tickMsMax = 0.0;
    };
    const Totals& idle() const { return idle_; }
    const Totals& busy() const { return busy_; }
    // The last second's CPU use (percent of one core) and renders.
    double lastCpuPercent() const { return lastCpuPercent_; }
    double lastRendersPerS() const { return lastRendersPerS_; }

    // Plain text, one line a figure (what the dialog shows and --profile prints).
    std::string report() const;
    // The process's CPU time (user + system), seconds.
    static double processCpuS();

  signals:
    void updated();

  private:
    void sample();

    Source src_;
    QTimer timer_;
    QElapsedTimer wall_;
    double lastWallS_ = 0.0, lastCpuS_ = 0.0, lastRenderMs_ = 0.0;
    long long lastRenders_ = 0;
    double pendingTickMs_ = 0.0, pendingTickMsMax_ = 0.0;
    long long pendingTicks_ = 0;
    Totals idle_, busy_;
    double lastCpuPercent_ = 0.0, lastRendersPerS_ = 0.0;
};

}  // namespace vrcm
