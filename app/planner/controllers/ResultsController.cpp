#include "app/planner/controllers/ResultsController.h"

#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "widgets/panels/ResultsPanel.h"

namespace vrcm {

ResultsController::ResultsController(ControllerContext ctx, ResultsPanel& panel,
                                     std::function<QString(const QString&)> openSession)
    : QObject(&ctx.window), ctx_(ctx), panel_(panel), openSession_(std::move(openSession)) {
    connect(&ctx_.logic.run(), &RunLogic::finished, this,
            [this](const RunRecord& r) { panel_.addResult(r.result, qstr(r.when), r.number); });
    connect(&panel_, &ResultsPanel::exportCsvRequested, this, [this] { exportHistory(false); });
    connect(&panel_, &ResultsPanel::exportJsonRequested, this, [this] { exportHistory(true); });
    connect(&panel_, &ResultsPanel::clearRequested, this, [this] { askClear(); });
    connect(&panel_, &ResultsPanel::undoClearRequested, this, [this] { undoClear(); });
    connect(&panel_, &ResultsPanel::reviewRequested, this, [this](int row) {
        const std::vector<RunRecord>& records = ctx_.logic.results().records();
        if (row < 0 || row >= static_cast<int>(records.size())) return;
        const RunRecord& r = records[static_cast<std::size_t>(row)];
        if (r.sessionLog.empty()) {
            ctx_.message(QString("Run %1 left no session log to review").arg(r.number), 8000);
            return;
        }
        openSession_(qstr(r.sessionLog));
    });
}

void ResultsController::askClear() {
    const std::size_t n = ctx_.logic.results().records().size();
    if (n == 0) {
        ctx_.message("No results to clear", 3000);
        return;
    }
    ctx_.dialogs.ask(
        "clearResultsQuestion", "Clear results",
        QString("Forget the %1 run%2 of this session's history?\n\nFiles already exported "
                "stay as they are; Undo clear brings the runs back.")
            .arg(n)
            .arg(n == 1 ? "" : "s"),
        "Clear", "Keep", [this](bool yes) {
            if (!yes) return;
            const std::size_t removed = ctx_.logic.results().clear();
            panel_.clearHistory();
            panel_.setUndoClearEnabled(ctx_.logic.results().canRestore());
            ctx_.logic.log(LogLevel::Info, "Results cleared (" + std::to_string(removed) +
                                               " runs); Undo clear brings them back.");
        });
}

void ResultsController::undoClear() {
    ResultsLogic& results = ctx_.logic.results();
    if (!results.canRestore()) return;
    const std::size_t n = results.restoreCleared();
    panel_.clearHistory();
    for (const RunRecord& r : results.records()) panel_.addResult(r.result, qstr(r.when), r.number);
    panel_.setUndoClearEnabled(false);
    ctx_.logic.log(LogLevel::Info, "Results restored (" + std::to_string(n) + " runs).");
}

void ResultsController::exportHistory(bool json) {
    const ResultsLogic& results = ctx_.logic.results();
    if (results.empty()) {
        ctx_.logic.log(LogLevel::Warning, "No results to export yet.");
        return;
    }
    const QString path = ctx_.dialogs.savePath(json ? "Export results (JSON)" : "Export results (CSV)",
                                             json ? "results.json" : "results.csv", json ? "JSON (*.json)" : "CSV (*.csv)");
    if (path.isEmpty()) return;
    const Status s = json ? results.writeJson(path.toStdString()) : results.writeCsv(path.toStdString());
    ctx_.logic.log(s ? LogLevel::Info : LogLevel::Error, s ? "Results exported to " + path.toStdString() : s.message());
}

}  // namespace vrcm
