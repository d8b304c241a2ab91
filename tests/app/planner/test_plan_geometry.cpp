// The station's plan geometry against the contract's forward kinematics: the alignment
// angles it finds do point the true needle along the plan and put the tip on the entry; the
// reach check refuses exactly what the limits exclude; the heat map's minima sit at those
// angles. Random robots (tilted bases and arms, skewed scaled stages, needles off the
// fulcrum) from a fixed seed.
#include <gtest/gtest.h>

#include <random>

#include "app/planner/PlanGeometry.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

Pose randomPose(std::mt19937_64& rng, double maxAngleDeg, double maxShiftMm) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Vector3d axis(u(rng), u(rng), u(rng));
    return makePose(rotationFromAxisAngleDeg(axis.norm() > 1e-3 ? axis : Vector3d::UnitZ(), maxAngleDeg * u(rng)),
                    Vector3d(u(rng), u(rng), u(rng)) * maxShiftMm);
}

RobotSpec randomRobot(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    RobotSpec r;
    r.baseToTracker = randomPose(rng, 30, 50);
    r.rcmToCarriage = randomPose(rng, 25, 30);
    r.sensorToRcm = randomPose(rng, 40, 60);
    for (int i = 0; i < 3; ++i) {
        Vector3d a = Vector3d::Unit(i) + 0.15 * Vector3d(u(rng), u(rng), u(rng));
        r.stage.axes[static_cast<size_t>(i)] = a.normalized();
        r.stage.scale[i] = 1.0 + 0.1 * u(rng);
    }
    r.needle.tipMm = Vector3d(10 * u(rng), 10 * u(rng), -40 + 5 * u(rng));
    r.needle.baseMm = r.needle.tipMm + Vector3d(5 * u(rng), 5 * u(rng), 100);
    return r;
}

}  // namespace

TEST(PlanGeometry, AlignmentSolutionsPointTheTrueNeedleAtTheTargetFromTheEntry) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int checked = 0;
    for (int trial = 0; trial < 200; ++trial) {
        const RobotSpec r = randomRobot(rng);
        // A plan whose direction the start pose almost has (so a solution exists): rotate the
        // start axis by up to 40 deg.
        const JointValues start = simStartJoints(r);
        const Vector3d u0 = simRcmToTracker(r, start).linear() * simAxisInRcm(r);
        const Vector3d w = rotationFromAxisAngleDeg(Vector3d(u(rng), u(rng), u(rng)), 40 * u(rng)) * u0;
        Plan plan;
        plan.entryMm = Vector3d(u(rng), u(rng), u(rng)) * 60.0;
        plan.targetMm = plan.entryMm + w * (60 + 30 * u(rng));
        const std::vector<AlignmentSolution> sols = alignmentSolutions(r, plan);
        for (const AlignmentSolution& s : sols) {
            JointValues j;
            j.stageMm = s.stageMm;
            j.alphaDeg = s.alphaDeg;
            j.betaDeg = s.betaDeg;
            const Pose rcm = simRcmToTracker(r, j);
            const Vector3d axis = rcm.linear() * simAxisInRcm(r);
            EXPECT_LT((axis - plan.direction()).norm(), 1e-9);
            EXPECT_LT((rcm * simTipInRcm(r, 0.0) - plan.entryMm).norm(), 1e-9);
            ++checked;
        }
    }
    EXPECT_GT(checked, 200);  // most plans have two solutions
}

