#include "app/planner/logic/PlanningLogic.h"

#include <nlohmann/json.hpp>

#include "app/planner/logic/TextFiles.h"
#include "devices/files/AtomicFile.h"

namespace vrcm {

namespace {

using nlohmann::json;

bool readPoint(const json& v, Vector3d& out) {
    if (!v.is_array() || v.size() != 3) return false;
    for (std::size_t i = 0; i < 3; ++i) {
        if (!v[i].is_number()) return false;
        out[static_cast<int>(i)] = v[i].get<double>();
    }
    return out.allFinite();
}

}  // namespace

void PlanningLogic::setScenario(const Scenario& s) {
    haveScenario_ = true;
    robot_ = s.robot;
    plan_.entryMm = s.plan.entryMm;
    plan_.targetMm = s.plan.targetMm;
    const Vector3d n = s.plan.entryMm - s.plan.targetMm;
    haveSkin_ = n.norm() > 0;
    skinPointMm_ = s.plan.entryMm;
    skinNormal_ = haveSkin_ ? Vector3d(n.normalized()) : Vector3d::UnitZ();
}

std::string PlanningLogic::reachProblem(const Plan& plan) const {
    if (!haveScenario_) return {};
    return planReachProblem(robot_, plan);
}

SearchSpace PlanningLogic::searchSpace(HeuristicKind kind) const {
    SearchSpace s;
    const bool cross = kind == HeuristicKind::Cross;
    s.title = cross ? "cross product, sin θ" : "d_normal (mm), tip at entry";
    s.plotTitle = cross ? "Heuristic (sin θ)" : "Heuristic (d_normal, mm)";
    if (!haveScenario_) return s;
    s.map = heuristicMap(robot_, plan_, kind);
    s.solutions = alignmentSolutions(robot_, plan_);
    return s;
}

Vector3d PlanningLogic::stageAxesOriginMm() const {
    const Vector3d n0 = plan_.entryMm - plan_.targetMm;
    const Vector3d n = n0.norm() > 0 ? Vector3d(n0.normalized()) : Vector3d::UnitZ();
    const Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    return plan_.entryMm + 70.0 * e1 + 45.0 * e2 + 10.0 * n;
}

Result<Plan> PlanningLogic::parsePlanJson(const std::string& text, const std::string& origin) {
    const Error bad{ErrorKind::BadInput, origin + ": expected entry_mm and target_mm, three numbers each"};
    const json doc = json::parse(text, nullptr, false);
    if (doc.is_discarded() || !doc.is_object()) return bad;
    const json& o = doc.contains("plan") ? doc["plan"] : doc;  // a scenario file: its plan
    if (!o.is_object() || !o.contains("entry_mm") || !o.contains("target_mm")) return bad;
    Plan p;
    if (!readPoint(o["entry_mm"], p.entryMm) || !readPoint(o["target_mm"], p.targetMm)) return bad;
    return p;
}

std::string PlanningLogic::planToJson(const Plan& p) {
    const json o = {{"entry_mm", {p.entryMm.x(), p.entryMm.y(), p.entryMm.z()}},
                    {"target_mm", {p.targetMm.x(), p.targetMm.y(), p.targetMm.z()}}};
    return o.dump(4) + "\n";
}

Result<Plan> PlanningLogic::readPlanFile(const std::string& path) {
    Result<std::string> text = readTextFile(path);
    if (!text) return text.error();
    return parsePlanJson(*text, fileNameOf(path));
}

Status PlanningLogic::writePlanFile(const std::string& path, const Plan& plan) {
    return writeFileAtomically(path, planToJson(plan));
}

}  // namespace vrcm
