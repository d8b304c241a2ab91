#include "app/planner/logic/ResultsLogic.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <ctime>

#include "app/planner/logic/PlannerText.h"
#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ResultsTable.h"

namespace vrcm {

namespace {

double tidy(double v) { return exportTidy(v); }

nlohmann::json point(const Vector3d& p) {
    return nlohmann::json::array({tidy(p.x()), tidy(p.y()), tidy(p.z())});
}

}  // namespace

std::string localTimeOfDay() {
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    localtime_r(&now, &local);
    char text[16];
    std::strftime(text, sizeof text, "%H:%M:%S", &local);
    return text;
}

void ResultsLogic::add(RunRecord record) { records_.push_back(std::move(record)); }
std::size_t ResultsLogic::clear() {
    const std::size_t n = records_.size();
    if (n > 0) cleared_ = std::move(records_);
    records_.clear();
    return n;
}

std::size_t ResultsLogic::restoreCleared() {
    const std::size_t n = cleared_.size();
    records_.insert(records_.begin(), std::make_move_iterator(cleared_.begin()),
                    std::make_move_iterator(cleared_.end()));
    cleared_.clear();
    return n;
}

std::string ResultsLogic::toCsv(const std::vector<RunRecord>& records) {
    std::string out = resultsTableHeader();
    for (const RunRecord& rec : records)
        out += resultsTableLine(rec.result, {rec.number, rec.when, rec.calibration, rec.seed,
                                             rec.plan, rec.sessionLog});
    return out;
}

std::string ResultsLogic::toJson(const std::vector<RunRecord>& records) {
    nlohmann::json runs = nlohmann::json::array();
    for (const RunRecord& rec : records) {
        const RunResult& r = rec.result;
        nlohmann::json o;
        o["run"] = rec.number;
        o["scenario"] = r.scenario;
        o["workflow"] = toString(r.workflow);
        o["strategy"] = toString(r.strategy);
        o["heuristic"] = toString(r.heuristic);
        o["calibration"] = rec.calibration;
        o["status"] = toString(r.status);
        o["converged"] = r.converged;
        o["time"] = rec.when;
        if (!r.message.empty()) o["message"] = r.message;
        if (r.haveTruth) {
            o["initial"] = {{"angle_error_deg", tidy(r.initialAngleErrorDeg)},
                            {"target_displacement_mm", tidy(r.initialTargetDisplacementMm)}};
            o["final"] = {{"angle_error_deg", tidy(r.finalAngleErrorDeg)},
                          {"entry_error_mm", tidy(r.finalEntryErrorMm)},
                          {"target_displacement_mm", tidy(r.finalTargetDisplacementMm)}};
        }
        o["steps"] = {{"rotation", r.steps.rotation}, {"translation", r.steps.translation},
                      {"insertion", r.steps.insertion}};
        o["plan"] = {{"entry_mm", point(rec.plan.entryMm)}, {"target_mm", point(rec.plan.targetMm)}};
        o["seed"] = rec.seed ? nlohmann::json(*rec.seed) : nlohmann::json(nullptr);
        if (!rec.sessionLog.empty()) o["session_log"] = rec.sessionLog;
        o["sim_time_s"] = tidy(r.simTimeS);
        o["compute_time_ms"] = tidy(r.computeTimeMs);
        runs.push_back(o);
    }
    return nlohmann::json{{"runs", runs}}.dump(4) + "\n";
}

Status ResultsLogic::writeCsv(const std::string& path) const { return writeFileAtomically(path, toCsv(records_)); }
Status ResultsLogic::writeJson(const std::string& path) const { return writeFileAtomically(path, toJson(records_)); }

}  // namespace vrcm
