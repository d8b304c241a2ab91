// The session's history of runs and its exports: CSV rows (quoted fields, truth columns empty
// without a truth) and JSON in the shape of `vrcm run --json` plus what the station adds.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <QTemporaryDir>
#include <algorithm>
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

// Issue 16 defect 13: an export says which plan and seed each run had, and prints figures
// without binary noise (0.11803399999999999 was written for 0.118034).
TEST(ResultsLogic, ExportsCarryPlanAndSeedAndShortNumbers) {
    RunRecord a;
    a.number = 1;
    a.result.scenario = "default";
    a.result.status = RunStatus::Ok;
    a.result.haveTruth = true;
    a.result.finalTargetDisplacementMm = 0.11803399999999999;
    a.result.finalAngleErrorDeg = 0.1 + 0.2;  // 0.30000000000000004
    a.result.simTimeS = 11.400000000000002;
    a.plan.entryMm = {7.844, 7.814, -89.316};
    a.plan.targetMm = {14.816, 14.759 + 1e-15, -168.698};
    a.seed = 42;
    a.sessionLog = "/data/sessions/vrcm-planner-20261223-120000-run1.jsonl";
    RunRecord b = a;
    b.number = 2;
    b.seed.reset();  // the world went on from run 1: no seed reproduces it
    b.sessionLog.clear();  // none recorded
    const std::vector<RunRecord> records = {a, b};

    const std::string json = ResultsLogic::toJson(records);
    EXPECT_EQ(json.find("0.11803399999999999"), std::string::npos) << json;
    EXPECT_EQ(json.find("0.30000000000000004"), std::string::npos) << json;
    EXPECT_EQ(json.find("11.400000000000002"), std::string::npos) << json;
    EXPECT_NE(json.find("0.118034"), std::string::npos) << json;
    EXPECT_NE(json.find("14.759,"), std::string::npos) << json;
    const nlohmann::json runs = nlohmann::json::parse(json)["runs"];
    EXPECT_EQ(runs[0]["seed"].get<unsigned long long>(), 42u);
    EXPECT_TRUE(runs[1]["seed"].is_null());
    EXPECT_EQ(runs[0]["session_log"].get<std::string>(), a.sessionLog);
    EXPECT_FALSE(runs[1].contains("session_log"));
    EXPECT_DOUBLE_EQ(runs[0]["final"]["target_displacement_mm"].get<double>(), 0.118034);
    EXPECT_DOUBLE_EQ(runs[0]["plan"]["entry_mm"][2].get<double>(), -89.316);
    EXPECT_DOUBLE_EQ(runs[0]["plan"]["target_mm"][1].get<double>(), 14.759);

    const std::vector<std::string> csv = lines(ResultsLogic::toCsv(records));
    ASSERT_EQ(csv.size(), 3u);
    // The columns by name, so a reader need not count them.
    std::vector<std::string> names;
    {
        std::istringstream in(csv[0]);
        for (std::string f; std::getline(in, f, ',');) names.push_back(f);
    }
    const auto column = [&](const std::string& row, const std::string& name) {
        std::vector<std::string> fields;
        std::istringstream in(row);
        for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
        if (!row.empty() && row.back() == ',') fields.emplace_back();
        const auto at = std::find(names.begin(), names.end(), name);
        EXPECT_NE(at, names.end()) << "no column " << name;
        const auto i = std::size_t(at - names.begin());
        return at == names.end() || i >= fields.size() ? std::string("?") : fields[i];
    };
    EXPECT_EQ(column(csv[1], "seed"), "42");
    EXPECT_EQ(column(csv[2], "seed"), "");
    EXPECT_EQ(column(csv[1], "entry_x_mm"), "7.844");
    EXPECT_EQ(column(csv[1], "entry_z_mm"), "-89.316");
    EXPECT_EQ(column(csv[1], "target_y_mm"), "14.759");
    EXPECT_EQ(column(csv[1], "target_z_mm"), "-168.698");
    EXPECT_EQ(column(csv[1], "target_displacement_mm"), "0.118034");
    EXPECT_EQ(column(csv[1], "angle_error_deg"), "0.3");
    EXPECT_EQ(column(csv[1], "sim_time_s"), "11.4");
    EXPECT_EQ(column(csv[1], "session_log"), a.sessionLog);
    EXPECT_EQ(column(csv[2], "session_log"), "");
}

TEST(ResultsLogic, TimeOfDayIsHoursMinutesSeconds) {
    const std::string t = localTimeOfDay();
    ASSERT_EQ(t.size(), 8u) << t;
    EXPECT_EQ(t[2], ':');
    EXPECT_EQ(t[5], ':');
}
