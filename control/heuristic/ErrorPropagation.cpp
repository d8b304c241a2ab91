#include "control/heuristic/ErrorPropagation.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace vrcm {

const char* toString(HeuristicFunction f) {
    switch (f) {
        case HeuristicFunction::CrossRaw: return "cross-raw";
        case HeuristicFunction::CrossNormalised: return "cross-normalised";
        case HeuristicFunction::TipToEntry: return "distance-d";
        case HeuristicFunction::LineToTarget: return "distance-d_normal";
    }
    return "?";
}

double heuristicFunction(HeuristicFunction f, const NeedleMeasurement& n, const Plan& plan) {
    switch (f) {
        case HeuristicFunction::CrossRaw: return crossProductRaw(n, plan);
        case HeuristicFunction::CrossNormalised: return crossProductNormalised(n, plan);
        case HeuristicFunction::TipToEntry: return tipToEntryDistance(n, plan);
        case HeuristicFunction::LineToTarget: return needleLineToTargetDistance(n, plan);
    }
    return 0.0;
}

Gradient6 gradientTipBase(HeuristicFunction f, const NeedleMeasurement& n, const Plan& plan) {
    Gradient6 g = Gradient6::Zero();
    constexpr double kTiny = 1e-300;
    switch (f) {
        case HeuristicFunction::CrossRaw:
        case HeuristicFunction::CrossNormalised: {
            // h = |a x b|, a = base - tip, b = entry - target: dh/da = (b x c) / h.
            const Vector3d a = n.baseMm - n.tipMm;
            const Vector3d b = plan.entryMm - plan.targetMm;
            const Vector3d c = a.cross(b);
            const double h = c.norm();
            if (h <= kTiny) return g;
            Vector3d dA = b.cross(c) / h;
            if (f == HeuristicFunction::CrossNormalised) {
                // s = h / (|a| |b|): ds/da = dh/da / (|a||b|) - h a / (|a|^3 |b|).
                const double la = a.norm(), lb = b.norm();
                dA = dA / (la * lb) - h * a / (la * la * la * lb);
            }
            g.segment<3>(0) = -dA.transpose();
            g.segment<3>(3) = dA.transpose();
            return g;
        }
        case HeuristicFunction::TipToEntry: {
            const Vector3d r = n.tipMm - plan.entryMm;
            const double d = r.norm();
            if (d <= 1e-9) return g;  // at the entry: not differentiable (a cone)
            g.segment<3>(0) = (r / d).transpose();
            return g;
        }
        case HeuristicFunction::LineToTarget: {
            // dn = |v x u|, v = target - tip, u = (tip - base)/L.
            const Vector3d e = n.tipMm - n.baseMm;
            const double L = e.norm();
            const Vector3d u = e / L;
            const Vector3d v = plan.targetMm - n.tipMm;
            const Vector3d gv = v.cross(u);
            const double dn = gv.norm();
            if (dn <= kTiny) return g;
            const Matrix3d P = Matrix3d::Identity() - u * u.transpose();
            const Vector3d viaU = P * gv.cross(v) / (L * dn);
            const Vector3d viaV = u.cross(gv) / dn;  // d dn / d v
            g.segment<3>(0) = (-viaV + viaU).transpose();
            g.segment<3>(3) = (-viaU).transpose();
            return g;
        }
    }
    return g;
}

Gradient6 gradientPose(HeuristicFunction f, const Pose& sensorToTracker,
                       const ControllerKnowledge& k, const Plan& plan) {
    const NeedleMeasurement n = measureNeedle(sensorToTracker, k);
    const Gradient6 gp = gradientTipBase(f, n, plan);
    const Vector3d t = sensorToTracker.translation();
    const Vector3d gTip = gp.segment<3>(0).transpose();
    const Vector3d gBase = gp.segment<3>(3).transpose();
    // dp = dt + dphi x (p - t): df = gp . dt + dphi . ((p - t) x gp).
    Gradient6 g;
    g.segment<3>(0) = (gTip + gBase).transpose();
    g.segment<3>(3) = ((n.tipMm - t).cross(gTip) + (n.baseMm - t).cross(gBase)).transpose();
    return g;
}

double sigmaPoseModel(HeuristicFunction f, const Pose& sensorToTracker,
                      const ControllerKnowledge& k, const Plan& plan, double positionRmsMm,
                      double orientationRmsDeg) {
    const Gradient6 g = gradientPose(f, sensorToTracker, k, plan);
    const double st = positionRmsMm / std::sqrt(3.0);
    const double sp = degToRad(orientationRmsDeg) / std::sqrt(3.0);
    const double var = g.segment<3>(0).squaredNorm() * st * st + g.segment<3>(3).squaredNorm() * sp * sp;
    return std::sqrt(var);
}

double sigmaIndependentCoordinates(HeuristicFunction f, const NeedleMeasurement& n,
                                   const Plan& plan, double sigmaPerCoordinateMm) {
    return gradientTipBase(f, n, plan).norm() * sigmaPerCoordinateMm;
}

PropagationReport propagate(HeuristicFunction f, const Pose& sensorToTracker,
                            const ControllerKnowledge& k, const Plan& plan,
                            double positionRmsMm, double orientationRmsDeg, int trials,
                            std::uint64_t seed) {
    PropagationReport r;
    r.function = f;
    r.trials = trials;
    r.value = heuristicFunction(f, measureNeedle(sensorToTracker, k), plan);
    r.gradient = gradientPose(f, sensorToTracker, k, plan);
    r.sigmaFirstOrder = sigmaPoseModel(f, sensorToTracker, k, plan, positionRmsMm, orientationRmsDeg);
    if (trials < 2) return r;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> nt(0.0, positionRmsMm / std::sqrt(3.0));
    std::normal_distribution<double> np(0.0, degToRad(orientationRmsDeg) / std::sqrt(3.0));
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < trials; ++i) {
        const Vector3d dt(nt(rng), nt(rng), nt(rng));
        const Vector3d dphi(np(rng), np(rng), np(rng));
        Pose noisy = sensorToTracker;
        const double angle = dphi.norm();
        if (angle > 0.0)
            noisy.linear() = Eigen::AngleAxisd(angle, dphi / angle).toRotationMatrix() * sensorToTracker.linear();
        noisy.translation() = sensorToTracker.translation() + dt;
        const double v = heuristicFunction(f, measureNeedle(noisy, k), plan);
        sum += v;
        sum2 += v * v;
    }
    r.meanMonteCarlo = sum / trials;
    r.sigmaMonteCarlo = std::sqrt(std::max(0.0, (sum2 - sum * sum / trials) / (trials - 1)));
    return r;
}

}  // namespace vrcm
