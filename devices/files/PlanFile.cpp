#include "devices/files/PlanFile.h"

#include <nlohmann/json.hpp>

#include <filesystem>

#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/files/StrictJson.h"

namespace vrcm {

namespace {

using nlohmann::json;

// Plan coordinates are held to the scenario file's range for plan points (docs/scenario-format.md).
constexpr double kMaxPlanCoordinateMm = 10000.0;

bool readPoint(const StrictJsonValue& v, Vector3d& out) {
    if (!v.is_array() || v.size() != 3) return false;
    for (std::size_t i = 0; i < 3; ++i) {
        if (!v[i].is_number()) return false;
        out[static_cast<int>(i)] = v[i].get<double>();
    }
    return out.allFinite();
}

json point(const Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

}  // namespace

Result<Plan> parsePlanFile(const std::string& text, const std::string& origin) {
    const Error bad{ErrorKind::BadInput, origin + ": expected entry_mm and target_mm, three numbers each"};
    // Strict JSON first (devices/files/StrictJson.h): size, NUL bytes, nesting, duplicate keys.
    const Result<StrictJsonValue> parsed = parseStrictJson(text, origin);
    if (!parsed) return parsed.error();
    const StrictJsonValue& doc = *parsed;
    if (!doc.is_object()) return bad;
    Plan p;
    if (doc.contains("plan")) {
        // A scenario file: read whole, as File > Open scenario reads it (an unknown key, a
        // wrong type anywhere is refused naming the field), and its plan taken.
        if (!doc["plan"].is_object()) return bad;
        try {
            const Scenario s = parseScenario(text, origin);
            p.entryMm = s.plan.entryMm;
            p.targetMm = s.plan.targetMm;
        } catch (const Failure& f) {
            return f.error();
        } catch (const std::exception& e) {
            return Error{ErrorKind::BadInput, e.what()};
        }
        return p;
    }
    // A plan file holds these two keys and nothing else: a misspelt key is refused, never
    // ignored (as the scenario and calibration files do).
    for (auto it = doc.begin(); it != doc.end(); ++it)
        if (it.key() != "entry_mm" && it.key() != "target_mm")
            return Error{ErrorKind::BadInput, origin + ": " + jsonPathJoin("", it.key()) +
                                                  ": unknown key (expected entry_mm, target_mm)"};
    if (!doc.contains("entry_mm") || !doc.contains("target_mm")) return bad;
    if (!readPoint(doc["entry_mm"], p.entryMm) || !readPoint(doc["target_mm"], p.targetMm))
        return bad;
    if (p.entryMm.cwiseAbs().maxCoeff() > kMaxPlanCoordinateMm || p.targetMm.cwiseAbs().maxCoeff() > kMaxPlanCoordinateMm)
        return Error{ErrorKind::BadInput, origin + ": entry_mm and target_mm must be within [-10000, 10000] mm"};
    return p;
}

Result<Plan> loadPlanFile(const std::string& path) {
    const Result<std::string> text = readTextFile(path);
    if (!text) return text.error();
    return parsePlanFile(*text, std::filesystem::path(path).filename().string());
}

std::string planFileToJson(const Plan& p) {
    return json{{"entry_mm", point(p.entryMm)}, {"target_mm", point(p.targetMm)}}.dump(4) + "\n";
}

Status savePlanFile(const std::string& path, const Plan& plan) { return writeFileAtomically(path, planFileToJson(plan)); }

}  // namespace vrcm
