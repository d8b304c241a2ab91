#pragma once
// Every dialog of the planner, opened here so that each carries its own E-STOP
// (widgets/common/EStopDialog.h) wired to the station's emergency stop, whatever is open when
// the operator needs it; F12 works in all of them as well (widgets/common/EStopKeyFilter.h).
// - Messages (help, about, warnings) and the insertion question are not modal: the main window
//   and its E-STOP stay usable beside them.
// - File dialogs are Qt's own, never the platform's native one (whose key presses and event
//   loop Qt does not see), window-modal inside the frame; they open in the folder last used
//   (kept in the settings by the main window) and remember the folder of the file chosen. An
//   existing file is only replaced after a question in the same kind of frame.
#include <QPointer>
#include <QSize>
#include <QString>
#include <QStringList>
#include <functional>
#include <map>

class QWidget;

namespace vrcm {

class EStopDialog;

class Dialogs {
public:
    // `emergencyStop` is what every dialog's E-STOP does.
    Dialogs(QWidget* parent, std::function<void()> emergencyStop);

    // "" when cancelled. It opens in `start` when given, else in the folder last used.
    QString openPath(const QString& title, const QString& filter, const QString& start = QString());
    QString savePath(const QString& title, const QString& name, const QString& filter);
    // An existing folder (or one made in the dialog), starting in `start`; "" when cancelled.
    QString folderPath(const QString& title, const QString& start);
    QString lastFolder() const { return lastFolder_; }
    void setLastFolder(const QString& folder) { lastFolder_ = folder; }

    // A non-modal message named `name` (its objectName): shown, or raised if already open.
    EStopDialog* inform(const QString& name, const QString& title, const QString& text);
    EStopDialog* warn(const QString& title, const QString& text);
    // A non-modal window named `name` around `content` (made by `make` only when it is not
    // open already: then it is raised), e.g. the user manual.
    EStopDialog* window(const QString& name, const QString& title,
                        const std::function<QWidget*()>& make, QSize size);
    // A non-modal question: `answer` gets true for `yes`, false for `no` or a close.
    EStopDialog* ask(const QString& name, const QString& title, const QString& text, const QString& yes,
                     const QString& no, std::function<void(bool)> answer);
    // A non-modal choice of one of `items` (a list; the first selected): `chosen` gets its
    // index for `yes` (or a double click), and is not called for a cancel or a close.
    EStopDialog* choose(const QString& name, const QString& title, const QString& text,
                        const QStringList& items, const QString& yes,
                        std::function<void(int)> chosen);

  private:
    EStopDialog* wire(EStopDialog* d);
    enum class FileChoice { Open, Save, Folder };
    QString runFileDialog(const QString& title, const QString& start, const QString& filter,
                          FileChoice choice);
    QWidget* parent_;
    std::function<void()> emergencyStop_;
    QString lastFolder_;
    std::map<QString, QPointer<EStopDialog>> open_;
};

}  // namespace vrcm
