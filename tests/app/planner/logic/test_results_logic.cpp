// The session's history of runs and its exports: CSV rows (quoted fields, truth columns empty
// without a truth) and JSON in the shape of `vrcm run --json` plus what the station adds.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <QTemporaryDir>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/planner/logic/ResultsLogic.h"

using namespace vrcm;

namespace {
std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);)
        if (!l.empty()) out.push_back(l);
    return out;
}
}  // namespace

TEST(ResultsLogic, HistoryExportsAsCsvAndJson) {
    ResultsLogic r;
    RunRecord a;
    a.number = 1;
    a.result.scenario = "s, with comma";
    a.result.workflow = WorkflowKind::Hybrid;
    a.result.strategy = StrategyName("jacobian");
    a.result.status = RunStatus::Ok;
    a.result.converged = true;
    a.result.steps.rotation = 7;
    a.result.steps.translation = 3;
    a.result.steps.insertion = 1;
    a.result.haveTruth = true;
    a.result.finalAngleErrorDeg = 0.25;
    a.result.finalTargetDisplacementMm = 0.5;
    a.calibration = "ideal";
    a.plan.entryMm = {1, 2, 3};
    a.plan.targetMm = {4, 5, 6};
    RunRecord b = a;
    b.number = 2;
    b.result.status = RunStatus::Estop;
    b.result.haveTruth = false;
    r.add(a);
    r.add(b);
    ASSERT_EQ(r.records().size(), 2u);
    const std::vector<std::string> csv = lines(ResultsLogic::toCsv(r.records()));
    ASSERT_EQ(csv.size(), 3u);
    EXPECT_NE(csv[1].find("\"s, with comma\""), std::string::npos);
    EXPECT_NE(csv[1].find(",ok,true,7,"), std::string::npos) << csv[1];
    EXPECT_NE(csv[2].find(",estop,true,7,"), std::string::npos) << csv[2];

    const nlohmann::json root = nlohmann::json::parse(ResultsLogic::toJson(r.records()));
    const nlohmann::json& runs = root["runs"];
    ASSERT_EQ(runs.size(), 2u);
    EXPECT_EQ(runs[0]["steps"]["rotation"].get<int>(), 7);
    EXPECT_DOUBLE_EQ(runs[0]["final"]["angle_error_deg"].get<double>(), 0.25);
    EXPECT_FALSE(runs[1].contains("final")) << "no truth, no final metrics";
    EXPECT_EQ(runs[1]["status"].get<std::string>(), "estop");
    EXPECT_EQ(runs[0]["calibration"].get<std::string>(), "ideal");
    EXPECT_EQ(runs[0]["plan"]["target_mm"][2].get<double>(), 6.0);
    EXPECT_EQ(runs[1]["run"].get<int>(), 2);

    QTemporaryDir dir;
    const std::string good = dir.filePath("r.json").toStdString();
    EXPECT_TRUE(r.writeJson(good).ok());
    EXPECT_EQ(nlohmann::json::parse(std::ifstream(good))["runs"].size(), 2u);
    const std::string missing = dir.filePath("missing/r.csv").toStdString();
    const Status s = r.writeCsv(missing);
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.kind(), ErrorKind::Io);
    EXPECT_NE(s.message().find(missing), std::string::npos) << s.message();
    EXPECT_FALSE(std::filesystem::exists(missing));

    r.clear();
    EXPECT_TRUE(r.empty());
}

TEST(ResultsLogic, TimeOfDayIsHoursMinutesSeconds) {
    const std::string t = localTimeOfDay();
    ASSERT_EQ(t.size(), 8u) << t;
    EXPECT_EQ(t[2], ':');
    EXPECT_EQ(t[5], ':');
}
