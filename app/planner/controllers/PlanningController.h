#pragma once
// Binds the Planning panel and the 3D view's plan editing (pick modes, dragging the spheres)
// to the plan: every change the panel accepts (after the logic's lock and reach checks) becomes
// the logic's plan (which the display then draws); plan files are read and written through the
// logic. A pick of a locked point is refused when asked for, and said.
#include <QObject>

#include "app/planner/controllers/ControllerContext.h"

namespace vrcm {

class PlanningPanel;
class ViewWidget;

class PlanningController : public QObject {
    Q_OBJECT
public:
    PlanningController(ControllerContext ctx, PlanningPanel& panel, ViewWidget& view);

    void loadPlanFile();
    void savePlanFile();
    // Toggles a pick mode of the view (E and T keys): 1 entry, 2 target.
    void togglePick(int mode);
    // Leaves a pick mode (Esc); false when none was on.
    bool cancelPick();

  private:
    // Enters a pick mode (0 none), unless it would move a locked point: then says so (panel and
    // status bar) and leaves the mode as it was.
    void setPick(int mode);
    ControllerContext ctx_;
    PlanningPanel& panel_;
    ViewWidget& view_;
};

}  // namespace vrcm
