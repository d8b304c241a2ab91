#include "devices/files/ResultsTable.h"

#include <cmath>
#include <vector>

#include "control/core/Text.h"
#include "devices/files/Csv.h"

namespace vrcm {

double exportTidy(double v) {
    double out = v;
    return std::isfinite(v) && parseNumber(significant(v, 9), out) ? out : v;
}

std::string exportFigure(double v) { return shortest(exportTidy(v)); }

namespace {
std::string line(const std::vector<std::string>& fields) {
    std::string out;
    for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
    return out + '\n';
}
}  // namespace

std::string resultsTableHeader() {
    return line({"run",
                 "time",
                 "scenario",
                 "workflow",
                 "strategy",
                 "heuristic",
                 "calibration",
                 "status",
                 "converged",
                 "rotation_steps",
                 "coarse_rotation_steps",
                 "translation_steps",
                 "insertion_steps",
                 "initial_angle_error_deg",
                 "initial_target_displacement_mm",
                 "angle_error_deg",
                 "entry_error_mm",
                 "target_displacement_mm",
                 "sim_time_s",
                 "compute_time_ms",
                 "message",
                 "seed",
                 "entry_x_mm",
                 "entry_y_mm",
                 "entry_z_mm",
                 "target_x_mm",
                 "target_y_mm",
                 "target_z_mm",
                 "session_log"});
}

std::string resultsTableLine(const RunResult& r, const ResultsTableRow& row) {
    const auto truth = [&](double v) { return r.haveTruth ? exportFigure(v) : std::string(); };
    std::vector<std::string> f = {std::to_string(row.number),
                                  csvField(row.time),
                                  csvField(r.scenario),
                                  toString(r.workflow),
                                  toString(r.strategy),
                                  toString(r.heuristic),
                                  csvField(row.calibration),
                                  toString(r.status),
                                  r.converged ? "true" : "false",
                                  std::to_string(r.steps.rotation),
                                  std::to_string(r.steps.coarseRotation),
                                  std::to_string(r.steps.translation),
                                  std::to_string(r.steps.insertion),
                                  truth(r.initialAngleErrorDeg),
                                  truth(r.initialTargetDisplacementMm),
                                  truth(r.finalAngleErrorDeg),
                                  truth(r.finalEntryErrorMm),
                                  truth(r.finalTargetDisplacementMm),
                                  exportFigure(r.simTimeS),
                                  significant(r.computeTimeMs, 6),
                                  csvField(r.message)};
    // What a reader needs to run it again: the seed (empty when none) and the plan.
    f.push_back(row.seed ? std::to_string(*row.seed) : std::string());
    for (int k = 0; k < 6; ++k) {
        const Vector3d& p = k < 3 ? (row.plan ? row.plan->entryMm : Vector3d::Zero())
                                  : (row.plan ? row.plan->targetMm : Vector3d::Zero());
        f.push_back(row.plan ? exportFigure(p[k % 3]) : std::string());
    }
    f.push_back(csvField(row.sessionLog));  // the run's whole record (docs/session-log.md)
    return line(f);
}

}  // namespace vrcm
