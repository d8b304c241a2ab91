#pragma once
// Binds the Data section (widgets/panels/DataPanel.h) to what the station holds, as 3D
// Slicer's Data module shows a scene: the tree of what the 3D view draws, each item shown or
// hidden through the render layer's visibility (render/Scene.h, SceneItem; a hidden item stays
// hidden while runs redraw); the simulator's true stage axes through the View menu's action,
// so the menu and the tree agree; the transform hierarchy (logic/TransformTree.h) from the
// tracker's last reading, the accepted calibrations and 3D Slicer's registration. Refreshed at
// a few hertz while the section is open (tick(); the live NeedleToTracker with it), not at all
// while it is closed. The point list edits the plan through the Planning panel exactly as its
// fields do (the same parsing, lock and reach checks, one undo step per change; a refusal is
// named in the list, the status bar and the log) and follows every plan change (undo and redo,
// plan files, 3D Slicer); its Lock boxes are the planning logic's locks.
#include <QObject>

#include "app/planner/controllers/ControllerContext.h"

class QAction;

namespace vrcm {

class DataPanel;
class PlanningPanel;
class ViewWidget;

class DataController : public QObject {
    Q_OBJECT
  public:
    DataController(ControllerContext ctx, DataPanel& panel, PlanningPanel& planning,
                   ViewWidget& view, QAction& trueAxes);

    // At the display rate (cheap while the section is not shown).
    void tick();
    // Everything the section shows, now.
    void refresh();
    void refreshTransforms();
    void refreshPoints();

  private:
    // A cell of the point list committed: the plan with it, through the Planning panel.
    void editPoint(int row, int axis, const QString& text);
    // Says why an edit was refused: under the list, in the status bar and the log.
    void refused(const QString& why);
    ControllerContext ctx_;
    DataPanel& panel_;
    PlanningPanel& planning_;
    ViewWidget& view_;
    QAction& trueAxes_;
    int ticks_ = 0;
};

}  // namespace vrcm
