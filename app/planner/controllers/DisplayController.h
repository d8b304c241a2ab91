#pragma once
// The views of the station that are not a module panel, kept up to date from the logic: the
// 3D view (skin, plan, needle, sensor, RCM point, trail, insertion, stage axes, caption), the
// search space (heat map with the search path), the live plots, the E-STOP's latch and the
// status bar's controller state, step counts and device time. A run's step events are drained
// at the display rate (tick()), so a fast run costs no more to draw than a slow one.
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <optional>

#include "app/planner/controllers/ControllerContext.h"

class QAction;
class QLabel;

namespace vrcm {

class ViewWidget;
class PlotsWidget;
class HeatMapWidget;
class EStopButton;
struct ProgressUpdate;
class PlanningLogic;

class DisplayController : public QObject {
    Q_OBJECT
public:
    struct Views {
        ViewWidget& view;
        PlotsWidget& plots;
        HeatMapWidget& heatMap;
        EStopButton& estop;
        QAction& trueAxes;  // checkable: show the simulator's true stage axes
        QLabel& state;      // status bar: controller state
        QLabel& steps;      // status bar: the run's step counts
        QLabel& time;       // status bar: the run's device time
        QLabel& scenario;   // status bar: the loaded scenario
    };
    DisplayController(ControllerContext ctx, Views views);

    // At the display rate: the run's new events, the needle, the calibration's device time.
    void tick();
    // File menu: the 3D view or the plots as a PNG (asks where).
    void saveViewImage();
    void savePlotsImage();

private:
    void showState(const QString& text);
    // What a run drew: plots, search path, trail, insertion readout (a new run, plan or world).
    void clearRunDrawing();
    void apply(const ProgressUpdate& u);
    void drainRun();
    void drawNeedle();
    void refreshStageAxes();
    void updateSearchSpace();
    void drawSearchSpace(const PlanningLogic& planning, HeuristicKind kind);
    // The station's world, plan and needle (a new scenario, a session review closed).
    void drawStation();
    void drawPlan();
    void drawPlanOf(const PlanningLogic& planning);
    // File > Open session: the session's plan and search space, then its cursor (its drawing so
    // far, the needle there, the status texts); the live station's needle is not drawn.
    void drawReviewedSession();
    void drawReviewCursor();

    // The needle as drawn. A motion is animated for the view only (issue 16, defect 8: each
    // motion, a 50 mm approach or an 80 mm insertion, appeared as one new frame): from what is
    // shown to the new pose at about kViewSpeedMmPerS over real time, divided by the playback
    // speed, 150-600 ms; as fast as possible, a move under 2 mm and a new world jump. A new pose
    // during an animation starts the next one from what is shown. The insertion readout follows
    // the same animation, so it never says a depth before the needle is drawn there.
    struct DrawnNeedle {
        Vector3d tipMm = Vector3d::Zero(), baseMm = Vector3d::Zero();
        Pose sensorToTracker = Pose::Identity();
        std::optional<Vector3d> rcmPointMm;
    };
    void show(const DrawnNeedle& n);
    double animationFraction() const;
    void snapNeedle() { to_.reset(); }

    ControllerContext ctx_;
    Views v_;
    std::optional<DrawnNeedle> shown_, from_, to_;
    QElapsedTimer animClock_;
    double animMs_ = 0.0;
    std::optional<double> depthTo_, depthFrom_, depthShown_;
    bool depthPending_ = false;
};

}  // namespace vrcm
