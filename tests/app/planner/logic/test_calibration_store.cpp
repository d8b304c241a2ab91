// The calibrations as the planner keeps them: a file says how (calibrated here, loaded) and how
// well they were made, reports show the truth's error. (The file format itself:
// tests/devices/files.)
#include <gtest/gtest.h>

#include "app/planner/logic/CalibrationStore.h"
#include "control/core/Text.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

TEST(CalibrationStore, TheFileSaysHowAndHowWell) {
    CalibrationStore s;
    s.pendingTip = Vector3d(0.1, -2.5, 140.125);
    s.pendingPivotRmsMm = 0.41;
    s.tip = s.pendingTip;  // as accepting does (CalibrationLogic::accept)
    s.pivotRmsMm = s.pendingPivotRmsMm;
    StageCalibration st;
    st.matrix << 1.01, 0.02, 0, -0.03, 0.99, 0.001, 0, 0.1, 1.2;
    CalibrationFile loaded;
    loaded.stage = st;
    loaded.provenance.stageResidualRmsMm = 0.32;
    s.acceptFile(loaded, "old.json");
    EXPECT_EQ(s.stage->matrix, st.matrix);
    EXPECT_EQ(*s.stageResidualMm, 0.32);

    const CalibrationFile f = s.toFile("simulated (default, tracker fob-2004)");
    EXPECT_EQ(*f.tipInSensorMm, *s.tip);
    EXPECT_FALSE(f.axisInSensor.has_value());
    EXPECT_EQ(f.stage->matrix, st.matrix);
    EXPECT_EQ(f.provenance.method, "pivot calibrations (planner); stage loaded from old.json");
    EXPECT_EQ(f.provenance.devices, "simulated (default, tracker fob-2004)");
    EXPECT_EQ(*f.provenance.pivotRmsErrorMm, 0.41);
    EXPECT_EQ(*f.provenance.stageResidualRmsMm, 0.32);
    EXPECT_FALSE(f.provenance.spinErrorDeg.has_value());
    EXPECT_EQ(f.provenance.createdUtc.size(), std::string("2026-12-15T05:50:00Z").size()) << f.provenance.createdUtc;

    // Written and read back, the file holds the same.
    const Result<CalibrationFile> back = parseCalibrationFile(calibrationFileToJson(f), "cal.json");
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_EQ(back->provenance.method, f.provenance.method);
    CalibrationStore t;
    t.acceptFile(*back, "cal.json");
    EXPECT_EQ(*t.tip, *s.tip);
    EXPECT_EQ(*t.pivotRmsMm, 0.41);
    EXPECT_EQ(t.tipFrom, "loaded from cal.json");
}

TEST(CalibrationStore, ReportsShowTheTruthsError) {
    SimulatedWorld world(loadScenario("default"));
    world.connectAndEnable();
    const PivotProcedureResult pivot = pivotCalibration(world.tracker(), &world, CalibrationOptions{}, &world.scenario().tracker);
    ASSERT_TRUE(pivot.fit.ok()) << pivot.fit.status.message();
    const std::string withTruth = pivotReportHtml(pivot, &world);
    EXPECT_NE(withTruth.find("RMS error"), std::string::npos);
    EXPECT_NE(withTruth.find("truth: tip"), std::string::npos);
    EXPECT_EQ(pivotReportHtml(pivot, nullptr).find("truth"), std::string::npos);

    PivotProcedureResult refused = pivot;
    refused.fit.status = Status::refused("too few poses <3");
    EXPECT_EQ(pivotReportHtml(refused, &world),
              "<span style='color:#c02020'><b>Refused:</b> too few poses &lt;3</span>");

    // The stage's report names its execution error and a later move's miss, each with its bound.
    const StageProcedureResult stage = stageCalibration(world.tracker(), world.robot());
    ASSERT_TRUE(stage.fit.ok()) << stage.fit.status.message();
    const std::string stageHtml = stageReportHtml(stage, &world);
    EXPECT_NE(
        stageHtml.find("execution error <b>" + fixed(100.0 * stage.fit.executionError, 2) +
                       "%</b> (at most " + fixed(100.0 * stage.fit.executionErrorUpper, 2) + "%)"),
        std::string::npos)
        << stageHtml;
    EXPECT_NE(
        stageHtml.find("a later move misses by " + fixed(100.0 * stage.fit.moveErrorFraction, 2) +
                       "% (at most " + fixed(100.0 * stage.fit.moveErrorBound, 2) + "%)"),
        std::string::npos)
        << stageHtml;

    CalibrationStore s;
    s.stage = StageCalibration{world.stageMatrix()};
    const std::string accepted = acceptedStageHtml(*s.stage, &world);
    EXPECT_NE(accepted.find("(loaded)"), std::string::npos);
    EXPECT_NE(accepted.find("s1 0.00°, scale 0.00%"), std::string::npos) << accepted;
}