TEST(PlanGeometry, ReachCheckFollowsTheLimits) {
    Scenario s;  // contract defaults: identity base and arm, +-150 mm stage, +-90 deg, 150 mm insertion
    s.robot.needle.tipMm = Vector3d(0, 0, -40);
    s.robot.needle.baseMm = Vector3d(0, 0, 60);
    Plan plan;
    plan.entryMm = Vector3d(10, 20, -40);
    plan.targetMm = Vector3d(10, 20, -120);  // straight down: alpha = beta = 0, tip at q + (0,0,-40)
    EXPECT_EQ(planReachProblem(s.robot, plan), "");
    const std::vector<AlignmentSolution> sols = alignmentSolutions(s.robot, plan);
    ASSERT_FALSE(sols.empty());
    bool sawZero = false;
    for (const AlignmentSolution& a : sols)
        if (std::abs(a.alphaDeg) < 1e-9 && std::abs(a.betaDeg) < 1e-9) {
            sawZero = true;
            EXPECT_LT((a.stageMm - Vector3d(10, 20, 0)).norm(), 1e-9);
        }
    EXPECT_TRUE(sawZero);

    // Stage axis 2 would need 170 mm: refused, naming the axis.
    plan.entryMm = Vector3d(10, 170, -40);
    plan.targetMm = Vector3d(10, 170, -120);
    const std::string why = planReachProblem(s.robot, plan);
    EXPECT_NE(why.find("stage axis 2"), std::string::npos) << why;
    // Just inside.
    plan.entryMm.y() = plan.targetMm.y() = 149.0;
    EXPECT_EQ(planReachProblem(s.robot, plan), "");

    // Deeper than the insertion range.
    plan.entryMm = Vector3d(0, 0, -40);
    plan.targetMm = Vector3d(0, 0, -40 - 150.5);
    EXPECT_NE(planReachProblem(s.robot, plan).find("too deep"), std::string::npos);
    plan.targetMm.z() = -40 - 149.5;
    EXPECT_EQ(planReachProblem(s.robot, plan), "");

    // A target 300 mm to the side of an 80 mm deep one: out of reach for its lateral offset, not
    // its depth (issue 16 defect 13: it was refused as "too deep"); the sentence gives both parts.
    plan.targetMm = Vector3d(300, 0, -40 - 80);
    const std::string side = planReachProblem(s.robot, plan);
    EXPECT_NE(side.find("too far to the side"), std::string::npos) << side;
    EXPECT_EQ(side.find("too deep"), std::string::npos) << side;
    EXPECT_NE(side.find("300.0 mm to the side"), std::string::npos) << side;
    EXPECT_NE(side.find("80.0 mm deep"), std::string::npos) << side;
    EXPECT_NE(side.find("150.0 mm"), std::string::npos) << side;
    // Deep and a little to the side: still too deep, with the parts named.
    plan.targetMm = Vector3d(30, 0, -40 - 180);
    const std::string deep = planReachProblem(s.robot, plan);
    EXPECT_NE(deep.find("Target too deep"), std::string::npos) << deep;
    EXPECT_NE(deep.find("180.0 mm deep, 30.0 mm to the side"), std::string::npos) << deep;
    // "Deep" is along the robot's needle axis at zero rotation, not the tracker's z: the same
    // straight-down path with the robot's base turned on its side is sideways.
    Scenario tilted = s;
    tilted.robot.baseToTracker =
        makePose(rotationFromAxisAngleDeg(Vector3d::UnitY(), 90), Vector3d::Zero());
    plan.targetMm = Vector3d(0, 0, -40 - 200);
    const std::string turned = planReachProblem(tilted.robot, plan);
    EXPECT_NE(turned.find("too far to the side"), std::string::npos) << turned;
    EXPECT_NE(turned.find("200.0 mm to the side"), std::string::npos) << turned;

    // A direction about 76 deg from straight down needs more rotation than +-30 deg allows.
    s.robot.rotationStage.betaLimitsDeg = Range{-30, 30};
    s.robot.rotationStage.alphaLimitsDeg = Range{-30, 30};
    plan.entryMm = Vector3d(0, 0, -40);
    plan.targetMm = Vector3d(80, 0, -60);  // about 76 deg from straight down
    EXPECT_NE(planReachProblem(s.robot, plan).find("rotation stage"), std::string::npos)
        << planReachProblem(s.robot, plan);
}

TEST(PlanGeometry, HeatMapMinimaAtTheSolutions) {
    Scenario s;
    s.robot.needle.tipMm = Vector3d(5, -3, -40);
    s.robot.needle.baseMm = Vector3d(2, 4, 60);
    Plan plan;
    plan.entryMm = Vector3d(0, 0, -60);
    plan.targetMm = plan.entryMm + rotationFromAxisAngleDeg(Vector3d(1, 2, 0), 25) * Vector3d(0, 0, -90);
    for (HeuristicKind kind : {HeuristicKind::Cross, HeuristicKind::Distance}) {
        const HeuristicMap m = heuristicMap(s.robot, plan, kind);
        ASSERT_EQ(m.nAlpha(), 181);
        ASSERT_EQ(m.nBeta(), 181);
        const std::vector<AlignmentSolution> sols = alignmentSolutions(s.robot, plan);
        ASSERT_FALSE(sols.empty());
        // The grid's smallest value is within one grid step (1 deg) of a solution inside the map.
        size_t best = 0;
        for (size_t k = 1; k < m.values.size(); ++k)
            if (m.values[k] < m.values[best]) best = k;
        const double a = m.alphaDeg.front() + double(best % size_t(m.nAlpha()));
        const double b = m.betaDeg.front() + double(best / size_t(m.nAlpha()));
        double nearest = 1e9;
        for (const AlignmentSolution& sol : sols)
            nearest = std::min(nearest, std::hypot(sol.alphaDeg - a, sol.betaDeg - b));
        EXPECT_LE(nearest, std::sqrt(2.0)) << "kind " << toString(kind);
        // And a value at a solution is (nearly) zero: sin of at most half a grid diagonal.
        EXPECT_LT(m.values[best], kind == HeuristicKind::Cross ? std::sin(degToRad(1.0)) : 90 * std::sin(degToRad(1.0)));
    }
}
