#include "app/planner/PlanGeometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "control/core/Text.h"
#include "control/heuristic/Heuristic.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm {

namespace {

double wrapDeg(double a) {
    a = std::fmod(a + 180.0, 360.0);
    if (a <= 0.0) a += 360.0;
    return a - 180.0;
}

Matrix3d stageMatrixInBase(const RobotSpec& r) {
    Matrix3d S;
    for (int i = 0; i < 3; ++i) S.col(i) = r.stage.scale[i] * r.stage.axes[static_cast<std::size_t>(i)];
    return S;
}

}  // namespace

std::vector<AlignmentSolution> alignmentSolutions(const RobotSpec& r, const Plan& plan) {
    std::vector<AlignmentSolution> out;
    const Vector3d w = plan.direction();
    const Matrix3d toCarriage = (r.baseToTracker.linear() * r.rcmToCarriage.linear()).transpose();
    const Vector3d wc = toCarriage * w;  // the direction in the RCM frame before alpha, beta
    const Vector3d v = simAxisInRcm(r);
    // x component survives Rx: v.x cos b + v.z sin b = wc.x.
    const double rho = std::hypot(v.x(), v.z());
    if (rho < 1e-12 || std::abs(wc.x()) > rho * (1 + 1e-12)) return out;
    const double phi = std::atan2(v.z(), v.x());
    const double delta = std::acos(std::clamp(wc.x() / rho, -1.0, 1.0));
    const Matrix3d S = stageMatrixInBase(r);
    for (double b : {phi + delta, phi - delta}) {
        const double y1 = v.y();
        const double z1 = -v.x() * std::sin(b) + v.z() * std::cos(b);
        const double a = std::atan2(wc.z(), wc.y()) - std::atan2(z1, y1);
        AlignmentSolution s;
        s.alphaDeg = wrapDeg(radToDeg(a));
        s.betaDeg = wrapDeg(radToDeg(b));
        if (!out.empty() && std::abs(out[0].alphaDeg - s.alphaDeg) < 1e-9 &&
            std::abs(out[0].betaDeg - s.betaDeg) < 1e-9)
            continue;  // the two roots coincide
        s.withinRotationLimits = r.rotationStage.alphaLimitsDeg.contains(s.alphaDeg) &&
                                 r.rotationStage.betaLimitsDeg.contains(s.betaDeg);
        // Tip on the entry: R_base (S q + t_arm + R_arm R_rot tip) + t_base = entry.
        const Matrix3d rot = rotX(degToRad(s.alphaDeg)) * rotY(degToRad(s.betaDeg));
        const Vector3d rhs = r.baseToTracker.linear().transpose() * (plan.entryMm - r.baseToTracker.translation()) -
                             r.rcmToCarriage.translation() - r.rcmToCarriage.linear() * (rot * r.needle.tipMm);
        s.stageMm = S.lu().solve(rhs);
        s.withinStageLimits = true;
        for (int i = 0; i < 3; ++i)
            s.withinStageLimits = s.withinStageLimits && r.stage.limitsMm[static_cast<std::size_t>(i)].contains(s.stageMm[i]);
        out.push_back(s);
    }
    return out;
}

std::string planReachProblem(const RobotSpec& r, const Plan& plan) {
    const std::vector<AlignmentSolution> sols = alignmentSolutions(r, plan);
    const auto rotationOk = [](const AlignmentSolution& s) { return s.withinRotationLimits; };
    const bool anyRotation = std::any_of(sols.begin(), sols.end(), rotationOk);
    const std::string rotationProblem =
        sols.empty()
            ? "No rotation of the rotation stage points the needle along this path."
            : format(
                  "Path direction out of reach: aligning needs alpha %.1f / beta %.1f deg, outside "
                  "the "
                  "rotation stage's limits (alpha %.0f to %.0f deg, beta %.0f to %.0f deg).",
                  sols[0].alphaDeg, sols[0].betaDeg, r.rotationStage.alphaLimitsDeg.min,
                  r.rotationStage.alphaLimitsDeg.max, r.rotationStage.betaLimitsDeg.min,
                  r.rotationStage.betaLimitsDeg.max);

    // The insertion stage travels along the needle, so what it limits is the path's length.
    // Whether that length is depth or sideways distance is told against the needle's axis with
    // the rotation stage at zero (the robot's "straight down"): a target far to the side of the
    // entry is out of reach for its lateral offset, and saying "too deep" would send the user
    // looking in the wrong direction (issue 16).
    const double length = plan.depthMm();
    const Range& ins = r.insertion.limitsMm;
    if (length > ins.max) {
        const Vector3d down =
            (r.baseToTracker.linear() * r.rcmToCarriage.linear() * simAxisInRcm(r)).normalized();
        const Vector3d path = plan.targetMm - plan.entryMm;
        const double deep = path.dot(down);
        const double side = (path - deep * down).norm();
        std::string why;
        if (side > std::abs(deep))
            why = format(
                "Target too far to the side: it is %.1f mm from the entry (%.1f mm to the side, "
                "%.1f mm "
                "deep), but the insertion stage reaches %.1f mm along the needle.",
                length, side, deep, ins.max);
        else if (deep >= 0)
            why = format(
                "Target too deep: %.1f mm from the entry (%.1f mm deep, %.1f mm to the side), but "
                "the "
                "insertion stage reaches %.1f mm.",
                length, deep, side, ins.max);
        else
            why = format(
                "Target too far from the entry, and above it: %.1f mm away (%.1f mm against the "
                "needle's direction, %.1f mm to the side), but the insertion stage reaches %.1f "
                "mm.",
                length, -deep, side, ins.max);
        if (!anyRotation) why += " " + rotationProblem;
        return why;
    }
    if (!anyRotation) return rotationProblem;
    double bestExcess = HUGE_VAL;
    std::string best;
    for (const AlignmentSolution& s : sols) {
        if (!s.withinRotationLimits) continue;
        if (s.withinStageLimits) return {};
        for (int i = 0; i < 3; ++i) {
            const Range& lim = r.stage.limitsMm[static_cast<std::size_t>(i)];
            const double excess = std::max(lim.min - s.stageMm[i], s.stageMm[i] - lim.max);
            if (excess > 0 && excess < bestExcess) {
                bestExcess = excess;
                best = format(
                    "Entry out of the stage's reach: stage axis %d would have to go to %.1f mm "
                    "(its range is %.0f to %.0f mm).",
                    i + 1, s.stageMm[i], lim.min, lim.max);
            }
        }
    }
    return best;
}

HeuristicMap heuristicMap(const RobotSpec& r, const Plan& plan, HeuristicKind kind, int maxSamples) {
    const Range al = r.rotationStage.alphaLimitsDeg, be = r.rotationStage.betaLimitsDeg;
    // About one sample per degree, capped.
    const int na = std::clamp(int(std::ceil(al.max - al.min)) + 1, 2, std::max(2, maxSamples));
    const int nb = std::clamp(int(std::ceil(be.max - be.min)) + 1, 2, std::max(2, maxSamples));
    const NeedleAtAngles needle = [&r](double a, double b) { return simNeedleAt(r, a, b); };
    HeuristicMapSpec spec;
    spec.kind = kind;
    spec.tip = TipHeld::AtEntry;
    return vrcm::heuristicMap(needle, plan, spec, axisByCount(al.min, al.max, na), axisByCount(be.min, be.max, nb));
}

}  // namespace vrcm
