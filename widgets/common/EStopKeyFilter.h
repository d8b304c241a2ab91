#pragma once
// The emergency stop's keys, application-wide. Installed on the QApplication, this filter sees
// every key press before any window, dialog, popup menu or shortcut does, so F12 stops the
// robot from every window, a modal dialog's nested event loop included. (Qt's
// ApplicationShortcut does not: a shortcut whose window is under a modal dialog never fires.)
// Esc stops too, in the main window (`home`) only: in a dialog or a popup it keeps its usual
// meaning (close it), so closing a dialog never halts a run by surprise.
// It only emits emergencyStopRequested(); the owner halts the robot. The key is consumed.
#include <QObject>
#include <QPointer>

class QWidget;

namespace vrcm {

class EStopKeyFilter : public QObject {
    Q_OBJECT
public:
    // Installs itself on the application; removed when destroyed.
    explicit EStopKeyFilter(QWidget* home, QObject* parent = nullptr);
    ~EStopKeyFilter() override;

signals:
    void emergencyStopRequested();

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    bool isStopKey(QObject* watched, int key, Qt::KeyboardModifiers modifiers) const;
    QPointer<QWidget> home_;
    // A key press comes twice: first as ShortcutOverride (before the shortcut map), then as
    // KeyPress. The stop acts on the first; the KeyPress that follows it is swallowed.
    int overriddenKey_ = 0;
};

}  // namespace vrcm
