#include "widgets/common/EStopDialog.h"

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include "widgets/common/EStopButton.h"

namespace vrcm {

EStopDialog::EStopDialog(QWidget* content, QWidget* parent)
    : QDialog(parent), estop_(new EStopButton(this)), content_(content) {
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(estop_);
    layout->addWidget(content_, 1);
    connect(estop_, &EStopButton::stopRequested, this, &EStopDialog::emergencyStopRequested);
}

EStopDialog* EStopDialog::message(QStyle::StandardPixmap icon, const QString& title, const QString& text,
                                  const QVector<Button>& buttons, QWidget* parent) {
    auto* body = new QWidget;
    auto* bl = new QVBoxLayout(body);
    bl->setContentsMargins(0, 6, 0, 0);
    auto* row = new QHBoxLayout;
    auto* iconLabel = new QLabel;
    const int side = body->style()->pixelMetric(QStyle::PM_MessageBoxIconSize, nullptr, body);
    iconLabel->setPixmap(body->style()->standardIcon(icon, nullptr, body).pixmap(side, side));
    iconLabel->setAlignment(Qt::AlignTop);
    auto* textLabel = new QLabel(text);
    textLabel->setObjectName("messageText");
    textLabel->setTextFormat(Qt::PlainText);
    textLabel->setWordWrap(true);
    textLabel->setTextInteractionFlags(Qt::TextSelectableByMouse);
    textLabel->setMinimumWidth(360);
    row->addWidget(iconLabel);
    row->addWidget(textLabel, 1);
    bl->addLayout(row, 1);
    auto* box = new QDialogButtonBox;
    bl->addWidget(box);

    auto* dialog = new EStopDialog(body, parent);
    dialog->setWindowTitle(title);
    for (int i = 0; i < buttons.size(); ++i) {
        const Button& b = buttons[i];
        QPushButton* p = box->addButton(b.text, b.accepts ? QDialogButtonBox::AcceptRole : QDialogButtonBox::RejectRole);
        p->setObjectName(b.name);
        if (i == 0) p->setDefault(true);
        connect(p, &QPushButton::clicked, dialog, b.accepts ? &QDialog::accept : &QDialog::reject);
    }
    return dialog;
}

EStopDialog* EStopDialog::files(QFileDialog* fileDialog, QWidget* parent) {
    fileDialog->setOption(QFileDialog::DontUseNativeDialog, true);
    fileDialog->setWindowFlags(Qt::Widget);
    fileDialog->setSizeGripEnabled(false);
    auto* dialog = new EStopDialog(fileDialog, parent);
    dialog->setWindowTitle(fileDialog->windowTitle());
    // The file dialog ends itself (hides, emits finished) on Open, Save, Cancel or Esc.
    connect(fileDialog, &QDialog::finished, dialog, &QDialog::done);
    dialog->resize(760, 520);
    return dialog;
}

}  // namespace vrcm
