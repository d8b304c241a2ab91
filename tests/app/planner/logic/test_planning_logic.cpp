// The Planning module's logic: plan files (a plan, a scenario's plan, refusals naming the
// file), the reach check and the search space of the loaded scenario, the skin and where the
// stage axes are drawn.
#include <gtest/gtest.h>

#include <QTemporaryDir>
#include <fstream>

#include "app/planner/logic/PlanningLogic.h"
#include "devices/files/ScenarioFile.h"

using namespace vrcm;

TEST(PlanningLogic, ReadsAndWritesPlanFiles) {
    QTemporaryDir dir;
    Plan p;
    p.entryMm = {1.5, -2, 3};
    p.targetMm = {4, 5, -60.25};
    const std::string path = dir.filePath("plan.json").toStdString();
    ASSERT_TRUE(PlanningLogic::writePlanFile(path, p).ok());
    const Result<Plan> back = PlanningLogic::readPlanFile(path);
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_EQ(back->entryMm, p.entryMm);
    EXPECT_EQ(back->targetMm, p.targetMm);

    // A scenario file is read for its plan.
    const std::string scenarioPath = dir.filePath("scenario.json").toStdString();
    std::ofstream(scenarioPath) << scenarioToJson(loadScenario("table1-set2"));
    const Result<Plan> fromScenario = PlanningLogic::readPlanFile(scenarioPath);
    ASSERT_TRUE(fromScenario.ok()) << fromScenario.message();
    EXPECT_EQ(fromScenario->targetMm, loadScenario("table1-set2").plan.targetMm);

    for (const char* bad : {"{\"entry_mm\": [1, 2], \"target_mm\": [1, 2, 3]}", "{\"entry_mm\": [1, 2, \"x\"]}",
                            "not json", "[1, 2, 3]"}) {
        const Result<Plan> r = PlanningLogic::parsePlanJson(bad, "plan.json");
        ASSERT_FALSE(r.ok()) << bad;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_EQ(r.message(), "plan.json: expected entry_mm and target_mm, three numbers each");
    }
    const Result<Plan> none = PlanningLogic::readPlanFile(dir.filePath("none.json").toStdString());
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error().kind, ErrorKind::Io);
    EXPECT_NE(none.message().find("none.json"), std::string::npos);
}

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
