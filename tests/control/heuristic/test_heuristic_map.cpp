// The heuristic over the alpha-beta grid (control/heuristic/HeuristicMap.h), on an analytic
// needle held off the fulcrum: the cross product does not depend on where the tip is; with
// the tip held on the entry the distance metric is |target - entry| sin(theta) and its minima
// are the alignment solutions; with the stage fixed the tip leaves the entry away from the
// start angles and the distance metric's minimum moves off the solution; the full grid has
// the cross product's four zeros, two of them wrong-way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "control/heuristic/HeuristicMap.h"

using namespace vrcm;

namespace {

// The RCM frame at `origin` (tracker frame), needle tip 40 mm below the fulcrum.
struct Needle {
    Vector3d origin{10, -20, 30};
    Vector3d tip{3, -2, -40};
    Vector3d base{1, 2, 60};
    NeedleMeasurement at(double a, double b) const {
        const Matrix3d R = rotX(degToRad(a)) * rotY(degToRad(b));
        NeedleMeasurement n;
        n.tipMm = origin + R * tip;
        n.baseMm = origin + R * base;
        return n;
    }
    Vector3d axis(double a, double b) const { return at(a, b).direction(); }
};

Plan planFor(const Needle& n, double a, double b, const Vector3d& entryOffset) {
    Plan p;
    p.entryMm = n.at(0, 0).tipMm + entryOffset;
    p.targetMm = p.entryMm + 90.0 * n.axis(a, b);
    return p;
}

}  // namespace

TEST(HeuristicMap, AxesAndGridLayout) {
    EXPECT_EQ(axisByCount(-90, 90, 181)[1], -89.0);
    EXPECT_EQ(axisByCount(-90, 90, 181).back(), 90.0);
    EXPECT_EQ(axisByStep(-180, 10, 37).back(), 180.0);
    const Needle n;
    const Plan plan = planFor(n, 20, -10, Vector3d(5, 5, 0));
    const NeedleAtAngles f = [&n](double a, double b) { return n.at(a, b); };
    const HeuristicMap m = heuristicMap(f, plan, {}, axisByStep(-10, 5, 7), axisByStep(0, 10, 3));
    ASSERT_EQ(m.nAlpha(), 7);
    ASSERT_EQ(m.nBeta(), 3);
    ASSERT_EQ(m.values.size(), 21u);
    // values[j * nAlpha + i] at (alpha_i, beta_j)
    EXPECT_DOUBLE_EQ(m.at(2, 1), crossProductNormalised(n.at(0, 10), plan));
}

TEST(HeuristicMap, CrossIgnoresTheTipDistanceHoldsItOnTheEntry) {
    const Needle n;
    const double as = 23.0, bs = -17.0;
    const Plan plan = planFor(n, as, bs, Vector3d(30, -10, 5));
    const NeedleAtAngles f = [&n](double a, double b) { return n.at(a, b); };
    const std::vector<double> alpha = axisByCount(-90, 90, 181), beta = axisByCount(-90, 90, 181);
    HeuristicMapSpec cross;
    HeuristicMapSpec crossFixed = cross;
    crossFixed.tip = TipHeld::StageFixed;
    const HeuristicMap c1 = heuristicMap(f, plan, cross, alpha, beta);
    const HeuristicMap c2 = heuristicMap(f, plan, crossFixed, alpha, beta);
    EXPECT_EQ(c1.values, c2.values);  // the cross product depends on the orientation only
    HeuristicMapSpec atEntry;
    atEntry.kind = HeuristicKind::Distance;
    const HeuristicMap d = heuristicMap(f, plan, atEntry, alpha, beta);
    const double D = (plan.targetMm - plan.entryMm).norm();
    for (std::size_t k = 0; k < d.values.size(); ++k) {
        EXPECT_NEAR(d.tipToEntryMm[k], 0.0, 1e-9);
        if (!d.wrongWay[k]) {
            EXPECT_NEAR(d.values[k], D * c1.values[k], 1e-9);
        }
    }
    // The minimum is the solution (on the grid, exactly).
    std::size_t best = 0;
    for (std::size_t k = 1; k < d.values.size(); ++k)
        if (d.values[k] < d.values[best]) best = k;
    EXPECT_EQ(alpha[best % alpha.size()], as);
    EXPECT_EQ(beta[best / alpha.size()], bs);
    EXPECT_NEAR(d.values[best], 0.0, 1e-9);
}

