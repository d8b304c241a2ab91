#pragma once
// The results table as CSV: one header line and one line a run, the same columns wherever a
// run's result is written as a table (the planner's Results > Export CSV, `vrcm export-sequence
// --result-csv`). True errors are empty without a ground truth; figures have 9 significant
// digits, written as the shortest text that reads back to them (exportFigure: no float noise
// such as 0.11803399999999999); text fields are quoted as csvField() does.
#include <optional>
#include <string>

#include "control/workflow/RunTypes.h"

namespace vrcm {

// What a table row knows of a run beyond its RunResult.
struct ResultsTableRow {
    int number = 1;                          // the run's number in its session
    std::string time;                        // when it ran (the planner: local time of day)
    std::string calibration;                 // "calibrated", "ideal", a calibration source
    std::optional<unsigned long long> seed;  // the simulated world's, when it restarted
    std::optional<Plan> plan;
    std::string sessionLog;  // the run's session log, "" when none
};

std::string resultsTableHeader();
std::string resultsTableLine(const RunResult& r, const ResultsTableRow& row);

// A figure as exported: 9 significant digits (exportTidy), then the shortest text reading back
// to that (exportFigure). Non-finite figures are left as they are.
double exportTidy(double v);
std::string exportFigure(double v);

}  // namespace vrcm
