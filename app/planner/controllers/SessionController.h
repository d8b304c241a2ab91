#pragma once
// Binds the session player bar (widgets/panels/SessionPlayerBar.h) and File > Open session /
// Close session to the planner's session review (logic/SessionReviewLogic.h): the bar shows
// while a session is open and follows its cursor; its buttons, slider and speed move it.
#include <QObject>

#include "app/planner/controllers/ControllerContext.h"

class QAction;
class QToolBar;

namespace vrcm {

class SessionPlayerBar;

class SessionController : public QObject {
    Q_OBJECT
  public:
    // `toolbar` holds `bar`: shown while a session is open. `closeAction` is File > Close
    // session (enabled while one is open).
    SessionController(ControllerContext ctx, SessionPlayerBar& bar, QToolBar& toolbar,
                      QAction& closeAction);

    // File > Open session: asks for a log (starting in the sessions folder) and opens it.
    void openSessionFile();
    // Opens `path`; "" or the error (said in the log and the status bar as well).
    QString openSession(const QString& path);
    void togglePlay();

  private:
    void showCursor();
    ControllerContext ctx_;
    SessionPlayerBar& bar_;
    QToolBar& toolbar_;
    QAction& closeAction_;
};

}  // namespace vrcm
