#include "app/planner/controllers/CalibrationController.h"

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/RunController.h"
#include "widgets/panels/CalibrationPanel.h"

namespace vrcm {

namespace {
CalibrationPanel::Kind card(CalibrationKind k) { return CalibrationPanel::Kind(int(k)); }
CalibrationKind kindOf(CalibrationPanel::Kind k) { return CalibrationKind(int(k)); }
}  // namespace

CalibrationController::CalibrationController(ControllerContext ctx, CalibrationPanel& panel)
    : QObject(&ctx.window), ctx_(ctx), panel_(panel) {
    CalibrationLogic& cal = ctx_.logic.calibration();

    // Panel -> logic.
    connect(&panel_, &CalibrationPanel::runRequested, this, [this](CalibrationPanel::Kind k) {
        const Status s = ctx_.logic.calibration().run(kindOf(k));
        if (!s && !ctx_.logic.jobs().busy())
            panel_.setResult(k, "<span style='color:#c02020'>" + qstr(s.message()).toHtmlEscaped() + "</span>", false);
    });
    connect(&panel_, &CalibrationPanel::accepted, this,
            [this](CalibrationPanel::Kind k) { ctx_.logic.calibration().accept(kindOf(k)); });
    connect(&panel_, &CalibrationPanel::discarded, this,
            [this](CalibrationPanel::Kind k) { ctx_.logic.calibration().discard(kindOf(k)); });
    connect(&panel_, &CalibrationPanel::idealChanged, this,
            [this](bool on) { (void)ctx_.logic.calibration().setIdealSelected(on); });
    connect(&panel_, &CalibrationPanel::saveRequested, this, [this] { saveFile(); });
    connect(&panel_, &CalibrationPanel::loadRequested, this, [this] { loadFile(); });

    // Logic -> panel.
    connect(&cal, &CalibrationLogic::started, this, [this](CalibrationKind k) { panel_.setRunning(card(k), true); });
    connect(&cal, &CalibrationLogic::finished, this,
            [this](CalibrationKind k, bool ok, const QString& html) { panel_.setResult(card(k), html, ok); });
    connect(&cal, &CalibrationLogic::failed, this, [this](CalibrationKind k) { panel_.setRunning(card(k), false); });
    connect(&cal, &CalibrationLogic::accepted, this, [this](CalibrationKind k) { panel_.accept(card(k)); });
    connect(&cal, &CalibrationLogic::discarded, this, [this](CalibrationKind k) { panel_.discard(card(k)); });
    connect(&cal, &CalibrationLogic::idealChanged, this, [this](bool on) { panel_.setIdealSelected(on); });
    connect(&cal, &CalibrationLogic::loaded, this, [this] {
        const CalibrationLogic& c = ctx_.logic.calibration();
        if (c.store().tip) panel_.setAccepted(CalibrationPanel::Pivot, qstr(c.acceptedHtml(CalibrationKind::Pivot)));
        if (c.store().axis) panel_.setAccepted(CalibrationPanel::Spin, qstr(c.acceptedHtml(CalibrationKind::Spin)));
        if (c.store().stage) panel_.setAccepted(CalibrationPanel::Stage, qstr(c.acceptedHtml(CalibrationKind::Stage)));
    });
    const DevicesLogic& dev = ctx_.logic.devices();
    connect(&dev, &DevicesLogic::connected, this,
            [this] { panel_.setIdealAvailable(ctx_.logic.calibration().idealAvailable()); });
    connect(&dev, &DevicesLogic::connectFailed, this, [this] { panel_.setIdealAvailable(false); });
    connect(&dev, &DevicesLogic::disconnected, this, [this] { panel_.setIdealAvailable(false); });
    connect(&ctx_.logic, &PlannerLogic::scenarioChanged, this, [this] { panel_.resetAll(); });
    connect(&ctx_.logic.jobs(), &RunController::jobChanged, this,
            [this](RunController::Job job) { panel_.setEditingEnabled(job == RunController::Job::None); });
}

void CalibrationController::refreshProgress() {
    const CalibrationLogic& cal = ctx_.logic.calibration();
    if (const std::optional<CalibrationKind> k = cal.running()) panel_.setProgress(card(*k), cal.progressPercent());
}

void CalibrationController::loadFile() {
    const QString path = ctx_.dialogs.openPath("Load calibration", "Calibration files (*.json);;All files (*)");
    if (path.isEmpty()) return;
    if (const Status s = ctx_.logic.calibration().load(path.toStdString()); !s)
        ctx_.dialogs.warn("Cannot load calibration", qstr(s.message()));
}

void CalibrationController::saveFile() {
    CalibrationLogic& cal = ctx_.logic.calibration();
    if (!cal.store().anyAccepted()) {
        ctx_.logic.log(LogLevel::Warning, "No accepted calibration to save.");
        return;
    }
    const QString path = ctx_.dialogs.savePath("Save calibration", "calibration.json", "Calibration files (*.json)");
    if (!path.isEmpty()) (void)cal.save(path.toStdString());
}

}  // namespace vrcm
