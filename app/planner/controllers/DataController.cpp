#include "app/planner/controllers/DataController.h"

#include <QAction>
#include <QStringList>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DeviceHub.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/TransformTree.h"
#include "render/Scene.h"
#include "widgets/panels/DataPanel.h"
#include "widgets/panels/PlanningPanel.h"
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
    {SceneItem::VolumeSlices, "Volume slices",
     "The image's axial, sagittal and coronal slices at the crosshair, placed by the registration"},
};

}  // namespace

DataController::DataController(ControllerContext ctx, DataPanel& panel, PlanningPanel& planning,
                               ViewWidget& view, QAction& trueAxes)
    : QObject(&ctx.window),
      ctx_(ctx),
      panel_(panel),
      planning_(planning),
      view_(view),
      trueAxes_(trueAxes) {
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

    // The point list follows the plan wherever it changes (panel, undo, files, 3D Slicer).
    connect(&ctx_.logic, &PlannerLogic::planChanged, this, [this] { refreshPoints(); });
    connect(&ctx_.logic, &PlannerLogic::scenarioChanged, this, [this] { refreshPoints(); });
    connect(&panel_, &DataPanel::pointEdited, this,
            [this](int row, int axis, const QString& text) { editPoint(row, axis, text); });
    connect(&panel_, &DataPanel::lockToggled, this, [this](int row, bool locked) {
        const auto p = PlanPoint(row);
        ctx_.logic.planning().setLocked(p, locked);
        planning_.showPointLocked(row, locked);
        const QString text = QString("%1 %2.").arg(toString(p), locked ? "locked" : "unlocked");
        panel_.showPointMessage(text, false);
        ctx_.logic.log(LogLevel::Info, text.toStdString());
        refreshPoints();
    });
    connect(&panel_, &DataPanel::lockedPointEditAttempted, this, [this](int row) {
        refused(
            QString("%1 is locked: untick its Lock box to edit it.").arg(toString(PlanPoint(row))));
    });
    connect(&ctx_.logic.jobs(), &RunController::jobChanged, this, [this](RunController::Job job) {
        panel_.setPointEditingEnabled(job == RunController::Job::None);
    });
    refreshPoints();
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

void DataController::refreshPoints() {
    const PlanningLogic& planning = ctx_.logic.planning();
    const Plan& p = planning.plan();
    panel_.setPoints({{"Entry", "#33d94d", p.entryMm, planning.locked(PlanPoint::Entry)},
                      {"Target", "#e63333", p.targetMm, planning.locked(PlanPoint::Target)}});
}

void DataController::refused(const QString& why) {
    panel_.showPointMessage(why, true);
    ctx_.message("Point edit refused: " + why, 10000);
    ctx_.logic.log(LogLevel::Warning, "Point edit refused: " + why.toStdString());
}

void DataController::editPoint(int row, int axis, const QString& text) {
    const Plan plan = ctx_.logic.planning().plan();
    const auto point = PlanPoint(row);
    const QString what = QString("Edit %1 %2").arg(toString(point), QChar('x' + axis));
    // The six coordinates with this one as typed, through the Planning panel's own parser (the
    // same messages, naming the field).
    QStringList texts;
    for (const Vector3d& v : {plan.entryMm, plan.targetMm})
        for (int a = 0; a < 3; ++a) texts << QString::number(v[a], 'g', 17);
    texts[row * 3 + axis] = text;
    Vector3d e, t;
    QString why = PlanningPanel::parsePlanFields(texts, e, t);
    if (why.isEmpty()) {
        // The cell shows two decimals: a value still equal to what it showed is no change.
        Vector3d& edited = row == 0 ? e : t;
        const double before = (row == 0 ? plan.entryMm : plan.targetMm)[axis];
        if (edited[axis] == QString::number(before, 'f', 2).toDouble()) edited[axis] = before;
        if (planning_.requestPlan(e, t, what)) {
            panel_.showPointMessage(planning_.message(), false);
            refreshPoints();
            return;
        }
        why = planning_.message();
    }
    refused(why.startsWith(what) ? why : QString("%1: %2").arg(what, why));
    refreshPoints();  // the cell shows the plan again
}

void DataController::tick() {
    // What is drawn changes with devices, calibrations and runs: followed while in sight.
    if (!panel_.isVisible() || ++ticks_ % kRefreshEveryTicks != 0) return;
    refresh();
}

}  // namespace vrcm
