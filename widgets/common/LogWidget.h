#pragma once
// The log at the bottom of the window: timestamped lines, warnings in amber, errors in red.
#include <QPlainTextEdit>

namespace vrcm {

class LogWidget : public QPlainTextEdit {
    Q_OBJECT
public:
    enum class Level { Info, Warning, Error };
    explicit LogWidget(QWidget* parent = nullptr);
    void append(Level level, const QString& text);
    int lineCount() const { return lines_; }

private:
    int lines_ = 0;
};

}  // namespace vrcm
