#include "app/cli/RunReport.h"

#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

#include "devices/session/SessionLog.h"

namespace vrcm::cli {

RunReport reportRun(const RunResult& r) {
    using Json = nlohmann::ordered_json;
    Json j = Json::parse(runResultJson(r));  // the contract's object, fields in order
    std::vector<std::string> nonFinite;
    // Each figure that is not finite becomes null (runResultJson writes the session log's 0.0).
    const auto figure = [&](Json& slot, double v, const char* name) {
        if (std::isfinite(v)) return;
        slot = nullptr;
        nonFinite.emplace_back(name);
    };
    figure(j["initial"]["angle_error_deg"], r.initialAngleErrorDeg, "initial.angle_error_deg");
    figure(j["initial"]["target_displacement_mm"], r.initialTargetDisplacementMm, "initial.target_displacement_mm");
    figure(j["final"]["angle_error_deg"], r.finalAngleErrorDeg, "final.angle_error_deg");
    figure(j["final"]["entry_error_mm"], r.finalEntryErrorMm, "final.entry_error_mm");
    figure(j["final"]["target_displacement_mm"], r.finalTargetDisplacementMm, "final.target_displacement_mm");
    figure(j["sim_time_s"], r.simTimeS, "sim_time_s");
    figure(j["compute_time_ms"], r.computeTimeMs, "compute_time_ms");

    RunReport rep;
    rep.status = toString(r.status);
    rep.message = r.message;
    rep.converged = r.converged && nonFinite.empty();
    rep.ok = r.status == RunStatus::Ok && nonFinite.empty();
    if (r.status == RunStatus::Ok && !nonFinite.empty()) {
        rep.status = "non-finite";
        rep.message.clear();
        for (const std::string& n : nonFinite) rep.message += (rep.message.empty() ? "" : ", ") + n;
        rep.message += nonFinite.size() == 1 ? " is not a finite number" : " are not finite numbers";
    }
    j["status"] = rep.status;
    j["converged"] = rep.converged;
    // The excursion bound (contract, Additions 2026-12-15; docs/controller.md): appended, every
    // other member as before, the excursion from the resting point after the contract's three.
    // Without ground truth the true figures are omitted; a run with no Virtual RCM phase
    // (Align/Move) reports 0 for every figure.
    Json safety;
    safety["bound_mm"] = r.excursionBoundMm;
    if (r.haveTruth) safety["max_excursion_mm"] = r.maxExcursionMm;
    safety["max_estimated_excursion_mm"] = r.maxEstimatedExcursionMm;
    if (r.haveTruth) safety["max_excursion_from_rest_mm"] = r.maxExcursionFromRestMm;
    for (auto& [key, value] : safety.items())
        if (!std::isfinite(value.get<double>())) value = nullptr;
    j["safety"] = safety;
    rep.json = j.dump();
    return rep;
}

}  // namespace vrcm::cli
