#pragma once
// The emergency stop: a large red button that is always enabled. It only emits pressed();
// the owner halts the robot. Its shortcut (F12 and Esc, application-wide) is set by the owner
// so that one key works everywhere.
#include <QPushButton>

namespace vrcm {

class EStopButton : public QPushButton {
    Q_OBJECT
public:
    explicit EStopButton(QWidget* parent = nullptr);
    // After an E-STOP the button says so until the next run starts.
    void setLatched(bool latched);
    bool latched() const { return latched_; }

private:
    bool latched_ = false;
};

}  // namespace vrcm
