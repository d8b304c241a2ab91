#pragma once
// The views of the station that are not a module panel, kept up to date from the logic: the
// 3D view (skin, plan, needle, sensor, RCM point, trail, insertion, stage axes, caption), the
// search space (heat map with the search path), the live plots, the E-STOP's latch and the
// status bar's controller state, step counts and device time. A run's step events are drained
// at the display rate (tick()), so a fast run costs no more to draw than a slow one.
#include <QObject>
#include <QString>

#include "app/planner/controllers/ControllerContext.h"

class QAction;
class QLabel;

namespace vrcm {

class ViewWidget;
class PlotsWidget;
class HeatMapWidget;
class EStopButton;
struct ProgressUpdate;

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
    void apply(const ProgressUpdate& u);
    void drainRun();
    void drawNeedle();
    void refreshStageAxes();
    void updateSearchSpace();
    void drawPlan();

    ControllerContext ctx_;
    Views v_;
    Vector3d drawnTip_ = Vector3d::Constant(NAN), drawnBase_ = Vector3d::Constant(NAN);
};

}  // namespace vrcm
