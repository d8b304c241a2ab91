#pragma once
// Binds the Devices panel (and the status bar's tracker indicator) to DevicesLogic: the
// scenario chosen, opened or saved, the URLs, Connect and Disconnect, the playback speed and
// the restart switch go to the logic; the connection's progress, the devices' status (polled
// at the display rate) and the loaded scenario come back to the panel.
#include <QObject>

#include "app/planner/controllers/ControllerContext.h"

namespace vrcm {

class DevicesPanel;

class DevicesController : public QObject {
    Q_OBJECT
public:
    DevicesController(ControllerContext ctx, DevicesPanel& panel, StatusIndicator& trackerIndicator);

    // Connects the devices the panel's URLs name: "" or why not (see DevicesLogic).
    QString connectDevices();
    void openScenarioFile();
    void saveScenarioFile();
    // At the display rate: the last tracker sample's status, the robot's state.
    void refreshStatus();

private:
    ControllerContext ctx_;
    DevicesPanel& panel_;
    StatusIndicator& tracker_;
};

}  // namespace vrcm
