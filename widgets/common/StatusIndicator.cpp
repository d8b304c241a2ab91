#include "widgets/common/StatusIndicator.h"

#include <QHBoxLayout>
#include <QLabel>

namespace vrcm {

StatusIndicator::StatusIndicator(const QString& text, QWidget* parent) : QWidget(parent) {
    auto* l = new QHBoxLayout(this);
    l->setContentsMargins(2, 0, 2, 0);
    l->setSpacing(5);
    dot_ = new QLabel;
    dot_->setFixedSize(12, 12);
    text_ = new QLabel(text);
    l->addWidget(dot_);
    l->addWidget(text_);
    setStatus(Level::Off, text);
}

QColor StatusIndicator::colourFor(Level level) {
    switch (level) {
        case Level::Ok: return QColor(40, 170, 60);
        case Level::Warning: return QColor(235, 160, 20);
        case Level::Error: return QColor(210, 40, 40);
        case Level::Off: break;
    }
    return QColor(150, 150, 150);
}

void StatusIndicator::setStatus(Level level, const QString& text) {
    level_ = level;
    text_->setText(text);
    dot_->setStyleSheet(QString("QLabel { background: %1; border-radius: 6px; border: 1px solid #555; }")
                            .arg(colourFor(level).name()));
}

QString StatusIndicator::text() const { return text_->text(); }

}  // namespace vrcm
