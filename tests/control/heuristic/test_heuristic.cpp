// The heuristic functions on hand-worked geometry, wrong-way recognition, the mirrored
// objective, and the four minima of the cross product over the alpha-beta space.
#include <gtest/gtest.h>

#include <cmath>

#include "control/heuristic/Heuristic.h"
#include "control/workflow/RunTypes.h"

using namespace vrcm;

namespace {

Plan plan(const Vector3d& e, const Vector3d& t) {
    Plan p;
    p.entryMm = e;
    p.targetMm = t;
    return p;
}

NeedleMeasurement needle(const Vector3d& tip, const Vector3d& base) {
    NeedleMeasurement n;
    n.tipMm = tip;
    n.baseMm = base;
    return n;
}

}  // namespace

TEST(Heuristic, CrossProductByHand) {
    // Path along -z (entry above target); needle tilted 30 deg from it in the x-z plane.
    const Plan p = plan(Vector3d(0, 0, 0), Vector3d(0, 0, -80));
    const double t = degToRad(30.0);
    const Vector3d tip(10, 5, 20);
    const Vector3d base = tip + 100.0 * Vector3d(-std::sin(t), 0, std::cos(t));  // base above tip
    const NeedleMeasurement n = needle(tip, base);
    // |(base - tip) x (entry - target)| = 100 * 80 * sin 30.
    EXPECT_NEAR(crossProductRaw(n, p), 100.0 * 80.0 * 0.5, 1e-9);
    EXPECT_NEAR(crossProductNormalised(n, p), 0.5, 1e-12);
    EXPECT_FALSE(isWrongWay(HeuristicKind::Cross, n, p));
    // Spatial invariance: translating the needle changes nothing.
    const NeedleMeasurement moved = needle(tip + Vector3d(40, -7, 3), base + Vector3d(40, -7, 3));
    EXPECT_NEAR(crossProductRaw(moved, p), crossProductRaw(n, p), 1e-9);
}

TEST(Heuristic, DistanceMetricByHand) {
    const Plan p = plan(Vector3d(0, 0, 0), Vector3d(0, 0, -80));
    // Needle vertical (pointing down) but 3 mm off the path in x, tip 4 mm above the entry.
    const NeedleMeasurement n = needle(Vector3d(3, 0, 4), Vector3d(3, 0, 104));
    EXPECT_NEAR(tipToEntryDistance(n, p), 5.0, 1e-12);
    EXPECT_NEAR(needleLineToTargetDistance(n, p), 3.0, 1e-12);
    EXPECT_FALSE(isWrongWay(HeuristicKind::Distance, n, p));
    // Pointing up instead: the line still passes 3 mm from the target, but the wrong way.
    const NeedleMeasurement up = needle(Vector3d(3, 0, 4), Vector3d(3, 0, -96));
    EXPECT_NEAR(needleLineToTargetDistance(up, p), 3.0, 1e-12);
    EXPECT_TRUE(isWrongWay(HeuristicKind::Distance, up, p));
}

TEST(Heuristic, WrongWayMinimumIsNeverAMinimumOfTheObjective) {
    const Plan p = plan(Vector3d(0, 0, 0), Vector3d(0, 0, -80));
    ControllerKnowledge k;
    k.tipInSensorMm = Vector3d(0, 0, 0);
    k.baseInSensorMm = Vector3d(0, 0, 100);  // sensor z axis points from tip to base
    // Sweep the needle through 360 deg in the x-z plane: the raw cross product has zeros at 0
    // and 180 deg; the objective must rise monotonically from 0 to 180 and be continuous.
    double prev = -1.0;
    for (int deg = 0; deg <= 180; ++deg) {
        Pose s = Pose::Identity();
        s.linear() = rotY(degToRad(deg));
        const Evaluation e = evaluateHeuristic(HeuristicKind::Cross, s, p, k, 0.0, 0.0);
        EXPECT_NEAR(e.value, std::abs(std::sin(degToRad(deg))), 1e-12);
        EXPECT_EQ(e.wrongWay, deg > 90) << deg;
        EXPECT_GT(e.objective, prev - 1e-15) << deg;
        if (deg > 0) {
            EXPECT_LT(e.objective - prev, degToRad(1.0) * 1.0001) << deg;  // 1-Lipschitz in angle
        }
        EXPECT_NEAR(e.angleDeg, deg, 1e-9);
        prev = e.objective;
    }
    EXPECT_NEAR(prev, 2.0, 1e-12);  // the wrong-way zero of h is the objective's maximum
}

