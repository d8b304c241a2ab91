#pragma once
// The Devices section: which scenario (the simulated world and its plan) is loaded, which
// tracker and robot to use (by URL: sim for the scenario's simulator; other schemes as the
// application supports them, e.g. igtl://host:port/Tool), connecting them, their status, and
// the simulation's playback speed. It only collects choices and shows states.
#include <QWidget>
#include <memory>

#include "widgets/common/StatusIndicator.h"

class QComboBox;
class QLineEdit;
class QPushButton;

namespace vrcm {

class DevicesPanel : public QWidget {
    Q_OBJECT
public:
    explicit DevicesPanel(QWidget* parent = nullptr);
    ~DevicesPanel() override;

    void setScenarioNames(const QStringList& names);
    // Shows the loaded scenario (its name selected in the list when it is a built-in one).
    void setCurrentScenario(const QString& name, const QString& description);
    void setTrackerStatus(StatusIndicator::Level level, const QString& text);
    void setRobotStatus(StatusIndicator::Level level, const QString& text);
    void setConnected(bool connected);
    // Turned off while a run or calibration goes on.
    void setEditingEnabled(bool enabled);
    // What the URL fields accept, shown as their tooltip.
    void setUrlHelp(const QString& help);
    QString trackerUrl() const;
    QString robotUrl() const;
    void setUrls(const QString& tracker, const QString& robot);
    // Playback speed of the simulation: a factor over real time, 0 = as fast as possible.
    double speed() const;
    void setSpeed(double factor);
    // Simulation: rebuild the simulated world at the scenario's start before every run.
    bool restartEachRun() const;
    void setRestartEachRun(bool on);
    StatusIndicator* trackerIndicator() const;
    StatusIndicator* robotIndicator() const;

signals:
    void scenarioSelected(const QString& name);
    void openScenarioRequested();
    void exportScenarioRequested();
    void connectRequested(const QString& trackerUrl, const QString& robotUrl);
    // Either URL field changed (typed or set).
    void urlsChanged(const QString& trackerUrl, const QString& robotUrl);
    void restartEachRunChanged(bool on);
    void disconnectRequested();
    void speedChanged(double factor);

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
