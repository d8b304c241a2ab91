#pragma once
// Binds the Calibration panel to CalibrationLogic: Run, Accept, Discard, the ideal choice and
// the file buttons go to the logic; each calibration's start, progress (polled at the display
// rate), report, acceptance and the loaded file come back to the panel, whoever caused them
// (the panel or the scripted mode).
#include <QObject>

#include "app/planner/controllers/ControllerContext.h"

namespace vrcm {

class CalibrationPanel;

class CalibrationController : public QObject {
    Q_OBJECT
public:
    CalibrationController(ControllerContext ctx, CalibrationPanel& panel);

    void loadFile();
    void saveFile();
    // At the display rate: the progress of the calibration under way.
    void refreshProgress();

private:
    ControllerContext ctx_;
    CalibrationPanel& panel_;
};

}  // namespace vrcm
