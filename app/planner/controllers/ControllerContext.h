#pragma once
// What every panel controller of the planner shares: the logic it binds its panel to, the
// window (parent of dialogs, its status bar for short messages), the file dialogs, and a way
// to bring a module section to the front.
#include <QMainWindow>
#include <QStatusBar>
#include <QString>
#include <functional>

#include "app/planner/controllers/FileChooser.h"
#include "app/planner/logic/PlannerLogic.h"
#include "widgets/common/StatusIndicator.h"

namespace vrcm {

struct ControllerContext {
    PlannerLogic& logic;
    QMainWindow& window;
    FileChooser& files;
    std::function<void(const QString& module)> showModule;

    void message(const QString& text, int ms) const { window.statusBar()->showMessage(text, ms); }
};

inline QString qstr(const std::string& s) { return QString::fromStdString(s); }

}  // namespace vrcm