TEST(Heuristic, FourMinimaOverTheRotationSpaceTwoWrongWay) {
    // u(alpha, beta) = Rx(alpha) Ry(beta) (0, 0, -1); path direction = u(a*, b*). The raw cross
    // product vanishes at (a*, b*), (a* + 180, 180 - b*) (same direction) and at the two
    // opposite directions (a* + 180, -b*), (a*, 180 + b*).
    const double as = 20.0, bs = -35.0;
    auto dirAt = [](double a, double b) {
        return Vector3d(rotX(degToRad(a)) * rotY(degToRad(b)) * Vector3d(0, 0, -1));
    };
    const Plan p = plan(Vector3d::Zero(), 90.0 * dirAt(as, bs));
    ControllerKnowledge k;
    k.tipInSensorMm = Vector3d(0, 0, -40);
    k.baseInSensorMm = Vector3d(0, 0, 60);
    const double pts[4][2] = {{as, bs}, {as + 180, 180 - bs}, {as + 180, -bs}, {as, 180 + bs}};
    for (int i = 0; i < 4; ++i) {
        Pose s = Pose::Identity();
        s.linear() = rotX(degToRad(pts[i][0])) * rotY(degToRad(pts[i][1]));
        const Evaluation e = evaluateHeuristic(HeuristicKind::Cross, s, p, k, 0.0, 0.0);
        EXPECT_NEAR(crossProductRaw(e.needle, p), 0.0, 1e-9) << i;
        EXPECT_EQ(e.wrongWay, i >= 2) << i;
        EXPECT_NEAR(e.objective, i >= 2 ? 2.0 : 0.0, 1e-12) << i;
    }
}

TEST(Heuristic, EvaluationResidualsMatchTheirHeuristics) {
    const Plan p = plan(Vector3d(5, 5, 0), Vector3d(5, -20, -70));
    ControllerKnowledge k;
    k.tipInSensorMm = Vector3d(10, 0, -30);
    k.baseInSensorMm = Vector3d(10, 0, 70);
    Pose s = makePose(rotationFromAxisAngleDeg(Vector3d(1, 2, 3), 25), Vector3d(3, 4, 5));
    const Evaluation c = evaluateHeuristic(HeuristicKind::Cross, s, p, k, 0.0, 0.0);
    // |u - w| = 2 sin(theta / 2).
    EXPECT_NEAR(c.residual.norm(), 2.0 * std::sin(degToRad(c.angleDeg) / 2.0), 1e-12);
    const Evaluation d = evaluateHeuristic(HeuristicKind::Distance, s, p, k, 0.0, 0.0);
    EXPECT_NEAR(d.residual.norm(), d.value, 1e-12);
    EXPECT_NEAR(d.value, needleLineToTargetDistance(d.needle, p), 1e-12);
    // Noise standard errors give non-zero sigmas; zero noise gives zero.
    EXPECT_EQ(c.objectiveSigma, 0.0);
    const Evaluation cn = evaluateHeuristic(HeuristicKind::Cross, s, p, k, 0.3, 0.2);
    EXPECT_GT(cn.objectiveSigma, 0.0);
    EXPECT_NEAR(cn.residualSigma, degToRad(0.2) / std::sqrt(3.0), 1e-15);
}
