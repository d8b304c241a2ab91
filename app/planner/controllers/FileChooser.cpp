#include "app/planner/controllers/FileChooser.h"

#include <QFileDialog>
#include <QFileInfo>

namespace vrcm {

QString FileChooser::openPath(const QString& title, const QString& filter) {
    const QString path = QFileDialog::getOpenFileName(parent_, title, lastFolder_, filter);
    if (!path.isEmpty()) lastFolder_ = QFileInfo(path).absolutePath();
    return path;
}

QString FileChooser::savePath(const QString& title, const QString& name, const QString& filter) {
    const QString path =
        QFileDialog::getSaveFileName(parent_, title, lastFolder_.isEmpty() ? name : lastFolder_ + "/" + name, filter);
    if (!path.isEmpty()) lastFolder_ = QFileInfo(path).absolutePath();
    return path;
}

}  // namespace vrcm
