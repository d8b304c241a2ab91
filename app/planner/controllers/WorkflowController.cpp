#include "app/planner/controllers/WorkflowController.h"

#include <QSignalBlocker>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "widgets/common/EStopDialog.h"
#include "widgets/panels/WorkflowPanel.h"

namespace vrcm {

namespace {
QVector<ChoiceItem> items(const std::vector<ChoiceInfo>& choices) {
    QVector<ChoiceItem> out;
    for (const ChoiceInfo& c : choices) out.push_back({qstr(c.key), qstr(c.label), qstr(c.tooltip)});
    return out;
}
}  // namespace

WorkflowController::WorkflowController(ControllerContext ctx, WorkflowPanel& panel)
    : QObject(&ctx.window), ctx_(ctx), panel_(panel) {
    panel_.setWorkflows(items(workflowChoices()));
    panel_.setStrategies(items(strategyChoices()));
    panel_.setHeuristics(items(heuristicChoices()));
    QVector<ParameterField> fields;
    for (const ParameterInfo& p : runParameterInfo())
        fields.push_back({qstr(p.key), qstr(p.label), qstr(p.unit), p.minValue, p.maxValue, p.defaultValue, p.integer,
                          qstr(p.help)});
    panel_.setParameterFields(fields);
    pushChoice();

    RunLogic& run = ctx_.logic.run();
    connect(&panel_, &WorkflowPanel::runRequested, this, [this] {
        const QString why = startRun();
        if (!why.isEmpty()) ctx_.message(why, 8000);
    });
    connect(&panel_, &WorkflowPanel::pauseRequested, this, [this] { ctx_.logic.run().pause(); });
    connect(&panel_, &WorkflowPanel::resumeRequested, this, [this] { ctx_.logic.run().resume(); });
    connect(&panel_, &WorkflowPanel::stopRequested, this, [this] { ctx_.logic.run().stop(); });
    connect(&panel_, &WorkflowPanel::choicesChanged, this, [this] { pushChoice(); });

    // The logic's choice (e.g. the scripted mode's) shown in the panel.
    connect(&run, &RunLogic::choiceChanged, this, [this] {
        const RunChoice& c = ctx_.logic.run().choice();
        const QSignalBlocker b(&panel_);
        panel_.setWorkflow(qstr(c.workflow));
        panel_.setStrategy(qstr(c.strategy));
        panel_.setHeuristic(qstr(c.heuristic));
        panel_.setConfirmInsertion(c.confirmInsertion);
        panel_.setInsertAfterAlignment(c.insert);
        for (const auto& [key, value] : c.parameters) panel_.setParameterValue(qstr(key), value);
    });
    connect(&run, &RunLogic::refused, this, [this](const QString& why) { panel_.setRunBlockedReason(why); });
    connect(&run, &RunLogic::started, this, [this] {
        panel_.setRunBlockedReason({});
        panel_.setRunState(WorkflowPanel::RunState::Running);
    });
    connect(&run, &RunLogic::pausedChanged, this, [this](bool p) {
        panel_.setRunState(!ctx_.logic.run().running() ? WorkflowPanel::RunState::Idle
                           : p                          ? WorkflowPanel::RunState::Paused
                                                        : WorkflowPanel::RunState::Running);
    });
    connect(&ctx_.logic.jobs(), &RunController::jobChanged, this, [this](RunController::Job job) {
        if (job == RunController::Job::None) panel_.setRunState(WorkflowPanel::RunState::Idle);
    });
    connect(&run, &RunLogic::insertionRequested, this, [this](double depth) { askInsertion(depth); });
    connect(&run, &RunLogic::finished, this, [this] { closeInsertionQuestion(); });
    connect(&run, &RunLogic::emergencyStopped, this, [this] { closeInsertionQuestion(); });

    // Why a run cannot start, whenever that may have changed.
    const DevicesLogic& dev = ctx_.logic.devices();
    connect(&dev, &DevicesLogic::connected, this, [this] { updateBlockedReason(); });
    connect(&dev, &DevicesLogic::connectFailed, this, [this] { updateBlockedReason(); });
    connect(&dev, &DevicesLogic::disconnected, this, [this] { updateBlockedReason(); });
    connect(&ctx_.logic.calibration(), &CalibrationLogic::changed, this, [this] { updateBlockedReason(); });
    connect(&ctx_.logic, &PlannerLogic::scenarioChanged, this, [this] { updateBlockedReason(); });
    connect(&ctx_.logic, &PlannerLogic::planChanged, this, [this] { updateBlockedReason(); });
    updateBlockedReason();
}

void WorkflowController::pushChoice() {
    RunChoice c;
    c.workflow = panel_.workflow().toStdString();
    c.strategy = panel_.strategy().toStdString();
    c.heuristic = panel_.heuristic().toStdString();
    const QMap<QString, double> values = panel_.parameterValues();
    for (auto it = values.begin(); it != values.end(); ++it) c.parameters[it.key().toStdString()] = it.value();
    c.insert = panel_.insertAfterAlignment();
    c.confirmInsertion = panel_.confirmInsertion();
    ctx_.logic.run().setChoice(c);
}

QString WorkflowController::startRun() {
    pushChoice();
    const Status s = ctx_.logic.run().start();
    return s ? QString() : qstr(s.message());
}

void WorkflowController::togglePause() {
    RunLogic& run = ctx_.logic.run();
    if (!run.running()) return;
    if (run.paused()) run.resume();
    else run.pause();
}

void WorkflowController::updateBlockedReason() {
    if (ctx_.logic.jobs().job() == RunController::Job::None)
        panel_.setRunBlockedReason(qstr(ctx_.logic.run().blockedReason()));
}

void WorkflowController::askInsertion(double depthMm) {
    // Not modal, with its own E-STOP (Dialogs.h); closing it answers "do not insert".
    insertionBox_ = ctx_.dialogs.ask(
        "insertionConfirmation", "Insert the needle?",
        QString("The needle is aligned at the entry.\nInsert %1 mm to the target?").arg(depthMm, 0, 'f', 1), "Insert",
        "Do not insert", [this](bool insert) { ctx_.logic.run().answerInsertion(insert); });
}

void WorkflowController::closeInsertionQuestion() {
    if (insertionBox_) insertionBox_->close();
}

}  // namespace vrcm
