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
                            "[1, 2, 3]", "{\"plan\": 3}"}) {
        const Result<Plan> r = parsePlanFile(bad, "plan.json");
        ASSERT_FALSE(r.ok()) << bad;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_EQ(r.message(), "plan.json: expected entry_mm and target_mm, three numbers each");
    }
    // Issue 11: the plan file is strict JSON too (malformed text, a second entry_mm that used
    // to win silently, text after a NUL byte, deep nesting), and its coordinates are bounded.
    const std::pair<std::string, const char*> strict[] = {
        {"not json", "plan.json: malformed JSON at line 1"},
        {R"({"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50], "entry_mm": [9, 9, 9]})", "entry_mm: key given twice"},
        {std::string(R"({"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50]})") + '\0' + "x", "a NUL byte"},
        {std::string(40, '[') + std::string(40, ']'), "nested deeper than 32 levels"},
        {R"({"entry_mm": [1e300, 0, 0], "target_mm": [0, 0, -50]})", "must be within [-10000, 10000] mm"},
    };
    for (const auto& [text, expected] : strict) {
        const Result<Plan> r = parsePlanFile(text, "plan.json");
        ASSERT_FALSE(r.ok()) << text;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_NE(r.message().find(expected), std::string::npos) << r.message();
        EXPECT_EQ(r.message().find('\n'), std::string::npos) << r.message();
    }
    // Issue 16 defect 6: a key that is not a plan's was ignored (a misspelt target_mm passed
    // with the target of the file before). One error naming the key; a scenario file is held to
    // the scenario format, whose unknown keys are refused too.
    Scenario sc = loadScenario("table1-set2");
    std::string scenarioText = scenarioToJson(sc);
    const std::pair<std::string, const char*> unknown[] = {
        {R"({"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50], "tagret_mm": [9, 9, 9]})",
         "plan.json: tagret_mm: unknown key (expected entry_mm, target_mm)"},
        {R"({"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50], "a\nb": 1})",
         "plan.json: [\"a\\x0Ab\"]: unknown key"},
        {R"({"plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50], "depth": 3}, "name": "x"})",
         "plan.json: plan.depth: unknown key (expected one of: entry_mm, target_mm, frame)"},
        {scenarioText.insert(scenarioText.find('{') + 1, "\"robott\": {},"),
         "plan.json: robott: unknown key"},
    };
    for (const auto& [text, expected] : unknown) {
        const Result<Plan> r = parsePlanFile(text, "plan.json");
        ASSERT_FALSE(r.ok()) << text;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_EQ(r.message().rfind(expected, 0), 0u) << r.message();
        EXPECT_EQ(r.message().find('\n'), std::string::npos) << r.message();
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
