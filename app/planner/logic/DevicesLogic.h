#pragma once
// The Devices module's logic: which tracker and robot the station uses (by URL, see
// DeviceHub.h), connecting and disconnecting them, the simulation's playback speed and
// whether each run restarts the simulated world, and the devices' status as the panel and the
// status bar show it. Connecting the simulator is immediate; network devices connect on the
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

    // A new scenario: the simulator's devices (when the URLs name it) are rebuilt from it and
    // connected.
    void setScenario(const Scenario& scenario);
    // Connects the devices the URLs name. Refused without a signal while a job is under way;
    // every other failure is also signalled by connectFailed() (for network devices only
    // there, later). Success: connected() (at once for the simulator, later for the network).
    Status connectDevices();
    // Refused while a job is under way.
    Status disconnectDevices();
    bool isConnected() const { return hub_.connected(); }
    bool isSimulated() const { return hub_.simulated(); }
    DeviceHub& hub() { return hub_; }
    const DeviceHub& hub() const { return hub_; }

    // Before a run: the simulated world restarted at the scenario's start (when asked), the
    // robot enabled, the insertion question reset.
    Status prepareRun(const Scenario& scenario);

    void setPlaybackSpeed(double factor);  // 0 = as fast as possible; speedChanged() when it changes
    double playbackSpeed() const { return speed_; }
    void setRestartEachRun(bool on) { restartEachRun_ = on; }
    bool restartEachRun() const { return restartEachRun_; }

    // The last tracker sample's status (nullopt before the first sample) and the robot's state.
    std::optional<DeviceStatus> trackerStatus() const;
    std::optional<DeviceStatus> robotStatus() const;
    // Tracker samples drawn so far (the simulated world's, or the tracker's).
    long long samplesDrawn() const;

signals:
    void connecting();
    void connected();
    void connectFailed(const QString& why);
    void disconnected();
    void speedChanged(double factor);

private:
    void onConnected();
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
