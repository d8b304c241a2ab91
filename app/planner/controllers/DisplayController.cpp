#include "app/planner/controllers/DisplayController.h"

#include <QAction>
#include <QFileInfo>
#include <QImage>
#include <QLabel>
#include <QPixmap>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/SessionReviewLogic.h"
#include "widgets/common/EStopButton.h"
#include "widgets/plots/HeatMapWidget.h"
#include "widgets/plots/PlotsWidget.h"
#include "widgets/view/ViewWidget.h"

namespace vrcm {

DisplayController::DisplayController(ControllerContext ctx, Views views)
    : QObject(&ctx.window), ctx_(ctx), v_(views) {
    PlannerLogic& logic = ctx_.logic;
    RunLogic& run = logic.run();
    CalibrationLogic& cal = logic.calibration();
    DevicesLogic& dev = logic.devices();

    connect(&logic, &PlannerLogic::scenarioChanged, this, [this] {
        drawStation();
        v_.view.scene().resetCamera();
        v_.view.renderNow();
    });
    connect(&logic, &PlannerLogic::planChanged, this, [this] { drawPlan(); });
    // An image registered (ImageToTracker from 3D Slicer): the orientation marker says R, A, S.
    connect(&logic, &PlannerLogic::slicerInboundChanged, this, [this] {
        const auto& reg = ctx_.logic.slicerInbound().registration;
        v_.view.scene().setImageOrientation(
            reg ? std::optional<Matrix3d>(reg->imageToTracker.linear()) : std::nullopt);
        v_.view.requestRender();
    });

    // File > Open session: the views show the session at its cursor until it closes.
    SessionReviewLogic& review = logic.review();
    connect(&review, &SessionReviewLogic::opened, this, [this] { drawReviewedSession(); });
    connect(&review, &SessionReviewLogic::cursorMoved, this, [this] { drawReviewCursor(); });
    connect(&review, &SessionReviewLogic::playingChanged, this, [this] { drawReviewCursor(); });
    connect(&review, &SessionReviewLogic::closed, this, [this] {
        drawStation();
        v_.steps.setText("steps: -");
        v_.time.setText("t = -");
        v_.view.scene().setStatusText({});
        if (!ctx_.logic.jobs().busy()) showState("Idle");
        v_.view.renderNow();
    });
    connect(&run, &RunLogic::choiceChanged, this, [this] { updateSearchSpace(); });

    connect(&dev, &DevicesLogic::connected, this, [this] {
        snapNeedle();  // another world: no motion to show
        refreshStageAxes();
    });
    connect(&dev, &DevicesLogic::disconnected, this, [this] { refreshStageAxes(); });
    connect(&cal, &CalibrationLogic::changed, this, [this] { refreshStageAxes(); });
    connect(&cal, &CalibrationLogic::started, this,
            [this](CalibrationKind k) { showState(QString("Calibrating: %1").arg(toString(k))); });
    connect(&cal, &CalibrationLogic::finished, this, [this] { showState("Idle"); });
    connect(&v_.trueAxes, &QAction::toggled, this, [this](bool on) {
        v_.view.scene().setTrueStageAxesVisible(on);
        v_.view.requestRender();
    });

    // Another plan or scenario: what the last run drew and counted was of the old one.
    connect(&run, &RunLogic::progressCleared, this, [this] {
        clearRunDrawing();
        v_.view.scene().setStatusText({});
        v_.steps.setText("steps: -");
        v_.time.setText("t = -");
        if (!ctx_.logic.jobs().busy()) showState("Idle");
        v_.view.requestRender();
    });
    connect(&run, &RunLogic::started, this, [this] {
        clearRunDrawing();  // the path's start point comes with the first update
        v_.estop.setLatched(false);
        showState("Running");
    });
    connect(&run, &RunLogic::pausedChanged, this, [this](bool p) {
        if (ctx_.logic.run().running()) showState(p ? "Paused" : "Running");
    });
    connect(&run, &RunLogic::insertionRequested, this, [this] { showState("Waiting: confirm insertion"); });
    connect(&run, &RunLogic::finished, this, [this](const RunRecord& r) {
        drainRun();
        // The run's own time, as Results and the exports give it (on a served world's clock the
        // result is read a little after the last step).
        v_.time.setText(QString("t = %1 s").arg(r.result.simTimeS, 0, 'f', 2));
        v_.plots.flush();
        showState(QString("Idle (last run: %1)").arg(toString(r.result.status)));
        ctx_.message(QString("Run %1: %2").arg(r.number).arg(toString(r.result.status)), 10000);
        v_.view.requestRender();
    });
    connect(&run, &RunLogic::failed, this, [this] {
        drainRun();
        showState("Idle (run refused)");
    });
    connect(&run, &RunLogic::emergencyStopped, this, [this] {
        v_.estop.setLatched(true);
        showState("E-STOP");
        ctx_.message("E-STOP: the robot is halted. Run again to re-enable it.", 10000);
    });
}

void DisplayController::saveViewImage() {
    const QString path = ctx_.dialogs.savePath("Save 3D view", "view.png", "PNG (*.png)");
    if (path.isEmpty()) return;
    const bool ok = v_.view.captureScene().save(path, "PNG");
    ctx_.logic.log(ok ? LogLevel::Info : LogLevel::Error, (ok ? "3D view saved to " : "Cannot write ") + path.toStdString());
}

void DisplayController::savePlotsImage() {
    const QString path = ctx_.dialogs.savePath("Save plots", "plots.png", "PNG (*.png)");
    if (path.isEmpty()) return;
    v_.plots.flush();
    const bool ok = v_.plots.grab().save(path, "PNG");
    ctx_.logic.log(ok ? LogLevel::Info : LogLevel::Error, (ok ? "Plots saved to " : "Cannot write ") + path.toStdString());
}

void DisplayController::showState(const QString& text) { v_.state.setText(text); }

void DisplayController::clearRunDrawing() {
    v_.plots.clear();
    v_.heatMap.clearPath();
    v_.view.scene().clearTrail();
    v_.view.scene().clearInsertion();
    depthTo_.reset(), depthFrom_.reset(), depthShown_.reset(), depthPending_ = false;
}

void DisplayController::tick() {
    if (ctx_.logic.run().running()) drainRun();
    ctx_.logic.devices().refreshTruth();
    ctx_.logic.devices().readTrackerWhileIdle();
    if (!ctx_.logic.review().active()) drawNeedle();  // else the session's needle stays drawn
    // A calibration's device time: that of the last sample it drew.
    if (ctx_.logic.calibration().running())
        if (const MonitoredTracker* t = ctx_.logic.devices().hub().tracker())
            if (const std::optional<TrackerSample> s = t->lastSample())
                v_.time.setText(QString("t = %1 s").arg(s->acquiredAtS, 0, 'f', 2));
}

void DisplayController::drainRun() {
    const std::vector<ProgressUpdate> updates = ctx_.logic.run().takeUpdates();
    if (updates.empty()) return;
    for (const ProgressUpdate& u : updates) apply(u);
    const RunProgress& p = ctx_.logic.run().progress();
    showState(qstr(p.stateText(ctx_.logic.run().paused())));
    v_.steps.setText(qstr(p.stepsText()));
    v_.time.setText(qstr(p.timeText()));
    v_.view.scene().setStatusText(p.captionText());
    v_.view.requestRender();
}

void DisplayController::apply(const ProgressUpdate& u) {
    if (u.pathStartDeg) v_.heatMap.appendPathPoint({u.pathStartDeg->x(), u.pathStartDeg->y()});
    if (u.sample) v_.plots.addSample(u.sample->motions, u.sample->heuristic, u.sample->angleErrorDeg, u.sample->tipToEntryMm);
    if (u.pathPointDeg) v_.heatMap.appendPathPoint({u.pathPointDeg->x(), u.pathPointDeg->y()});
    if (u.trailPointMm) v_.view.scene().appendTrailPoint(*u.trailPointMm);
    if (u.insertionDepthMm) {
        // Shown as the needle is drawn there (drawNeedle); at once when no motion is animated.
        depthTo_ = *u.insertionDepthMm;
        depthPending_ = true;
    }
}

namespace {
constexpr double kViewSpeedMmPerS = 150.0;  // how fast a motion is drawn at real-time speed
constexpr double kAnimateFromMm = 2.0;      // smaller moves are drawn at once
constexpr double kMinAnimationMs = 150.0, kMaxAnimationMs = 600.0;
constexpr double kFrameMs = 33.0;  // the display rate: animations shorter than a frame jump

Vector3d lerp(const Vector3d& a, const Vector3d& b, double s) { return a + s * (b - a); }
}  // namespace

double DisplayController::animationFraction() const {
    if (animMs_ <= 0.0) return 1.0;
    const double f = std::min(1.0, animClock_.nsecsElapsed() / 1e6 / animMs_);
    return f * f * (3.0 - 2.0 * f);  // eased in and out
}

void DisplayController::show(const DrawnNeedle& n) {
    Scene& scene = v_.view.scene();
    scene.setSensorPose(n.sensorToTracker);
    if (n.rcmPointMm) scene.setRcmPoint(*n.rcmPointMm);
    if (!shown_ || n.tipMm != shown_->tipMm || n.baseMm != shown_->baseMm) {
        scene.setNeedle(n.tipMm, n.baseMm);
        v_.view.requestRender();
    }
    shown_ = n;
}

void DisplayController::drawNeedle() {
    Scene& scene = v_.view.scene();
    const std::optional<NeedleDrawing> n = ctx_.logic.needle();
    if (!n) {
        if (!ctx_.logic.devices().isConnected()) {
            scene.clearNeedle();
            scene.clearSensor();
            scene.clearRcmPoint();
            shown_.reset(), to_.reset();
        }
        if (depthPending_ && depthTo_) {
            scene.setInsertion(*depthTo_, ctx_.logic.run().progress().plannedDepthMm());
            depthShown_ = depthTo_;
            depthPending_ = false;
        }
        return;
    }
    DrawnNeedle target{n->tipMm, n->baseMm, n->sensorToTracker, n->rcmPointMm};
    const RunLogic& run = ctx_.logic.run();
    const bool moved = !to_ || target.tipMm != to_->tipMm || target.baseMm != to_->baseMm;
    if (moved) {
        const double speed = ctx_.logic.devices().playbackSpeed();
        const double move = shown_ ? std::max((target.tipMm - shown_->tipMm).norm(),
                                              (target.baseMm - shown_->baseMm).norm())
                                   : 0.0;
        // A run's world before its first step (a restarted world) is a new world, not a motion.
        const bool newWorld = !shown_ || !to_ || (run.running() && !run.progress().hasStart());
        animMs_ = speed > 0.0 ? std::clamp(1000.0 * move / kViewSpeedMmPerS, kMinAnimationMs,
                                           kMaxAnimationMs) /
                                    speed
                              : 0.0;
        if (newWorld || move < kAnimateFromMm || animMs_ < kFrameMs) animMs_ = 0.0;
        from_ = shown_ ? *shown_ : target;
        to_ = target;
        animClock_.restart();
        if (depthPending_) {
            depthFrom_ = animMs_ > 0.0 ? depthShown_.value_or(0.0) : *depthTo_;
            depthPending_ = false;
        }
    } else if (depthPending_) {  // the readout changed without a motion drawn
        depthFrom_ = depthTo_;
        depthPending_ = false;
    }
    const double s = animationFraction();
    DrawnNeedle now = *to_;
    if (s < 1.0) {
        now.tipMm = lerp(from_->tipMm, to_->tipMm, s);
        now.baseMm = lerp(from_->baseMm, to_->baseMm, s);
        if (from_->rcmPointMm && to_->rcmPointMm)
            now.rcmPointMm = lerp(*from_->rcmPointMm, *to_->rcmPointMm, s);
        const Eigen::Quaterniond q0(from_->sensorToTracker.linear()),
            q1(to_->sensorToTracker.linear());
        now.sensorToTracker.linear() = q0.slerp(s, q1).toRotationMatrix();
        now.sensorToTracker.translation() =
            lerp(from_->sensorToTracker.translation(), to_->sensorToTracker.translation(), s);
        v_.view.requestRender();
    }
    show(now);
    if (depthTo_) {
        const double d =
            depthFrom_ && s < 1.0 ? *depthFrom_ + s * (*depthTo_ - *depthFrom_) : *depthTo_;
        if (!depthShown_ || d != *depthShown_) {
            scene.setInsertion(d, run.progress().plannedDepthMm());
            depthShown_ = d;
            v_.view.requestRender();
        }
    }
}

void DisplayController::refreshStageAxes() {
    Scene& scene = v_.view.scene();
    const StageAxesDrawing a = ctx_.logic.stageAxes();
    if (a.trueMatrix) scene.setTrueStageAxes(*a.trueMatrix, a.originMm);
    else scene.clearTrueStageAxes();
    if (a.calibratedMatrix) scene.setCalibratedStageAxes(*a.calibratedMatrix, a.originMm);
    else scene.clearCalibratedStageAxes();
    scene.setTrueStageAxesVisible(v_.trueAxes.isChecked());
    v_.view.requestRender();
}

void DisplayController::drawStation() {
    Scene& scene = v_.view.scene();
    const PlanningLogic& planning = ctx_.logic.planning();
    // The phantom: a skin patch through the scenario's entry, at right angles to its path.
    if (planning.haveSkin()) scene.setSkin(planning.skinPointMm(), planning.skinNormal());
    clearRunDrawing();
    v_.scenario.setText(QString("Scenario: %1").arg(qstr(ctx_.logic.scenario().name)));
    v_.scenario.setToolTip({});
    snapNeedle();
    shown_.reset();
    drawPlan();
    refreshStageAxes();
    drawNeedle();  // the needle at its start, so the camera takes it in
}

void DisplayController::drawPlan() {
    if (ctx_.logic.review().active()) return;  // the session's plan is drawn
    drawPlanOf(ctx_.logic.planning());
    updateSearchSpace();
}

void DisplayController::drawPlanOf(const PlanningLogic& planning) {
    const Plan& p = planning.plan();
    v_.view.scene().setPlan(p.entryMm, p.targetMm);
    // The target plane: through the target, parallel to the skin at the entry.
    v_.view.setTargetPlane(p.targetMm, planning.skinNormal());
    v_.view.requestRender();
}

void DisplayController::drawReviewedSession() {
    const SessionReviewLogic& review = ctx_.logic.review();
    const PlanningLogic& planning = review.planning();
    Scene& scene = v_.view.scene();
    clearRunDrawing();
    snapNeedle();
    shown_.reset();
    if (planning.haveSkin()) scene.setSkin(planning.skinPointMm(), planning.skinNormal());
    drawPlanOf(planning);
    if (planning.haveScenario()) {
        drawSearchSpace(planning, review.parameters().heuristic);
    } else {
        v_.heatMap.clearData();  // a session without its scenario: no robot model to map
        v_.heatMap.setMarkers({}, "solutions");
    }
    v_.scenario.setText(QString("Session: %1").arg(QFileInfo(qstr(review.path())).fileName()));
    v_.scenario.setToolTip(qstr(review.descriptionText()));
    drawReviewCursor();
}

void DisplayController::drawReviewCursor() {
    SessionReviewLogic& review = ctx_.logic.review();
    if (!review.active()) return;
    const SessionReviewLogic::Updates u = review.takeUpdates();
    if (u.reset) clearRunDrawing();
    for (const ProgressUpdate& p : u.updates) apply(p);
    v_.plots.flush();
    Scene& scene = v_.view.scene();
    if (const std::optional<PlayerNeedle> n = review.needle()) {
        scene.setNeedle(n->tipMm, n->baseMm);
        if (n->sensorToTracker)
            scene.setSensorPose(*n->sensorToTracker);
        else
            scene.clearSensor();
    } else {
        scene.clearNeedle();
        scene.clearSensor();
    }
    scene.clearRcmPoint();
    if (depthTo_)
        scene.setInsertion(*depthTo_, review.progress().plannedDepthMm());
    else
        scene.clearInsertion();
    depthShown_ = depthTo_, depthPending_ = false;
    const RunProgress& p = review.progress();
    if (p.last()) {
        v_.steps.setText(qstr(p.stepsText()));
        scene.setStatusText("Session review · " + p.captionText());
    } else {
        v_.steps.setText("steps: -");
        scene.setStatusText("Session review · at the start");
    }
    v_.time.setText(QString("t = %1 s").arg(review.player().timeS(), 0, 'f', 2));
    showState(review.playing() ? "Session: playing" : "Session: paused");
    v_.view.requestRender();
}

void DisplayController::updateSearchSpace() {
    const PlanningLogic& planning = ctx_.logic.planning();
    if (!planning.haveScenario() || ctx_.logic.review().active()) return;
    drawSearchSpace(
        planning,
        heuristicFromString(ctx_.logic.run().choice().heuristic).value_or(HeuristicKind::Cross));
}

void DisplayController::drawSearchSpace(const PlanningLogic& planning, HeuristicKind kind) {
    const SearchSpace s = planning.searchSpace(kind);
    if (s.map.values.empty()) return;
    HeatMapData data;
    data.xMin = s.map.alphaDeg.front();
    data.xMax = s.map.alphaDeg.back();
    data.yMin = s.map.betaDeg.front();
    data.yMax = s.map.betaDeg.back();
    data.nx = s.map.nAlpha();
    data.ny = s.map.nBeta();
    data.values = QVector<double>(s.map.values.begin(), s.map.values.end());
    data.title = qstr(s.title);
    v_.heatMap.setData(data);
    QVector<QPointF> sols;
    for (const AlignmentSolution& a : s.solutions) sols.push_back({a.alphaDeg, a.betaDeg});
    v_.heatMap.setMarkers(sols, "solutions");
    v_.plots.setTitle(PlotsWidget::Heuristic, qstr(s.plotTitle));
}

}  // namespace vrcm
