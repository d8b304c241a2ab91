#pragma once
// The scripted mode (vrcm-planner --autorun) executed on the planner's logic: the state
// machine of ScriptedRun.h fed with the logic's signals (devices connected, a calibration
// ended, the run ended, something refused) and its actions carried out on the logic
// (connect, calibrate and accept, start the run without asking before insertion; with a plan
// on the sample phantom not registered yet, the simulated person touches every fiducial and
// the image is registered first). Inputs are
// queued and taken one at a time from the event loop, after every other receiver of the
// signal that caused them (so the panels show a result before the script accepts it). The
// window shows what the script asks (showModuleRequested) and captures at the end (finished).
// QtCore only.
#include <QObject>
#include <QString>
#include <string>

#include "app/planner/logic/ScriptedRun.h"

namespace vrcm {

class PlannerLogic;

struct ScriptedOptions {
    std::string workflow = "hybrid";
    std::string strategy = "jacobian";
    std::string heuristic = "cross";
    std::string calibration = "simulate";  // "ideal", or a calibration file
    double speed = 0.0;                    // playback: 0 as fast as possible, else x real time
    std::string module;                    // section shown at the end (default: Results)
};

class ScriptedMode : public QObject {
    Q_OBJECT
public:
    explicit ScriptedMode(PlannerLogic& logic, QObject* parent = nullptr);
    ~ScriptedMode() override;

    // Checks the options (bad names end the script with exit code 2) and starts.
    void start(const ScriptedOptions& options);
    ScriptedRun::State state() const { return machine_.state(); }
    bool active() const;

signals:
    void showModuleRequested(const QString& name);
    // The script ended: its exit code (0 a run that ended ok, 1 one that stopped or a refused
    // calibration, 2 bad input), whether the run went to its end, and why it failed ("" then).
    void finished(int exitCode, bool ranToEnd, const QString& why);

private:
    void push(ScriptedRun::Input input, const std::string& why = {}, int runExitCode = 0);
    void take(ScriptedRun::Input input, const std::string& why, int runExitCode);
    void calibrate(ScriptedRun::State state);
    void startRun();
    // The sample phantom's fiducials touched one by one, then registered, then the run.
    void touchNext(int index);

    PlannerLogic& logic_;
    ScriptedRun machine_;
    ScriptedOptions options_;
};

}  // namespace vrcm
