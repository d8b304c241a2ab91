#pragma once
// What every panel controller of the planner shares: the logic it binds its panel to, the
// window (its status bar for short messages), the dialogs (each with its own E-STOP), and a way
// to bring a module section to the front.
#include <QMainWindow>
#include <QStatusBar>
#include <QString>
#include <functional>

#include "app/planner/controllers/Dialogs.h"
#include "app/planner/logic/PlannerLogic.h"
#include "widgets/common/StatusIndicator.h"

namespace vrcm {

struct ControllerContext {
    PlannerLogic& logic;
    QMainWindow& window;
    Dialogs& dialogs;
    std::function<void(const QString& module)> showModule;

    void message(const QString& text, int ms) const { window.statusBar()->showMessage(text, ms); }
};

inline QString qstr(const std::string& s) { return QString::fromStdString(s); }

}  // namespace vrcm
