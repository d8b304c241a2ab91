#pragma once
// The Devices module's logic: which tracker and robot the station uses (by URL: the device
// factory, devices/DeviceFactory.h, makes them with the loaded scenario as context),
// connecting and disconnecting them, the playback speed and whether each run restarts the
// simulated world (where the devices offer a simulator), and the devices' status as the panel
// and the status bar show it. Devices that connect without waiting (DeviceSet::
// connectsWithoutWaiting(), e.g. the in-process simulator) connect at once; others on the
// worker (RunController), since that may take up to their timeouts. QtCore only.
#include <QObject>
#include <QString>
#include <string>

#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/PlannerLog.h"
#include "control/core/Error.h"
#include "devices/files/Scenario.h"

namespace vrcm {

class RunController;

// A status as an indicator shows it: a level (its colour) and a short text.
struct DeviceStatus {
    enum class Level { Off, Ok, Warning, Error };
    Level level = Level::Off;
    std::string text;
};

class DevicesLogic : public QObject {
    Q_OBJECT
public:
    DevicesLogic(RunController& jobs, LogSink log, QObject* parent = nullptr);
    ~DevicesLogic() override;

    // The URLs Connect uses ("sim" or igtl://...; see DeviceHub::urlHelp()).
    void setUrls(const std::string& trackerUrl, const std::string& robotUrl);
    const std::string& trackerUrl() const { return trackerUrl_; }
    const std::string& robotUrl() const { return robotUrl_; }
    static std::string urlHelp() { return DeviceHub::urlHelp(); }

    // A new scenario, the factory's context: devices that are made from it (the simulator)
    // are made again and connected; others stay as they are.
    void setScenario(const Scenario& scenario);
    // Makes the devices the URLs name and connects them. Refused without a signal while a job
    // is under way; every other failure is also signalled by connectFailed() (later, for
    // devices that connect on the worker). Success: connected() (at once for devices that
    // connect without waiting, later for the others).
    Status connectDevices();
    // Refused while a job is under way.
    Status disconnectDevices();
    bool isConnected() const { return hub_.connected(); }
    DeviceHub& hub() { return hub_; }
    const DeviceHub& hub() const { return hub_; }

    // Before a run: the insertion question reset (the station builder restarts the world and
    // enables the robot on the worker).
    Status prepareRun();

    void setPlaybackSpeed(double factor);  // 0 = as fast as possible; speedChanged() when it changes
    double playbackSpeed() const { return speed_; }
    void setRestartEachRun(bool on) { restartEachRun_ = on; }
    bool restartEachRun() const { return restartEachRun_; }

    // The last tracker sample's status (nullopt before the first sample) and the robot's state.
    std::optional<DeviceStatus> trackerStatus() const;
    std::optional<DeviceStatus> robotStatus() const;
    // Tracker samples drawn so far (through the monitored tracker).
    long long samplesDrawn() const;
    // On the GUI thread at the display rate: the truth snapshot is read again while no job
    // runs (during a job the worker, the controlling thread, keeps it current).
    void refreshTruth();
    // On the GUI thread at the display rate, while no job runs: the tracker's newest reading
    // (what has arrived, or one sample where the tracker answers only when asked), so that
    // between runs the view draws the needle where the tracker sees it, the Slicer link sends
    // it and the status shows the tool's state; during a job the worker reads the tracker.
    // Only for devices without a ground truth (real ones, vrcm-sim-server --as-hardware):
    // with one the needle is drawn from the truth, and reading a simulator's tracker would
    // move its world's clock. Issue 16 defect 13: nothing read a network tracker between
    // runs, so no needle was drawn until a run started.
    void readTrackerWhileIdle();

  signals:
    void connecting();
    void connected();
    void connectFailed(const QString& why);
    void disconnected();
    void speedChanged(double factor);

private:
    Status connectWith(bool onlyWithoutWaiting);
    void adopt(std::unique_ptr<DeviceSet> set);
    Status fail(const std::string& why);

    RunController& jobs_;
    LogSink log_;
    DeviceHub hub_;
    Scenario scenario_;
    bool haveScenario_ = false;
    std::string trackerUrl_ = "sim", robotUrl_ = "sim";
    double speed_ = 1.0;
    bool restartEachRun_ = true;
};

}  // namespace vrcm
