// The calibration file and the calibration reports: a round trip keeps every number, bad
// files are refused naming the field and change nothing, reports show the truth's error.
#include <gtest/gtest.h>

#include "app/planner/logic/CalibrationStore.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/CalibrationSimulated.h"

using namespace vrcm;

TEST(CalibrationStore, FileRoundTripAndRefusals) {
    CalibrationStore s;
    s.tip = Vector3d(0.1, -2.5, 140.125);
    s.axis = Vector3d(0.6, 0.0, 0.8);
    StageCalibration st;
    st.matrix << 1.01, 0.02, 0, -0.03, 0.99, 0.001, 0, 0.1, 1.2;
    s.stage = st;
    CalibrationStore back;
    ASSERT_TRUE(back.loadJson(s.toJson()).ok());
    EXPECT_EQ(*back.tip, *s.tip);
    EXPECT_EQ(*back.axis, *s.axis);
    EXPECT_EQ(back.stage->matrix, s.stage->matrix);

    // Parts: only what the file holds changes.
    CalibrationStore partial = back;
    ASSERT_TRUE(partial.loadJson(R"({"tool": {"tip_in_sensor_mm": [1, 2, 3]}})").ok());
    EXPECT_EQ(*partial.tip, Vector3d(1, 2, 3));
    EXPECT_EQ(*partial.axis, *s.axis);
    ASSERT_TRUE(partial.loadJson(R"({"tool": {"axis_in_sensor": [0, 0, 2]}})").ok());
    EXPECT_EQ(*partial.axis, Vector3d(0, 0, 1)) << "the axis is normalised";

    const std::pair<const char*, const char*> bad[] = {
        {"{", "not valid JSON"},
        {"[]", "one JSON object"},
        {R"({"tools": {}})", "tools: unknown key"},
        {R"({"tool": {"tip": [1, 2, 3]}})", "tool.tip: unknown key"},
        {R"({"tool": {"tip_in_sensor_mm": [1, 2]}})", "tool.tip_in_sensor_mm: expected three finite numbers"},
        {R"({"tool": {"axis_in_sensor": [0, 0, 0]}})", "tool.axis_in_sensor: zero vector"},
        {R"({"stage": {"matrix": [[1, 0, 0], [0, 1, 0]]}})", "stage.matrix: expected three rows"},
        {R"({"stage": {"matrix": [[1, 0, 0], [0, 1, 0], [0, "a", 1]]}})", "stage.matrix[2]"},
        {R"({"stage": {"matrix": [[1, 0, 0], [2, 0, 0], [0, 0, 1]]}})", "singular"},
        {R"({})", "holds no calibration"},
    };
    for (const auto& [text, expected] : bad) {
        CalibrationStore t = back;
        const Status r = t.loadJson(text);
        ASSERT_FALSE(r.ok()) << text;
        EXPECT_EQ(r.kind(), ErrorKind::BadInput);
        EXPECT_NE(r.message().find(expected), std::string::npos) << text << " -> " << r.message();
        EXPECT_EQ(*t.tip, *back.tip) << "a refused file changed the calibration";
    }
}

TEST(CalibrationStore, ReportsShowTheTruthsError) {
    SimulatedWorld world(loadScenario("default"));
    world.connectAndEnable();
    const PivotProcedureResult pivot = simulatePivotCalibration(world);
    ASSERT_TRUE(pivot.fit.ok) << pivot.fit.reason;
    const std::string withTruth = pivotReportHtml(pivot, &world);
    EXPECT_NE(withTruth.find("RMS error"), std::string::npos);
    EXPECT_NE(withTruth.find("truth: tip"), std::string::npos);
    EXPECT_EQ(pivotReportHtml(pivot, nullptr).find("truth"), std::string::npos);

    PivotProcedureResult refused = pivot;
    refused.fit.ok = false;
    refused.fit.reason = "too few poses <3";
    EXPECT_EQ(pivotReportHtml(refused, &world),
              "<span style='color:#c02020'><b>Refused:</b> too few poses &lt;3</span>");

    CalibrationStore s;
    s.stage = StageCalibration{world.stageMatrix()};
    const std::string accepted = acceptedStageHtml(*s.stage, &world);
    EXPECT_NE(accepted.find("(loaded)"), std::string::npos);
    EXPECT_NE(accepted.find("s1 0.00°, scale 0.00%"), std::string::npos) << accepted;
}
