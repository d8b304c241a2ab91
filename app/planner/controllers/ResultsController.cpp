#include "app/planner/controllers/ResultsController.h"

#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "widgets/panels/ResultsPanel.h"

namespace vrcm {

ResultsController::ResultsController(ControllerContext ctx, ResultsPanel& panel)
    : QObject(&ctx.window), ctx_(ctx), panel_(panel) {
    connect(&ctx_.logic.run(), &RunLogic::finished, this,
            [this](const RunRecord& r) { panel_.addResult(r.result, qstr(r.when)); });
    connect(&panel_, &ResultsPanel::exportCsvRequested, this, [this] { exportHistory(false); });
    connect(&panel_, &ResultsPanel::exportJsonRequested, this, [this] { exportHistory(true); });
    connect(&panel_, &ResultsPanel::historyCleared, this, [this] { ctx_.logic.results().clear(); });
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
