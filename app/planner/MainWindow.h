#pragma once
// The planning and control station's main window, in the 3D Slicer manner: the module panel
// on the left (E-STOP on top; sections Devices, Planning, Calibration, Workflow, Results, Data),
// the 3D view in the centre, the alpha-beta search space on the right, the live plots and the
// log at the bottom, the status bar (controller state, tracker status, step counts,
// simulated time). It lays these out, builds the menus and the toolbar, and keeps the layout
// and the choices in QSettings. What the station does is its logic's (logic/PlannerLogic.h);
// one controller per panel binds the panel to it (controllers/).
#include <QMainWindow>
#include <memory>

#include "control/workflow/RunTypes.h"

namespace vrcm {
class ViewWidget;
class DevicesPanel;
class PlanningPanel;
class CalibrationPanel;
class WorkflowPanel;
class ResultsPanel;
class DataPanel;
class SessionPlayerBar;
class PlotsWidget;
class HeatMapWidget;
class EStopButton;
class LogWidget;
class StatusIndicator;
class DeviceHub;
class RunController;
class PlannerLogic;
struct Scenario;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Loads a scenario: its plan, skin, search space; reconnects simulated devices.
    void setScenario(const Scenario& scenario);
    const Scenario& scenario() const;
    ViewWidget* view() const;
    // Grabs the whole window (VTK view included) to a PNG; false with a status message on error.
    bool saveScreenshot(const QString& path);
    // What the station has cost so far (app/planner/Diagnostics.h), as Help > Diagnostics shows
    // it and --profile prints it.
    QString diagnosticsReport() const;

    // Connects the devices named in the Devices panel: the simulator at once ("" or the
    // error, also logged); network devices off the GUI thread (devicesConnected() reports).
    QString connectDevices();
    // Starts the workflow chosen in the Workflow panel; "" or why it was refused.
    QString startRun();
    void emergencyStop();
    bool running() const;
    // Reads a calibration file (see logic/CalibrationStore.h); its parts count as accepted.
    // "" or the error naming the file and field.
    QString loadCalibration(const QString& path);
    // File > Open session: plays a session log back in the views (logic/SessionReviewLogic.h);
    // "" or the error naming the file and line.
    QString openSession(const QString& path);
    // File > Open scene / Save scene as (devices/files/SceneFile.h): "" or the error. Either
    // makes the file the last scene, which reopenLastScene() opens (at start).
    QString openScene(const QString& path);
    QString saveScene(const QString& path);
    // True when the last scene was opened.
    bool reopenLastScene();
    // File > Open sample phantom: the scenario's CT phantom in the Image module (issue 14's
    // first-run experience: what the planner shows when it has no last scene).
    void openSamplePhantom();
    // File > Open volume with `path` chosen (a DICOM folder of several series asks which).
    void openVolume(const QString& path);

    // Scripted mode (vrcm-planner --autorun, logic/ScriptedMode.h): choose, connect,
    // calibrate (or ideal), run without insertion confirmation, then capture and report
    // through autorunFinished().
    struct Autorun {
        QString workflow = "hybrid";
        QString strategy = "jacobian";
        QString heuristic = "cross";
        QString calibration = "simulate";  // "ideal", or a calibration file
        QString screenshot;                // empty: no capture
        double speed = 0.0;                // playback: 0 as fast as possible, else x real time
        QString module;                    // section shown in the capture (default: Results)
    };
    void autorun(const Autorun& options);

    // For tests and the scripted mode.
    PlannerLogic& logic() const;
    DevicesPanel* devicesPanel() const;
    PlanningPanel* planningPanel() const;
    CalibrationPanel* calibrationPanel() const;
    WorkflowPanel* workflowPanel() const;
    ResultsPanel* resultsPanel() const;
    DataPanel* dataPanel() const;
    SessionPlayerBar* sessionPlayer() const;
    PlotsWidget* plots() const;
    HeatMapWidget* heatMap() const;
    EStopButton* estopButton() const;
    LogWidget* log() const;
    StatusIndicator* trackerStatus() const;
    DeviceHub& devices() const;
    RunController& controller() const;
    QString controllerStateText() const;
    QString stepCountsText() const;
    QString simTimeText() const;
    // Robot motions completed when the E-STOP was last pressed (-1 before any).
    long long motionsCompletedAtEstop() const;
    // Step events drawn so far in the present or last run.
    int eventsShown() const;
    // Selects a module section by name ("Devices", "Planning", ...).
    void showModule(const QString& name);

signals:
    void devicesConnected(bool ok, const QString& why);
    void runFinished(const vrcm::RunResult& result);
    void calibrationFinished(int kind, bool ok);
    void autorunFinished(int exitCode);

protected:
    void closeEvent(QCloseEvent* event) override;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
