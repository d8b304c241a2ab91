#pragma once
// Binds the Results panel to the session's history (ResultsLogic): each finished run is shown
// from its record; Export CSV / JSON write the history through the logic; Clear forgets it
// after a question (non-modal, with its own E-STOP), Undo clear brings back what it forgot;
// Review plays a run's session log back.
#include <QObject>

#include "app/planner/controllers/ControllerContext.h"

namespace vrcm {

class ResultsPanel;

class ResultsController : public QObject {
    Q_OBJECT
public:
  // `openSession` opens a session log for review ("" or why not; File > Open session's).
  ResultsController(ControllerContext ctx, ResultsPanel& panel,
                    std::function<QString(const QString&)> openSession);
  void exportHistory(bool json);
  void askClear();
  void undoClear();

private:
  ControllerContext ctx_;
  ResultsPanel& panel_;
  std::function<QString(const QString&)> openSession_;
};

}  // namespace vrcm
