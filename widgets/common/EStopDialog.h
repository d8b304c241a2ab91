#pragma once
// A dialog with its own E-STOP on top. The planner opens every dialog through this frame, so
// the emergency stop is one click away whatever is open: a modal dialog takes the mouse from
// every other window, the main window's E-STOP included. The button only emits
// emergencyStopRequested() (on press, not release); the owner halts the robot. The content is
// any widget: a message with buttons (message()), or Qt's own file dialog embedded as a widget
// (its accept or reject ends this dialog with the same result).
#include <QDialog>
#include <QStyle>
#include <QVector>

class QFileDialog;

namespace vrcm {

class EStopButton;

class EStopDialog : public QDialog {
    Q_OBJECT
public:
    EStopDialog(QWidget* content, QWidget* parent);

    // A button of a message: objectName `name`; an accepting button ends the dialog Accepted,
    // any other Rejected.
    struct Button {
        QString name;
        QString text;
        bool accepts = true;
    };
    // A message: the style's `icon`, plain `text`, the buttons in order (the first is the
    // default). Not shown: the caller chooses modality and shows it.
    static EStopDialog* message(QStyle::StandardPixmap icon, const QString& title, const QString& text,
                                const QVector<Button>& buttons, QWidget* parent);
    // Qt's own (never the native) file dialog inside the frame: keys and the E-STOP stay ours.
    static EStopDialog* files(QFileDialog* dialog, QWidget* parent);

    EStopButton* estopButton() const { return estop_; }
    QWidget* content() const { return content_; }

signals:
    void emergencyStopRequested();

private:
    EStopButton* estop_;
    QWidget* content_;
};

}  // namespace vrcm
