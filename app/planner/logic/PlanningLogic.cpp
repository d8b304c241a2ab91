#include "app/planner/logic/PlanningLogic.h"

namespace vrcm {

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

const char* toString(PlanPoint p) { return p == PlanPoint::Entry ? "Entry" : "Target"; }

std::string PlanningLogic::lockProblem(const Plan& plan) const {
    for (PlanPoint p : {PlanPoint::Entry, PlanPoint::Target}) {
        const Vector3d& now = p == PlanPoint::Entry ? plan_.entryMm : plan_.targetMm;
        const Vector3d& next = p == PlanPoint::Entry ? plan.entryMm : plan.targetMm;
        if (locked(p) && next != now)
            return std::string(toString(p)) +
                   " is locked: unlock it in Data > Points (its Lock box) to move it.";
    }
    return {};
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

}  // namespace vrcm
