#pragma once
// A coloured dot with a short text ("Tracker: OK" in green, "out of view" in amber, ...),
// for the status bar and the Devices panel.
#include <QWidget>

class QLabel;

namespace vrcm {

class StatusIndicator : public QWidget {
    Q_OBJECT
public:
    enum class Level { Off, Ok, Warning, Error };
    explicit StatusIndicator(const QString& text = {}, QWidget* parent = nullptr);
    void setStatus(Level level, const QString& text);
    Level level() const { return level_; }
    QString text() const;
    static QColor colourFor(Level level);

private:
    QLabel* dot_;
    QLabel* text_;
    Level level_ = Level::Off;
};

}  // namespace vrcm
