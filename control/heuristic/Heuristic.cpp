#include "control/heuristic/Heuristic.h"

#include <algorithm>
#include <cmath>

#include "control/heuristic/ErrorPropagation.h"

namespace vrcm {

NeedleMeasurement measureNeedle(const Pose& sensorToTracker, const ControllerKnowledge& k) {
    NeedleMeasurement n;
    n.tipMm = sensorToTracker * k.tipInSensorMm;
    n.baseMm = sensorToTracker * k.baseInSensorMm;
    return n;
}

double crossProductRaw(const NeedleMeasurement& n, const Plan& plan) {
    const Vector3d a = n.baseMm - n.tipMm;
    const Vector3d b = plan.entryMm - plan.targetMm;
    return a.cross(b).norm();
}

double crossProductNormalised(const NeedleMeasurement& n, const Plan& plan) {
    const Vector3d a = n.baseMm - n.tipMm;
    const Vector3d b = plan.entryMm - plan.targetMm;
    return a.cross(b).norm() / (a.norm() * b.norm());
}

double tipToEntryDistance(const NeedleMeasurement& n, const Plan& plan) {
    return (n.tipMm - plan.entryMm).norm();
}

double needleLineToTargetDistance(const NeedleMeasurement& n, const Plan& plan) {
    const Vector3d u = n.direction();
    return (plan.targetMm - n.tipMm).cross(u).norm();
}

bool isWrongWay(HeuristicKind kind, const NeedleMeasurement& n, const Plan& plan) {
    const Vector3d u = n.direction();
    if (kind == HeuristicKind::Cross) return u.dot(plan.direction()) < 0.0;
    return (plan.targetMm - n.tipMm).dot(u) < 0.0;
}

Evaluation evaluateHeuristic(HeuristicKind kind, const Pose& sensorToTracker, const Plan& plan,
                             const ControllerKnowledge& k, double positionStdErrMm,
                             double rotationStdErrDeg) {
    Evaluation e;
    e.needle = measureNeedle(sensorToTracker, k);
    const Vector3d u = e.needle.direction();
    e.wrongWay = isWrongWay(kind, e.needle, plan);
    e.haveOrientation = true;
    e.orientation = sensorToTracker.linear();
    e.orientationSigmaDeg = rotationStdErrDeg;
    // Per-axis standard errors of the mean pose.
    const double sigmaT = positionStdErrMm / std::sqrt(3.0);
    const double sigmaPhi = degToRad(rotationStdErrDeg) / std::sqrt(3.0);
    if (kind == HeuristicKind::Cross) {
        const Vector3d w = plan.direction();
        e.value = crossProductNormalised(e.needle, plan);
        e.objective = e.wrongWay ? 2.0 - e.value : e.value;
        e.residual = u - w;
        e.aim = w;
        e.residualSigma = sigmaPhi;
        const double first = sigmaPoseModel(HeuristicFunction::CrossNormalised, sensorToTracker,
                                            k, plan, positionStdErrMm, rotationStdErrDeg);
        e.objectiveSigma = std::max(first, sigmaPhi);
        e.angleSigmaDeg = radToDeg(e.objectiveSigma);
        e.angleDeg = angleBetweenDeg(u, w);
    } else {
        const Vector3d v = plan.targetMm - e.needle.tipMm;
        e.value = needleLineToTargetDistance(e.needle, plan);
        e.objective = e.wrongWay ? 2.0 * v.norm() - e.value : e.value;
        e.residual = v - v.dot(u) * u;
        e.aim = v.norm() > 0.0 ? Vector3d(v.normalized()) : u;
        const Vector3d lever = e.needle.tipMm - sensorToTracker.translation();
        const double sigmaTip = std::sqrt(sigmaT * sigmaT + sigmaPhi * sigmaPhi * lever.squaredNorm());
        e.residualSigma = std::sqrt(sigmaTip * sigmaTip + sigmaPhi * sigmaPhi * v.squaredNorm());
        const double first = sigmaPoseModel(HeuristicFunction::LineToTarget, sensorToTracker, k,
                                            plan, positionStdErrMm, rotationStdErrDeg);
        e.objectiveSigma = std::max(first, e.residualSigma);
        e.angleSigmaDeg = radToDeg(e.objectiveSigma / std::max(v.norm(), 1e-9));
        e.angleDeg = v.norm() > 0.0 ? angleBetweenDeg(u, v) : 0.0;
    }
    return e;
}

}  // namespace vrcm
