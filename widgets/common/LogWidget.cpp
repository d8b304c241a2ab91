#include "widgets/common/LogWidget.h"

#include <QTime>

namespace vrcm {

LogWidget::LogWidget(QWidget* parent) : QPlainTextEdit(parent) {
    setObjectName("log");
    setReadOnly(true);
    setMaximumBlockCount(5000);
    QFont f("Monospace");
    f.setStyleHint(QFont::TypeWriter);
    f.setPointSizeF(8.5);
    setFont(f);
    setPlaceholderText("Log: devices, calibrations and runs report here.");
}

void LogWidget::append(Level level, const QString& text) {
    const char* colour = level == Level::Error ? "#c02020" : level == Level::Warning ? "#b07000" : "#303030";
    appendHtml(QString("<span style='color:#888'>%1</span> <span style='color:%2'>%3</span>")
                   .arg(QTime::currentTime().toString("HH:mm:ss"), colour, text.toHtmlEscaped()));
    ++lines_;
}

}  // namespace vrcm
