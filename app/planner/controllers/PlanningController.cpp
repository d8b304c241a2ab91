#include "app/planner/controllers/PlanningController.h"

#include <QStatusBar>

#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunController.h"
#include "devices/files/PlanFile.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/view/ViewWidget.h"

namespace vrcm {

namespace {
ViewWidget::PickMode pickMode(int mode) {
    return mode == 1 ? ViewWidget::PickMode::Entry : mode == 2 ? ViewWidget::PickMode::Target : ViewWidget::PickMode::None;
}
int pickIndex(ViewWidget::PickMode m) {
    return m == ViewWidget::PickMode::Entry ? 1 : m == ViewWidget::PickMode::Target ? 2 : 0;
}
}  // namespace

PlanningController::PlanningController(ControllerContext ctx, PlanningPanel& panel, ViewWidget& view)
    : QObject(&ctx.window), ctx_(ctx), panel_(panel), view_(view) {
    panel_.setReachCheck([this](const Vector3d& e, const Vector3d& t) -> QString {
        Plan p;
        p.entryMm = e;
        p.targetMm = t;
        return qstr(ctx_.logic.planning().reachProblem(p));
    });
    panel_.setLockCheck([this](const Vector3d& e, const Vector3d& t) -> QString {
        Plan p;
        p.entryMm = e;
        p.targetMm = t;
        return qstr(ctx_.logic.planning().lockProblem(p));
    });

    // The panel accepted a plan: the logic's now (the display draws it).
    connect(&panel_, &PlanningPanel::planChanged, this, [this](const Eigen::Vector3d& e, const Eigen::Vector3d& t) {
        Plan p;
        p.entryMm = e;
        p.targetMm = t;
        ctx_.logic.setPlan(p);
    });
    connect(&ctx_.logic, &PlannerLogic::scenarioChanged, this, [this] {
        const Plan& p = ctx_.logic.planning().plan();
        panel_.resetPlan(p.entryMm, p.targetMm);
        // A scenario's plan is taken as it is, but one out of reach is said at once (issue 16
        // defect 5; the logic logs it): in the panel and, seen from any panel, the status bar.
        if (const std::string why = ctx_.logic.planning().reachProblem(p); !why.empty()) {
            const QString text = "The scenario's plan is out of reach: " + qstr(why);
            panel_.showMessage(text, true);
            ctx_.message(text, 15000);
        }
    });
    // A plan set from outside the panel (a BRP navigation target): shown in the fields, and an
    // undo step like any other.
    connect(&ctx_.logic, &PlannerLogic::planChanged, this, [this] {
        const Plan& p = ctx_.logic.planning().plan();
        if (!panel_.hasPlan() || p.entryMm != panel_.entry() || p.targetMm != panel_.target())
            panel_.requestPlan(p.entryMm, p.targetMm, "Navigation target",
                               PlanningPanel::EditKind::Replace);
    });

    connect(&panel_, &PlanningPanel::pickRequested, this, [this](int mode) { setPick(mode); });
    connect(&view_, &ViewWidget::pickModeChanged, this, [this](ViewWidget::PickMode m) {
        panel_.showPickMode(pickIndex(m));
        if (m == ViewWidget::PickMode::Entry) ctx_.message("Click on the skin to place the entry", 6000);
        if (m == ViewWidget::PickMode::Target) ctx_.message("Click on the blue target plane to place the target", 6000);
        // The pick's instruction goes with the pick (picked, cancelled or toggled off).
        if (m == ViewWidget::PickMode::None &&
            ctx_.window.statusBar()->currentMessage().startsWith("Click on the "))
            ctx_.window.statusBar()->clearMessage();
    });
    connect(&view_, &ViewWidget::pointPicked, this, [this](ViewWidget::PickMode m, const Eigen::Vector3d& p) {
        if (m == ViewWidget::PickMode::Entry) panel_.requestPlan(p, panel_.target(), "Pick entry");
        else panel_.requestPlan(panel_.entry(), p, "Pick target");
        view_.setPickMode(ViewWidget::PickMode::None);
    });
    connect(&view_, &ViewWidget::pickMissed, this, [this](const QString& why) {
        panel_.showMessage(why, true);
        ctx_.message(why, 5000);
    });
    connect(&view_, &ViewWidget::handleDropped, this,
            [this](Scene::Handle h, const Eigen::Vector3d&, const Eigen::Vector3d& to) {
                if (h == Scene::Handle::Entry) panel_.requestPlan(to, panel_.target(), "Drag entry");
                else panel_.requestPlan(panel_.entry(), to, "Drag target");
                ctx_.showModule("Planning");
            });
    connect(&panel_, &PlanningPanel::loadPlanRequested, this, [this] { loadPlanFile(); });
    connect(&panel_, &PlanningPanel::savePlanRequested, this, [this] { savePlanFile(); });
    connect(&ctx_.logic.jobs(), &RunController::jobChanged, this, [this](RunController::Job job) {
        panel_.setEditingEnabled(job == RunController::Job::None);
        view_.setEditingEnabled(job == RunController::Job::None);
    });
}

void PlanningController::loadPlanFile() {
    const QString path = ctx_.dialogs.openPath("Load plan", "Plan or scenario files (*.json);;All files (*)");
    if (path.isEmpty()) return;
    // A refusal is said in the panel, the log and the status bar: Load plan is in the File
    // menu, and another module's panel may be the one open (issue 16 defect 6).
    const auto refused = [this, &path](const QString& why) {
        ctx_.logic.log(LogLevel::Warning,
                       "Plan not loaded from " + path.toStdString() + ": " + why.toStdString());
        ctx_.message("Plan not loaded: " + why, 15000);
    };
    const Result<Plan> plan = vrcm::loadPlanFile(path.toStdString());
    if (!plan) {
        const QString why =
            plan.error().kind == ErrorKind::Io ? "Cannot read " + path : qstr(plan.message());
        panel_.showMessage(why, true);
        refused(why);
        return;
    }
    if (panel_.requestPlan(plan->entryMm, plan->targetMm, "Load plan",
                           PlanningPanel::EditKind::Replace))
        ctx_.logic.log(LogLevel::Info, "Plan loaded from " + path.toStdString());
    else
        refused(panel_.message());
}

void PlanningController::savePlanFile() {
    if (!panel_.hasPlan()) return;
    const QString path = ctx_.dialogs.savePath("Save plan", "plan.json", "Plan files (*.json)");
    if (path.isEmpty()) return;
    Plan p;
    p.entryMm = panel_.entry();
    p.targetMm = panel_.target();
    const Status s = vrcm::savePlanFile(path.toStdString(), p);
    ctx_.logic.log(s ? LogLevel::Info : LogLevel::Error, s ? "Plan saved to " + path.toStdString() : s.message());
}

bool PlanningController::cancelPick() {
    if (view_.pickMode() == ViewWidget::PickMode::None) return false;
    view_.setPickMode(ViewWidget::PickMode::None);
    ctx_.message("Pick cancelled", 3000);
    return true;
}

void PlanningController::togglePick(int mode) {
    setPick(view_.pickMode() == pickMode(mode) ? 0 : mode);
}

void PlanningController::setPick(int mode) {
    const PlanPoint point = mode == 1 ? PlanPoint::Entry : PlanPoint::Target;
    if (mode != 0 && ctx_.logic.planning().locked(point)) {
        const QString why =
            QString("Pick %1 refused: %2 is locked (Data > Points): unlock it to move it.")
                .arg(mode == 1 ? "entry" : "target", toString(point));
        panel_.showPickMode(pickIndex(view_.pickMode()));
        panel_.showMessage(why, true);
        ctx_.message(why, 8000);
        ctx_.logic.log(LogLevel::Warning, why.toStdString());
        return;
    }
    view_.setPickMode(pickMode(mode));
}

}  // namespace vrcm
