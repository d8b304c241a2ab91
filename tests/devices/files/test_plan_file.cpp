// The plan file: a round trip keeps every number, a scenario file is read for its plan, a text
// without a plan is refused naming the file, an unreadable file is an Io error naming it.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "devices/files/PlanFile.h"
#include "devices/files/ScenarioFile.h"

using namespace vrcm;

namespace {
std::string tempPath(const char* name) { return ::testing::TempDir() + name; }
}  // namespace

TEST(PlanFile, RoundTripScenarioPlanAndRefusals) {
    Plan p;
    p.entryMm = {1.5, -2, 3};
    p.targetMm = {4, 5, -60.25};
    const std::string path = tempPath("vrcm-plan.json");
    ASSERT_TRUE(savePlanFile(path, p).ok());
    const Result<Plan> back = loadPlanFile(path);
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_EQ(back->entryMm, p.entryMm);
    EXPECT_EQ(back->targetMm, p.targetMm);

    // A scenario file is read for its plan.
    const std::string scenarioPath = tempPath("vrcm-plan-scenario.json");
    std::ofstream(scenarioPath) << scenarioToJson(loadScenario("table1-set2"));
    const Result<Plan> fromScenario = loadPlanFile(scenarioPath);
    ASSERT_TRUE(fromScenario.ok()) << fromScenario.message();
    EXPECT_EQ(fromScenario->targetMm, loadScenario("table1-set2").plan.targetMm);

    for (const char* bad : {"{\"entry_mm\": [1, 2], \"target_mm\": [1, 2, 3]}", "{\"entry_mm\": [1, 2, \"x\"]}",
                            "not json", "[1, 2, 3]", "{\"plan\": 3}"}) {
        const Result<Plan> r = parsePlanFile(bad, "plan.json");
        ASSERT_FALSE(r.ok()) << bad;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_EQ(r.message(), "plan.json: expected entry_mm and target_mm, three numbers each");
    }
    const std::string none = tempPath("vrcm-no-such-plan.json");
    std::remove(none.c_str());
    const Result<Plan> missing = loadPlanFile(none);
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().kind, ErrorKind::Io);
    EXPECT_NE(missing.message().find(none), std::string::npos);
    std::remove(path.c_str());
    std::remove(scenarioPath.c_str());
}