TEST(HeuristicMap, StageFixedDistanceLeavesTheEntryAndMovesTheMinimum) {
    const Needle n;
    const double as = 23.0, bs = -17.0;
    const Plan plan = planFor(n, as, bs, Vector3d(30, -10, 5));
    const NeedleAtAngles f = [&n](double a, double b) { return n.at(a, b); };
    HeuristicMapSpec spec;
    spec.kind = HeuristicKind::Distance;
    spec.tip = TipHeld::StageFixed;
    spec.startAlphaDeg = 0.0;
    spec.startBetaDeg = 0.0;
    const std::vector<double> axis = axisByCount(-90, 90, 181);
    const HeuristicMap d = heuristicMap(f, plan, spec, axis, axis);
    HeuristicMapSpec held = spec;
    held.tip = TipHeld::AtEntry;
    const HeuristicMap h = heuristicMap(f, plan, held, axis, axis);
    const std::size_t start = 90 * axis.size() + 90;  // (0, 0)
    EXPECT_NEAR(d.tipToEntryMm[start], 0.0, 1e-9);
    EXPECT_NEAR(d.values[start], h.values[start], 1e-9);  // the same needle line at the start
    const std::size_t sol = static_cast<std::size_t>(bs + 90) * axis.size() + static_cast<std::size_t>(as + 90);
    EXPECT_GT(d.tipToEntryMm[sol], 5.0);  // the off-fulcrum tip has left the entry
    EXPECT_GT(d.values[sol], 1.0);        // so d_normal is not zero at the solution
    std::size_t best = 0;
    for (std::size_t k = 1; k < d.values.size(); ++k)
        if (d.values[k] < d.values[best]) best = k;
    EXPECT_NE(best, sol) << "the stage-fixed minimum is displaced from the alignment solution";
}

TEST(HeuristicMap, FullGridShowsFourCrossProductMinimaTwoWrongWay) {
    const Needle n;
    const Plan plan = planFor(n, 20.0, 30.0, Vector3d(0, 0, 10));
    const NeedleAtAngles f = [&n](double a, double b) { return n.at(a, b); };
    const std::vector<double> axis = axisByStep(-180, 5, 73);
    const HeuristicMap m = heuristicMap(f, plan, {}, axis, axis);
    const std::vector<MapMinimum> minima = localMinima(m, true, 0.05);
    ASSERT_EQ(minima.size(), 4u);
    int wrong = 0;
    for (const MapMinimum& x : minima) {
        // Within a grid step of a zero (only the planned one lies on the grid).
        EXPECT_LT(x.value, std::sin(degToRad(5.0))) << x.alphaDeg << ", " << x.betaDeg;
        wrong += x.wrongWay;
    }
    EXPECT_NEAR(minima[0].value, 0.0, 1e-9);
    EXPECT_EQ(minima[0].alphaDeg, 20.0);
    EXPECT_EQ(minima[0].betaDeg, 30.0);
    EXPECT_FALSE(minima[0].wrongWay);
    EXPECT_EQ(wrong, 2);
    for (std::size_t i = 1; i < minima.size(); ++i) EXPECT_LE(minima[i - 1].value, minima[i].value);
    // Without periodicity the grid's edges count as borders, not as neighbours.
    EXPECT_GE(localMinima(m, false, 0.05).size(), minima.size());
}

// The article's Figure 5: alpha sweeps of the cross product. Each sweep over the full circle
// has a right-way minimum (near the planned alpha) and a wrong-way one about 180 deg away
// (the needle's base toward the target): only the right-way one is an alignment, and it is
// the lowest right-way minimum, even where the wrong-way one is lower.
TEST(HeuristicMap, AlphaSweepMinimaFlagTheWrongWayOnes) {
    const Needle n;
    const Plan plan = planFor(n, 20.0, 30.0, Vector3d(0, 0, 10));
    const NeedleAtAngles f = [&n](double a, double b) { return n.at(a, b); };
    const std::vector<double> alpha = axisByStep(-180, 0.25, 1441);
    for (double beta : {5.0, 50.0}) {
        SCOPED_TRACE(beta);
        const HeuristicMap m = heuristicMap(f, plan, {}, alpha, {beta});
        const std::vector<MapMinimum> minima = sweepMinima(m, 0, true);
        ASSERT_EQ(minima.size(), 2u);
        int wrong = 0;
        for (const MapMinimum& x : minima) {
            wrong += x.wrongWay;
            EXPECT_EQ(x.betaDeg, beta);
            // A minimum of the sampled curve: no neighbour is lower.
            const auto it = std::find(alpha.begin(), alpha.end(), x.alphaDeg);
            ASSERT_NE(it, alpha.end());
            const std::size_t i = static_cast<std::size_t>(it - alpha.begin());
            EXPECT_LE(x.value, m.values[(i + 1) % 1440]);
            EXPECT_LE(x.value, m.values[(i + 1439) % 1440]);
            // Right way means the needle points toward the target there.
            EXPECT_EQ(x.wrongWay, n.axis(x.alphaDeg, beta).dot(plan.direction()) < 0.0);
        }
        EXPECT_EQ(wrong, 1);
        const MapMinimum right = lowestRightWay(minima);
        EXPECT_FALSE(right.wrongWay);
        EXPECT_LT(std::abs(right.alphaDeg - 20.0), 30.0);  // beside the planned alpha
        // The value there is the sine of the smallest angle to the path along this sweep.
        double best = 1.0;
        for (std::size_t i = 0; i < alpha.size(); ++i)
            if (!m.wrongWay[i]) best = std::min(best, m.values[i]);
        EXPECT_EQ(right.value, best);
    }
    // Without a right-way minimum the lowest is NaN, never a wrong-way one.
    EXPECT_TRUE(std::isnan(lowestRightWay({MapMinimum{0, 0, 0.1, true}}).value));
}
