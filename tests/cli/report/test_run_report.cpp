// What `vrcm run --json` prints of a run (app/cli/RunReport.h): a figure that is not a finite
// number used to be printed as 0.0 (an infinite entry error read as a perfect placement); it
// is null now, and such a run is never "ok".
#include <gtest/gtest.h>

#include <limits>

#include <nlohmann/json.hpp>

#include "app/cli/RunReport.h"

namespace vrcm::cli {
namespace {

RunResult finishedRun() {
    RunResult r;
    r.scenario = "table1-set1";
    r.status = RunStatus::Ok;
    r.converged = true;
    r.steps.rotation = 9;
    r.steps.translation = 3;
    r.steps.insertion = 1;
    r.initialAngleErrorDeg = 15.5;
    r.initialTargetDisplacementMm = 21.75;
    r.finalAngleErrorDeg = 0.25;
    r.finalEntryErrorMm = 0.5;
    r.finalTargetDisplacementMm = 0.75;
    r.simTimeS = 0.5;
    r.computeTimeMs = 0.125;
    r.haveTruth = true;
    r.haveVirtualRcm = true;
    r.excursionBoundMm = 2.0;
    r.maxExcursionMm = 1.5;
    r.maxEstimatedExcursionMm = 1.25;
    r.maxExcursionFromRestMm = 1.375;
    return r;
}

TEST(RunReport, AFiniteRunIsReportedWithTheContractsFieldsInOrder) {
    const RunReport rep = reportRun(finishedRun());
    EXPECT_TRUE(rep.ok);
    EXPECT_TRUE(rep.converged);
    EXPECT_EQ(rep.status, "ok");
    EXPECT_EQ(
        rep.json,
        R"({"scenario":"table1-set1","workflow":"hybrid","strategy":"jacobian","status":"ok","converged":true,)"
        R"("initial":{"angle_error_deg":15.5,"target_displacement_mm":21.75},)"
        R"("steps":{"rotation":9,"translation":3,"insertion":1},)"
        R"("final":{"angle_error_deg":0.25,"entry_error_mm":0.5,"target_displacement_mm":0.75},)"
        R"("sim_time_s":0.5,"compute_time_ms":0.125,)"
        R"("safety":{"bound_mm":2.0,"max_excursion_mm":1.5,"max_estimated_excursion_mm":1.25,)"
        R"("max_excursion_from_rest_mm":1.375}})");
}

// Without ground truth (network devices) there is no true excursion: the keys are omitted
// (contract, Additions 2026-12-15); the bound and the controller's own figure stay.
TEST(RunReport, WithoutTruthTheTrueExcursionIsOmitted) {
    RunResult r = finishedRun();
    r.haveTruth = false;
    const RunReport rep = reportRun(r);
    EXPECT_NE(rep.json.find(R"("safety":{"bound_mm":2.0,"max_estimated_excursion_mm":1.25}})"),
              std::string::npos)
        << rep.json;
}

TEST(RunReport, AnInfiniteFigureIsNullAndTheRunIsNotOk) {
    RunResult r = finishedRun();
    r.finalEntryErrorMm = std::numeric_limits<double>::infinity();
    r.finalTargetDisplacementMm = std::numeric_limits<double>::quiet_NaN();
    const RunReport rep = reportRun(r);
    EXPECT_FALSE(rep.ok);
    EXPECT_FALSE(rep.converged);
    EXPECT_EQ(rep.status, "non-finite");
    EXPECT_EQ(rep.message, "final.entry_error_mm, final.target_displacement_mm are not finite numbers");
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(rep.json);
    EXPECT_TRUE(j["final"]["entry_error_mm"].is_null()) << rep.json;
    EXPECT_TRUE(j["final"]["target_displacement_mm"].is_null()) << rep.json;
    EXPECT_EQ(j["final"]["angle_error_deg"].get<double>(), 0.25);
    EXPECT_EQ(j["status"], "non-finite");
    EXPECT_EQ(j["converged"], false);
}

// A run that stopped for its own reason keeps that status and message; its non-finite figures
// are null too.
TEST(RunReport, AStoppedRunKeepsItsStatusAndItsNullFigures) {
    RunResult r = finishedRun();
    r.status = RunStatus::TrackerLost;
    r.converged = false;
    r.message = "no reading for 2 s";
    r.initialAngleErrorDeg = -std::numeric_limits<double>::infinity();
    const RunReport rep = reportRun(r);
    EXPECT_FALSE(rep.ok);
    EXPECT_EQ(rep.status, "tracker-lost");
    EXPECT_EQ(rep.message, "no reading for 2 s");
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(rep.json);
    EXPECT_TRUE(j["initial"]["angle_error_deg"].is_null()) << rep.json;
}

}  // namespace
}  // namespace vrcm::cli
