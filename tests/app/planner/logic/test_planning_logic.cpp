// The Planning module's logic: the reach check and the search space of the loaded scenario,
// the skin and where the stage axes are drawn. (Plan files: tests/devices/files.)
#include <gtest/gtest.h>

#include "app/planner/logic/PlanningLogic.h"
#include "devices/files/ScenarioFile.h"

using namespace vrcm;

TEST(PlanningLogic, ReachAndSearchSpaceOfTheScenario) {
    PlanningLogic planning;
    Plan far;
    far.entryMm = {600, 0, -90};
    far.targetMm = {600, 0, -170};
    EXPECT_EQ(planning.reachProblem(far), "") << "no scenario: nothing to check against";
    EXPECT_TRUE(planning.searchSpace(HeuristicKind::Cross).map.values.empty());

    const Scenario s = loadScenario("default");
    planning.setScenario(s);
    EXPECT_EQ(planning.plan().entryMm, s.plan.entryMm);
    EXPECT_EQ(planning.reachProblem(planning.plan()), "");
    EXPECT_NE(planning.reachProblem(far).find("reach"), std::string::npos) << planning.reachProblem(far);
    Plan deep = planning.plan();
    deep.targetMm = deep.entryMm + Vector3d(0, 0, -200);
    EXPECT_NE(planning.reachProblem(deep).find("too deep"), std::string::npos);

    const SearchSpace cross = planning.searchSpace(HeuristicKind::Cross);
    ASSERT_GT(cross.map.nAlpha(), 1);
    EXPECT_EQ(cross.map.values.size(), std::size_t(cross.map.nAlpha()) * std::size_t(cross.map.nBeta()));
    EXPECT_FALSE(cross.solutions.empty());
    EXPECT_EQ(cross.title, "cross product, sin θ");
    EXPECT_EQ(planning.searchSpace(HeuristicKind::Distance).plotTitle, "Heuristic (d_normal, mm)");

    // The skin stays where the scenario put it while the plan moves; the stage axes follow the plan.
    const Vector3d normal = planning.skinNormal();
    EXPECT_NEAR(normal.norm(), 1.0, 1e-12);
    EXPECT_GT(normal.dot(s.plan.entryMm - s.plan.targetMm), 0.0);
    const Vector3d origin0 = planning.stageAxesOriginMm();
    Plan moved = planning.plan();
    moved.entryMm += Vector3d(5, 0, 0);
    moved.targetMm += Vector3d(5, 0, 0);
    planning.setPlan(moved);
    EXPECT_EQ(planning.skinNormal(), normal);
    EXPECT_EQ(planning.skinPointMm(), s.plan.entryMm);
    EXPECT_LT((planning.stageAxesOriginMm() - origin0 - Vector3d(5, 0, 0)).norm(), 1e-9);
}

// The Data section's Lock boxes (issue 16, "Slicer habits"): an edit that moves a locked point is
// refused, naming it; one that leaves it where it is, or moves only the other point, is not.
TEST(PlanningLogic, LockedPointsRefuseEditsThatMoveThem) {
    PlanningLogic planning;
    planning.setScenario(loadScenario("default"));
    Plan moved = planning.plan();
    moved.targetMm += Vector3d(1, 0, 0);
    EXPECT_EQ(planning.lockProblem(moved), "");
    planning.setLocked(PlanPoint::Target, true);
    EXPECT_TRUE(planning.locked(PlanPoint::Target));
    EXPECT_FALSE(planning.locked(PlanPoint::Entry));
    EXPECT_EQ(planning.lockProblem(moved).rfind("Target is locked", 0), 0u)
        << planning.lockProblem(moved);
    EXPECT_EQ(planning.lockProblem(planning.plan()), "");
    Plan entryOnly = planning.plan();
    entryOnly.entryMm += Vector3d(0, 1, 0);
    EXPECT_EQ(planning.lockProblem(entryOnly), "");
    planning.setLocked(PlanPoint::Entry, true);
    EXPECT_EQ(planning.lockProblem(entryOnly).rfind("Entry is locked", 0), 0u);
    // A new scenario keeps the locks.
    planning.setScenario(loadScenario("default"));
    EXPECT_TRUE(planning.locked(PlanPoint::Entry));
    planning.setLocked(PlanPoint::Entry, false);
    EXPECT_EQ(planning.lockProblem(entryOnly), "");
}
