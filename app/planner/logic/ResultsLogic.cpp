#include "app/planner/logic/ResultsLogic.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <ctime>

#include "app/planner/logic/PlannerText.h"
#include "devices/files/AtomicFile.h"
#include "control/core/Text.h"
#include "devices/files/Csv.h"

namespace vrcm {

namespace {

// A figure as exported: 9 significant digits, then the shortest text that reads back to that.
constexpr int kDigits = 9;
double tidy(double v) {
    double out = v;
    return std::isfinite(v) && parseNumber(significant(v, kDigits), out) ? out : v;
}
std::string number(double v) { return shortest(tidy(v)); }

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
    std::string out =
        "run,time,scenario,workflow,strategy,heuristic,calibration,status,converged,rotation_steps,"
        "coarse_rotation_steps,translation_steps,insertion_steps,initial_angle_error_deg,"
        "initial_target_displacement_mm,angle_error_deg,entry_error_mm,target_displacement_mm,"
        "sim_time_s,compute_time_ms,message,"
        "seed,entry_x_mm,entry_y_mm,entry_z_mm,target_x_mm,target_y_mm,target_z_mm,session_log\n";
    for (const RunRecord& rec : records) {
        const RunResult& r = rec.result;
        const auto truth = [&](double v) { return r.haveTruth ? number(v) : std::string(); };
        std::vector<std::string> f = {std::to_string(rec.number),
                                      rec.when,
                                      csvField(r.scenario),
                                      toString(r.workflow),
                                      toString(r.strategy),
                                      toString(r.heuristic),
                                      csvField(rec.calibration),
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
                                      number(r.simTimeS),
                                      significant(r.computeTimeMs, 6),
                                      csvField(r.message)};
        // What a reader needs to run it again: the seed (empty when none) and the plan.
        f.push_back(rec.seed ? std::to_string(*rec.seed) : std::string());
        for (const Vector3d& p : {rec.plan.entryMm, rec.plan.targetMm})
            for (int i = 0; i < 3; ++i) f.push_back(number(p[i]));
        f.push_back(csvField(rec.sessionLog));  // the run's whole record (docs/session-log.md)
        for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
        out += '\n';
    }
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
