#include "app/planner/controllers/Dialogs.h"

#include <QVBoxLayout>

#include <QPushButton>

#include <QListWidget>

#include <QLabel>

#include <QDialogButtonBox>

#include <QFileDialog>
#include <QFileInfo>

#include "widgets/common/EStopDialog.h"

namespace vrcm {

Dialogs::Dialogs(QWidget* parent, std::function<void()> emergencyStop)
    : parent_(parent), emergencyStop_(std::move(emergencyStop)) {}

EStopDialog* Dialogs::wire(EStopDialog* d) {
    QObject::connect(d, &EStopDialog::emergencyStopRequested, d, [this] {
        if (emergencyStop_) emergencyStop_();
    });
    return d;
}

QString Dialogs::runFileDialog(const QString& title, const QString& start, const QString& filter,
                               FileChoice choice) {
    const bool save = choice == FileChoice::Save;
    auto* files = new QFileDialog(nullptr, title, start, filter);
    files->setObjectName("fileDialog");
    files->setAcceptMode(save ? QFileDialog::AcceptSave : QFileDialog::AcceptOpen);
    files->setFileMode(save                           ? QFileDialog::AnyFile
                       : choice == FileChoice::Folder ? QFileDialog::Directory
                                                      : QFileDialog::ExistingFile);
    if (choice == FileChoice::Folder) files->setOption(QFileDialog::ShowDirsOnly, true);
    files->setOption(QFileDialog::DontConfirmOverwrite, true);  // asked below, in a frame with an E-STOP
    QPointer<EStopDialog> frame = wire(EStopDialog::files(files, parent_));
    frame->setObjectName(save                           ? "saveFileDialog"
                         : choice == FileChoice::Folder ? "openFolderDialog"
                                                        : "openFileDialog");
    frame->setWindowModality(Qt::WindowModal);
    QString path;
    for (;;) {
        const int r = frame->exec();
        if (!frame) return {};  // the window went away meanwhile
        if (r != QDialog::Accepted || files->selectedFiles().isEmpty()) break;
        path = files->selectedFiles().first();
        if (!save || !QFileInfo::exists(path)) break;
        bool replace = false;
        QPointer<EStopDialog> q = wire(EStopDialog::message(
            QStyle::SP_MessageBoxQuestion, title, QFileInfo(path).fileName() + " already exists. Replace it?",
            {{"replace", "Replace", true}, {"keep", "Cancel", false}}, parent_));
        q->setObjectName("replaceFileQuestion");
        q->setWindowModality(Qt::WindowModal);
        replace = q->exec() == QDialog::Accepted;
        delete q.data();
        if (!frame) return {};
        if (replace) break;
        path.clear();
        files->show();  // choose again
    }
    delete frame.data();
    if (!path.isEmpty() && choice != FileChoice::Folder)
        lastFolder_ = QFileInfo(path).absolutePath();
    return path;
}

QString Dialogs::openPath(const QString& title, const QString& filter, const QString& start) {
    return runFileDialog(title, start.isEmpty() ? lastFolder_ : start, filter, FileChoice::Open);
}

QString Dialogs::savePath(const QString& title, const QString& name, const QString& filter) {
    return runFileDialog(title, lastFolder_.isEmpty() ? name : lastFolder_ + "/" + name, filter,
                         FileChoice::Save);
}

QString Dialogs::folderPath(const QString& title, const QString& start) {
    return runFileDialog(title, start, QString(), FileChoice::Folder);
}

EStopDialog* Dialogs::inform(const QString& name, const QString& title, const QString& text) {
    if (QPointer<EStopDialog>& open = open_[name]; open) {
        open->raise();
        open->activateWindow();
        return open;
    }
    EStopDialog* d = wire(EStopDialog::message(QStyle::SP_MessageBoxInformation, title, text, {{"ok", "OK", true}}, parent_));
    d->setObjectName(name);
    d->setAttribute(Qt::WA_DeleteOnClose);
    d->setModal(false);
    open_[name] = d;
    d->show();
    return d;
}

EStopDialog* Dialogs::window(const QString& name, const QString& title,
                             const std::function<QWidget*()>& make, QSize size) {
    if (QPointer<EStopDialog>& open = open_[name]; open) {
        open->raise();
        open->activateWindow();
        return open;
    }
    auto* d = wire(new EStopDialog(make(), parent_));
    d->setObjectName(name);
    d->setWindowTitle(title);
    d->setAttribute(Qt::WA_DeleteOnClose);
    d->setModal(false);
    d->resize(size);
    open_[name] = d;
    d->show();
    return d;
}

EStopDialog* Dialogs::warn(const QString& title, const QString& text) {
    EStopDialog* d = wire(EStopDialog::message(QStyle::SP_MessageBoxWarning, title, text, {{"ok", "OK", true}}, parent_));
    d->setObjectName("warning");
    d->setAttribute(Qt::WA_DeleteOnClose);
    d->setModal(false);
    d->show();
    return d;
}

EStopDialog* Dialogs::ask(const QString& name, const QString& title, const QString& text, const QString& yes,
                          const QString& no, std::function<void(bool)> answer) {
    EStopDialog* d = wire(EStopDialog::message(QStyle::SP_MessageBoxQuestion, title, text,
                                               {{"yes", yes, true}, {"no", no, false}}, parent_));
    d->setObjectName(name);
    d->setAttribute(Qt::WA_DeleteOnClose);
    d->setModal(false);
    QObject::connect(d, &QDialog::finished, d, [answer](int r) {
        if (answer) answer(r == QDialog::Accepted);
    });
    d->show();
    return d;
}

EStopDialog* Dialogs::choose(const QString& name, const QString& title, const QString& text,
                             const QStringList& items, const QString& yes,
                             std::function<void(int)> chosen) {
    auto* content = new QWidget;
    auto* layout = new QVBoxLayout(content);
    auto* label = new QLabel(text);
    label->setWordWrap(true);
    layout->addWidget(label);
    auto* list = new QListWidget;
    list->setObjectName("choices");
    list->addItems(items);
    if (!items.isEmpty()) list->setCurrentRow(0);
    layout->addWidget(list, 1);
    auto* buttons = new QDialogButtonBox;
    QPushButton* ok = buttons->addButton(yes, QDialogButtonBox::AcceptRole);
    ok->setObjectName("choose");
    buttons->addButton(QDialogButtonBox::Cancel)->setObjectName("cancel");
    layout->addWidget(buttons);
    EStopDialog* d = window(
        name, title, [content] { return content; }, QSize(560, 320));
    QObject::connect(buttons, &QDialogButtonBox::accepted, d, &QDialog::accept);
    QObject::connect(buttons, &QDialogButtonBox::rejected, d, &QDialog::reject);
    QObject::connect(list, &QListWidget::itemDoubleClicked, d, &QDialog::accept);
    QObject::connect(d, &QDialog::finished, d, [list, chosen](int r) {
        if (r == QDialog::Accepted && chosen && list->currentRow() >= 0) chosen(list->currentRow());
    });
    return d;
}

}  // namespace vrcm
