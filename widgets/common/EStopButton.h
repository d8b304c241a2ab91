#pragma once
// The emergency stop: a large red button that is always enabled. It only emits
// stopRequested(), on the press and before anything else (QPushButton's pressed() comes after
// the button has repainted itself down, which under load takes milliseconds); the owner halts
// the robot. Its keys are not a shortcut but an application-wide key filter
// (EStopKeyFilter.h), and every dialog has one of these too (EStopDialog.h), so the stop works
// from every window whatever is open.
#include <QPushButton>

namespace vrcm {

class EStopButton : public QPushButton {
    Q_OBJECT
public:
    explicit EStopButton(QWidget* parent = nullptr);
    // After an E-STOP the button says so until the next run starts.
    void setLatched(bool latched);
    bool latched() const { return latched_; }

signals:
    void stopRequested();

protected:
    void mousePressEvent(QMouseEvent* event) override;

private:
    bool latched_ = false;
};

}  // namespace vrcm
