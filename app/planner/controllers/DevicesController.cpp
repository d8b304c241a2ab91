#include "app/planner/controllers/DevicesController.h"

#include <QSignalBlocker>

#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunController.h"
#include "devices/files/ScenarioFile.h"
#include "widgets/panels/DevicesPanel.h"

namespace vrcm {

namespace {
StatusIndicator::Level levelOf(DeviceStatus::Level l) {
    switch (l) {
        case DeviceStatus::Level::Off: return StatusIndicator::Level::Off;
        case DeviceStatus::Level::Ok: return StatusIndicator::Level::Ok;
        case DeviceStatus::Level::Warning: return StatusIndicator::Level::Warning;
        case DeviceStatus::Level::Error: return StatusIndicator::Level::Error;
    }
    return StatusIndicator::Level::Off;
}
}  // namespace

DevicesController::DevicesController(ControllerContext ctx, DevicesPanel& panel, StatusIndicator& trackerIndicator)
    : QObject(&ctx.window), ctx_(ctx), panel_(panel), tracker_(trackerIndicator) {
    DevicesLogic& dev = ctx_.logic.devices();
    QStringList names;
    for (const std::string& n : builtinScenarioNames()) names << qstr(n);
    panel_.setScenarioNames(names);
    panel_.setUrlHelp(qstr(DevicesLogic::urlHelp()));
    dev.setUrls(panel_.trackerUrl().toStdString(), panel_.robotUrl().toStdString());
    dev.setRestartEachRun(panel_.restartEachRun());
    dev.setPlaybackSpeed(panel_.speed());

    // Panel -> logic.
    connect(&panel_, &DevicesPanel::scenarioSelected, this, [this](const QString& name) {
        if (const Status s = ctx_.logic.openScenario(name.toStdString()); !s && s.kind() == ErrorKind::BadInput)
            ctx_.dialogs.warn("Cannot load scenario", qstr(s.message()));
    });
    connect(&panel_, &DevicesPanel::openScenarioRequested, this, [this] { openScenarioFile(); });
    connect(&panel_, &DevicesPanel::exportScenarioRequested, this, [this] { saveScenarioFile(); });
    connect(&panel_, &DevicesPanel::connectRequested, this, [this] { connectDevices(); });
    connect(&panel_, &DevicesPanel::disconnectRequested, this, [this] { (void)ctx_.logic.devices().disconnectDevices(); });
    connect(&panel_, &DevicesPanel::urlsChanged, this, [this](const QString& t, const QString& r) {
        ctx_.logic.devices().setUrls(t.toStdString(), r.toStdString());
    });
    connect(&panel_, &DevicesPanel::speedChanged, this, [this](double f) { ctx_.logic.devices().setPlaybackSpeed(f); });
    connect(&panel_, &DevicesPanel::restartEachRunChanged, this,
            [this](bool on) { ctx_.logic.devices().setRestartEachRun(on); });

    // Logic -> panel.
    connect(&dev, &DevicesLogic::speedChanged, this, [this](double f) {
        const QSignalBlocker b(&panel_);  // a speed the list lacks must not come back as another
        panel_.setSpeed(f);
    });
    connect(&dev, &DevicesLogic::connecting, this, [this] {
        panel_.setConnected(false);
        panel_.trackerIndicator()->setToolTip({});  // a failure's reason goes with the failure
        panel_.robotIndicator()->setToolTip({});
        panel_.setTrackerStatus(StatusIndicator::Level::Warning, "connecting...");
        panel_.setRobotStatus(StatusIndicator::Level::Warning, "connecting...");
    });
    connect(&dev, &DevicesLogic::connected, this, [this] {
        const DeviceHub& hub = ctx_.logic.devices().hub();
        panel_.setConnected(true);
        panel_.trackerIndicator()->setToolTip({});
        panel_.robotIndicator()->setToolTip({});
        panel_.setTrackerStatus(StatusIndicator::Level::Ok, "connected: " + qstr(hub.tracker()->toolName()));
        panel_.setRobotStatus(StatusIndicator::Level::Ok, "enabled");
        tracker_.setStatus(StatusIndicator::Level::Ok, "Tracker: connected");
    });
    // Grey is "not connected" (nothing wrong: nobody asked, or the user disconnected); red is a
    // fault: a connection that failed, a tracker that reports the tool missing (docs/gui.md).
    // After a failure the dot of each device the error names is red with the reason as its
    // tooltip (the error names every device that failed, DeviceHub::connect); the other one is
    // grey, as nothing stays connected.
    connect(&dev, &DevicesLogic::connectFailed, this, [this](const QString& why) {
        panel_.setConnected(false);
        const bool robot = why.startsWith("robot ");
        const bool tracker = why.startsWith("tracker ") || why.contains("; and tracker ");
        const bool both = robot == tracker;  // both named, or neither (e.g. a bad pair of URLs)
        const auto show = [&why](StatusIndicator& dot, bool failed) {
            dot.setStatus(failed ? StatusIndicator::Level::Error : StatusIndicator::Level::Off,
                          failed ? "connection failed" : "disconnected");
            dot.setToolTip(failed ? why : QString());
        };
        show(*panel_.trackerIndicator(), tracker || both);
        show(*panel_.robotIndicator(), robot || both);
        tracker_.setStatus(
            tracker || both ? StatusIndicator::Level::Error : StatusIndicator::Level::Off,
            tracker || both ? "Tracker: connection failed" : "Tracker: not connected");
        ctx_.message("Cannot connect: " + why, 8000);
    });
    connect(&dev, &DevicesLogic::disconnected, this, [this] {
        panel_.setConnected(false);
        panel_.setTrackerStatus(StatusIndicator::Level::Off, "disconnected");
        panel_.setRobotStatus(StatusIndicator::Level::Off, "disconnected");
        tracker_.setStatus(StatusIndicator::Level::Off, "Tracker: not connected");
    });
    connect(&ctx_.logic, &PlannerLogic::scenarioChanged, this, [this] {
        panel_.setCurrentScenario(qstr(ctx_.logic.scenario().name), qstr(ctx_.logic.scenarioDescriptionHtml()));
    });
    connect(&ctx_.logic.jobs(), &RunController::jobChanged, this,
            [this](RunController::Job job) { panel_.setEditingEnabled(job == RunController::Job::None); });
    connect(&ctx_.logic, &PlannerLogic::sceneApplied, this, [this] {
        panel_.setUrls(qstr(ctx_.logic.devices().trackerUrl()),
                       qstr(ctx_.logic.devices().robotUrl()));
    });
}

QString DevicesController::connectDevices() {
    DevicesLogic& dev = ctx_.logic.devices();
    dev.setUrls(panel_.trackerUrl().toStdString(), panel_.robotUrl().toStdString());
    const Status s = dev.connectDevices();
    return s ? QString() : qstr(s.message());
}

void DevicesController::openScenarioFile() {
    const QString path = ctx_.dialogs.openPath("Open scenario", "Scenario files (*.json);;All files (*)");
    if (path.isEmpty()) return;
    const Status s = ctx_.logic.openScenario(path.toStdString());
    // (A plan out of reach is said in the status bar instead: PlanningController.)
    if (s && ctx_.logic.planning().reachProblem(ctx_.logic.planning().plan()).empty())
        ctx_.message("Loaded " + path, 5000);
    else if (s.kind() == ErrorKind::BadInput) ctx_.dialogs.warn("Cannot open scenario", qstr(s.message()));
}

void DevicesController::saveScenarioFile() {
    if (!ctx_.logic.haveScenario()) return;
    const QString path =
        ctx_.dialogs.savePath("Save scenario", qstr(ctx_.logic.scenario().name) + ".json", "Scenario files (*.json)");
    if (!path.isEmpty()) (void)ctx_.logic.saveScenario(path.toStdString());
}

void DevicesController::refreshStatus() {
    const DevicesLogic& dev = ctx_.logic.devices();
    if (const std::optional<DeviceStatus> t = dev.trackerStatus()) {
        tracker_.setStatus(levelOf(t->level), "Tracker: " + qstr(t->text));
        panel_.setTrackerStatus(levelOf(t->level), qstr(t->text));
    }
    if (const std::optional<DeviceStatus> r = dev.robotStatus()) panel_.setRobotStatus(levelOf(r->level), qstr(r->text));
}

}  // namespace vrcm
