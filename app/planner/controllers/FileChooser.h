#pragma once
// The file dialogs of the planner's controllers: they open in the folder last used (kept in
// the settings by the main window) and remember the folder of the file chosen.
#include <QString>

class QWidget;

namespace vrcm {

class FileChooser {
public:
    explicit FileChooser(QWidget* parent) : parent_(parent) {}
    // "" when cancelled.
    QString openPath(const QString& title, const QString& filter);
    QString savePath(const QString& title, const QString& name, const QString& filter);
    QString lastFolder() const { return lastFolder_; }
    void setLastFolder(const QString& folder) { lastFolder_ = folder; }

private:
    QWidget* parent_;
    QString lastFolder_;
};

}  // namespace vrcm
