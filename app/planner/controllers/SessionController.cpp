#include "app/planner/controllers/SessionController.h"

#include <QAction>
#include <QFileInfo>
#include <QToolBar>

#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/SessionReviewLogic.h"
#include "widgets/panels/SessionPlayerBar.h"

namespace vrcm {

SessionController::SessionController(ControllerContext ctx, SessionPlayerBar& bar,
                                     QToolBar& toolbar, QAction& closeAction)
    : QObject(&ctx.window), ctx_(ctx), bar_(bar), toolbar_(toolbar), closeAction_(closeAction) {
    SessionReviewLogic& review = ctx_.logic.review();
    toolbar_.setVisible(false);
    closeAction_.setEnabled(false);
    connect(&review, &SessionReviewLogic::opened, this, [this] {
        const SessionReviewLogic& r = ctx_.logic.review();
        bar_.setSession(QFileInfo(qstr(r.path())).fileName(), qstr(r.descriptionText()),
                        r.player().durationS(), r.player().frames());
        bar_.setPlaying(false);
        toolbar_.setVisible(true);
        closeAction_.setEnabled(true);
        showCursor();
    });
    connect(&review, &SessionReviewLogic::cursorMoved, this, [this] { showCursor(); });
    connect(&review, &SessionReviewLogic::playingChanged, this,
            [this](bool p) { bar_.setPlaying(p); });
    connect(&review, &SessionReviewLogic::closed, this, [this] {
        toolbar_.setVisible(false);
        closeAction_.setEnabled(false);
        ctx_.message("Session closed: the live station is shown", 5000);
    });
    connect(&bar_, &SessionPlayerBar::seekRequested, this, [this](double t) {
        ctx_.logic.review().pause();
        ctx_.logic.review().seekTime(t);
    });
    connect(&bar_, &SessionPlayerBar::stepBackRequested, this,
            [this] { ctx_.logic.review().stepBack(); });
    connect(&bar_, &SessionPlayerBar::stepForwardRequested, this,
            [this] { ctx_.logic.review().stepForward(); });
    connect(&bar_, &SessionPlayerBar::playPauseRequested, this, [this] { togglePlay(); });
    connect(&bar_, &SessionPlayerBar::speedChanged, this,
            [this](double s) { ctx_.logic.review().setSpeed(s); });
    connect(&bar_, &SessionPlayerBar::closeRequested, this,
            [this] { ctx_.logic.review().close(); });
    connect(&closeAction_, &QAction::triggered, this, [this] { ctx_.logic.review().close(); });
}

void SessionController::togglePlay() {
    SessionReviewLogic& review = ctx_.logic.review();
    if (!review.active()) return;
    if (review.playing())
        review.pause();
    else
        review.play(bar_.speed());
}

void SessionController::showCursor() {
    const SessionReviewLogic& r = ctx_.logic.review();
    if (!r.active()) return;
    bar_.setPosition(r.player().timeS(), r.player().frame(), qstr(r.positionText()));
}

void SessionController::openSessionFile() {
    const QString path = ctx_.dialogs.openPath(
        "Open session", "Session logs (*.jsonl *.jsonl.gz *.recording);;All files (*)",
        qstr(ctx_.logic.run().sessionsFolder()));
    if (!path.isEmpty()) openSession(path);
}

QString SessionController::openSession(const QString& path) {
    const Status s = ctx_.logic.openSession(path.toStdString());
    if (!s.ok()) {
        const QString why = qstr(s.error().message);
        ctx_.message("Session not opened: " + why, 15000);
        return why;
    }
    const SessionReviewLogic& r = ctx_.logic.review();
    ctx_.message(QString("Session opened: %1 frames, %2 s")
                     .arg(r.player().frames())
                     .arg(r.player().durationS(), 0, 'f', 2),
                 10000);
    return {};
}

}  // namespace vrcm
