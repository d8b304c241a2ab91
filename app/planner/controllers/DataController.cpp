#include "app/planner/controllers/DataController.h"

#include <QAction>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/TransformTree.h"
#include "render/Scene.h"
#include "widgets/panels/DataPanel.h"
#include "widgets/view/ViewWidget.h"

namespace vrcm {

namespace {

constexpr int kRefreshEveryTicks = 6;  // the display ticks at about 30 Hz: 5 Hz here

struct Row {
    SceneItem item;
    const char* name;
    const char* tip;
};
const Row kRows[] = {
    {SceneItem::Entry, "Entry", "The plan's entry point (green sphere)"},
    {SceneItem::Target, "Target", "The plan's target point (red sphere)"},
    {SceneItem::Trajectory, "Trajectory", "The planned path from entry to target"},
    {SceneItem::Needle, "Needle model", "The needle from base to tip, tip highlighted"},
    {SceneItem::Sensor, "Sensor (NeedleToTracker)",
     "The tracker's sensor on the tool holder, at its live pose"},
    {SceneItem::Trail, "Tip trail (the run's path)", "Where the tip went during the run"},
    {SceneItem::StageAxes, "Stage axes (calibrated)",
     "The Cartesian stage axes the controller uses (accepted or ideal calibration)"},
    {SceneItem::TrueStageAxes, "True stage axes (simulation)",
     "The simulator's true stage axes (also View > True stage axes)"},
    {SceneItem::RcmPoint, "RCM point (simulation)",
     "The robot's mechanical remote centre of motion (drawn from the simulator's truth)"},
    {SceneItem::Skin, "Skin", "The phantom's skin patch through the entry"},
    {SceneItem::TargetPlane, "Target plane (while picking)",
     "The plane a target is picked on (Edit > Pick target)"},
    {SceneItem::TrackerAxes, "Tracker axes", "The tracker frame's x, y, z axes"},
};

}  // namespace

DataController::DataController(ControllerContext ctx, DataPanel& panel, ViewWidget& view,
                               QAction& trueAxes)
    : QObject(&ctx.window), ctx_(ctx), panel_(panel), view_(view), trueAxes_(trueAxes) {
    QVector<DataPanel::SceneRow> rows;
    for (const Row& r : kRows) rows.push_back({int(r.item), r.name, r.tip});
    panel_.setSceneRows(rows);

    connect(&panel_, &DataPanel::visibilityToggled, this, [this](int id, bool visible) {
        const auto item = SceneItem(id);
        // The View menu's action draws the true axes (DisplayController): one switch for both.
        if (item == SceneItem::TrueStageAxes)
            trueAxes_.setChecked(visible);
        else
            view_.scene().setVisible(item, visible);
        view_.requestRender();
        refresh();
    });
    connect(&trueAxes_, &QAction::toggled, this, [this] { refresh(); });
    connect(&panel_, &DataPanel::shown, this, [this] { refresh(); });
    // What the hierarchy holds changes with these (the live pose follows in tick()).
    connect(&ctx_.logic.calibration(), &CalibrationLogic::changed, this,
            [this] { refreshTransforms(); });
    connect(&ctx_.logic, &PlannerLogic::slicerInboundChanged, this,
            [this] { refreshTransforms(); });
    connect(&ctx_.logic.devices(), &DevicesLogic::connected, this, [this] { refreshTransforms(); });
    connect(&ctx_.logic.devices(), &DevicesLogic::disconnected, this,
            [this] { refreshTransforms(); });
    refresh();
}

void DataController::refresh() {
    const Scene& scene = view_.scene();
    for (const Row& r : kRows)
        panel_.updateSceneItem(int(r.item), scene.isDrawn(r.item), scene.isVisible(r.item));
    refreshTransforms();
}

void DataController::refreshTransforms() {
    const PlannerLogic& logic = ctx_.logic;
    TransformInputs in;
    const MonitoredTracker* tracker = logic.devices().hub().tracker();
    in.trackerConnected = tracker != nullptr;
    if (tracker) in.sensor = tracker->lastSample();
    in.calibration = &logic.calibration().store();
    in.idealCalibration = logic.calibration().idealSelected();
    in.registration = logic.slicerInbound().registration;
    QVector<DataPanel::TransformRow> rows;
    for (const TransformNode& n : transformTree(in))
        rows.push_back({qstr(n.name), qstr(n.parent), qstr(n.description), qstr(n.status),
                        n.matrix ? qstr(matrixText(*n.matrix)) : QString()});
    panel_.setTransforms(rows);
}

void DataController::tick() {
    // What is drawn changes with devices, calibrations and runs: followed while in sight.
    if (!panel_.isVisible() || ++ticks_ % kRefreshEveryTicks != 0) return;
    refresh();
}

}  // namespace vrcm
