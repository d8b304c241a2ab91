#pragma once
// Binds the Workflow panel to RunLogic: the choices and parameter fields come from the
// logic's tables (RunChoices.h); the panel's choice goes to the logic, the logic's (e.g. the
// scripted mode's) comes back; Run, Pause/Resume and Stop; why a run cannot start; the run
// state; and the insertion question, asked in a dialog that is not modal and has its own E-STOP.
#include <QObject>
#include <QPointer>

#include "app/planner/controllers/ControllerContext.h"

namespace vrcm {

class EStopDialog;
class WorkflowPanel;

class WorkflowController : public QObject {
    Q_OBJECT
public:
    WorkflowController(ControllerContext ctx, WorkflowPanel& panel);

    // Starts a run with the panel's choice; "" or why it was refused (also shown in the panel).
    QString startRun();
    void togglePause();

    // The panel's choice (workflow, strategy, heuristic, parameters, insertion) made the logic's
    // (done at Run, and before a scene is saved).
    void pushChoice();

  private:
    void updateBlockedReason();
    void askInsertion(double depthMm);
    void closeInsertionQuestion();

    ControllerContext ctx_;
    WorkflowPanel& panel_;
    QPointer<EStopDialog> insertionBox_;
};

}  // namespace vrcm
