#pragma once
// Binds the Data section (widgets/panels/DataPanel.h) to what the station holds, as 3D
// Slicer's Data module shows a scene: the tree of what the 3D view draws, each item shown or
// hidden through the render layer's visibility (render/Scene.h, SceneItem; a hidden item stays
// hidden while runs redraw); the simulator's true stage axes through the View menu's action,
// so the menu and the tree agree; the transform hierarchy (logic/TransformTree.h) from the
// tracker's last reading, the accepted calibrations and 3D Slicer's registration. Refreshed at
// a few hertz while the section is open (tick(); the live NeedleToTracker with it), not at all
// while it is closed.
#include <QObject>

#include "app/planner/controllers/ControllerContext.h"

class QAction;

namespace vrcm {

class DataPanel;
class ViewWidget;

class DataController : public QObject {
    Q_OBJECT
  public:
    DataController(ControllerContext ctx, DataPanel& panel, ViewWidget& view, QAction& trueAxes);

    // At the display rate (cheap while the section is not shown).
    void tick();
    // Everything the section shows, now.
    void refresh();
    void refreshTransforms();

  private:
    ControllerContext ctx_;
    DataPanel& panel_;
    ViewWidget& view_;
    QAction& trueAxes_;
    int ticks_ = 0;
};

}  // namespace vrcm
