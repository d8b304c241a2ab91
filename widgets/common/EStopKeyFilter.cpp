#include "widgets/common/EStopKeyFilter.h"

#include <QApplication>
#include <QKeyEvent>
#include <QWidget>
#include <QWindow>

namespace vrcm {

EStopKeyFilter::EStopKeyFilter(QWidget* home, QObject* parent) : QObject(parent), home_(home) {
    qApp->installEventFilter(this);
}

EStopKeyFilter::~EStopKeyFilter() {
    if (qApp) qApp->removeEventFilter(this);
}

bool EStopKeyFilter::isStopKey(QObject* watched, int key, Qt::KeyboardModifiers modifiers) const {
    if (key == Qt::Key_F12) return true;  // whatever the modifiers: a stop never depends on Shift
    if (key != Qt::Key_Escape || (modifiers & ~Qt::KeypadModifier) != Qt::NoModifier || !home_) return false;
    // Esc only where it closes nothing: a widget of the main window, or the main window's own
    // QWindow (the first receiver of a key press).
    if (auto* w = qobject_cast<QWidget*>(watched)) return w->window() == home_;
    if (auto* win = qobject_cast<QWindow*>(watched)) return home_->windowHandle() == win;
    return false;
}

bool EStopKeyFilter::eventFilter(QObject* watched, QEvent* event) {
    const QEvent::Type type = event->type();
    if (type != QEvent::ShortcutOverride && type != QEvent::KeyPress && type != QEvent::KeyRelease) return false;
    auto* key = static_cast<QKeyEvent*>(event);
    if (!isStopKey(watched, key->key(), key->modifiers())) return false;
    if (type == QEvent::KeyRelease) return true;
    if (type == QEvent::ShortcutOverride) {
        // Taken here, before any shortcut or widget; the KeyPress that follows is swallowed.
        event->accept();
        overriddenKey_ = key->key();
        if (!key->isAutoRepeat()) emit emergencyStopRequested();
        return true;
    }
    // KeyPress: acted on at its ShortcutOverride, or (a press sent without one) now.
    const bool actedOn = overriddenKey_ == key->key();
    overriddenKey_ = 0;
    if (!actedOn && !key->isAutoRepeat()) emit emergencyStopRequested();
    return true;
}

}  // namespace vrcm
