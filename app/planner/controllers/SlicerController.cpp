#include "app/planner/controllers/SlicerController.h"

#include <QLabel>
#include <QStringList>

#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "devices/slicer/SlicerInbound.h"
#include "widgets/common/EStopDialog.h"
#include "widgets/panels/PlanningPanel.h"

namespace vrcm {

namespace {
QString joined(const std::vector<std::string>& lines) {
    QStringList l;
    for (const std::string& s : lines) l << qstr(s);
    return l.join("\n");
}
}  // namespace

SlicerController::SlicerController(ControllerContext ctx, PlanningPanel& planning,
                                   std::function<QString()> startRun)
    : QObject(&ctx.window), ctx_(ctx), planning_(planning), startRun_(std::move(startRun)) {
    connect(&ctx_.logic, &PlannerLogic::slicerInboundChanged, this, [this] { offer(); });
    connect(&ctx_.logic, &PlannerLogic::slicerStartRequested, this, [this] { askStart(); });
    connect(&ctx_.logic, &PlannerLogic::slicerHaltRequested, this, [this] {
        if (!startQuestion_) return;
        QObject::disconnect(startQuestion_, &QDialog::finished, nullptr, nullptr);  // no answer
        startQuestion_->close();
        ctx_.logic.log(LogLevel::Info, "The question to start from 3D Slicer was withdrawn.");
    });
}

void SlicerController::offer() {
    const QString what = joined(ctx_.logic.slicerInboundLines());
    const std::optional<SlicerPlan> plan = ctx_.logic.slicerPlan();
    if (!plan) {
        const QString text = what + "\n\nWaiting for both Entry and Target before offering a plan.";
        if (notice_ && notice_->isVisible()) {
            if (auto* label = notice_->findChild<QLabel*>("messageText")) label->setText(text);
        } else {
            notice_ = ctx_.dialogs.inform("slicerInboundNotice", "From 3D Slicer", text);
        }
        return;
    }
    if (notice_) notice_->close();
    const Plan present = ctx_.logic.planning().plan();
    if ((present.entryMm - plan->entryMm).norm() < 1e-6 &&
        (present.targetMm - plan->targetMm).norm() < 1e-6) {
        offered_.reset();  // withdrawn unanswered: the plan it showed is no longer what Slicer has
        if (question_) question_->close();
        ctx_.logic.log(LogLevel::Info,
                       "The plan from 3D Slicer is the present plan: nothing to ask.");
        return;
    }
    offered_ = *plan;
    const QString text = "Use the plan from 3D Slicer?\n\n" + what;
    if (question_ && question_->isVisible()) {  // a newer plan while asking (a point dragged in
                                                // Slicer): the same question
        if (auto* label = question_->findChild<QLabel*>("messageText")) label->setText(text);
        return;
    }
    question_ = ctx_.dialogs.ask("slicerPlanQuestion", "Plan from 3D Slicer", text, "Use", "Ignore",
                                 [this](bool use) {
                                     if (offered_) answer(use, *offered_);
                                     offered_.reset();
                                 });
    ctx_.message("3D Slicer sent a plan: use it or ignore it", 8000);
}

void SlicerController::answer(bool use, const SlicerPlan& plan) {
    if (!use) {
        ctx_.logic.log(LogLevel::Info, "The plan from 3D Slicer was ignored.");
        return;
    }
    if (ctx_.logic.jobs().busy()) {
        ctx_.logic.log(LogLevel::Warning,
                       "A run or calibration is under way: the plan from 3D Slicer was not used.");
        return;
    }
    ctx_.showModule("Planning");
    if (planning_.requestPlan(plan.entryMm, plan.targetMm, "Plan from 3D Slicer",
                              PlanningPanel::EditKind::Replace)) {
        ctx_.logic.log(LogLevel::Info, "Plan from 3D Slicer used (" + plan.frame + ").");
    } else {
        ctx_.logic.log(LogLevel::Warning,
                       "The plan from 3D Slicer was refused: " + planning_.message().toStdString());
    }
}

void SlicerController::askStart() {
    if (startQuestion_ && startQuestion_->isVisible()) {
        startQuestion_->raise();
        return;
    }
    const RunChoice& c = ctx_.logic.run().choice();
    startQuestion_ = ctx_.dialogs.ask(
        "slicerStartQuestion", "Start from 3D Slicer?",
        qstr("3D Slicer asks to start a run (" + c.workflow + ", " + c.strategy +
             ").\nStart it now?"),
        "Start", "Do not start", [this](bool start) {
            if (!start) {
                ctx_.logic.log(LogLevel::Info, "3D Slicer's start was declined.");
                return;
            }
            const QString why = startRun_ ? startRun_() : QString("no run to start");
            if (!why.isEmpty()) {
                ctx_.logic.log(LogLevel::Warning,
                               "3D Slicer's start was refused: " + why.toStdString());
                ctx_.message(why, 8000);
            }
        });
}

}  // namespace vrcm
