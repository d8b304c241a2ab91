// Calibration files: the planner's format read as it always was, provenance, round trip, and
// every bad input refused with a message naming the file and the field.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "devices/files/CalibrationFile.h"

using namespace vrcm;

namespace {
std::string refusal(const std::string& text) {
    const Result<CalibrationFile> f = parseCalibrationFile(text, "cal.json");
    if (f) return "";
    EXPECT_EQ(f.error().kind, ErrorKind::BadInput);
    return f.message();
}
}  // namespace

TEST(CalibrationFile, ThePlannersFilesReadAsTheyAlwaysDid) {
    // As the planner wrote them (QJson, keys sorted, no provenance).
    const std::string planner = R"({
    "stage": {
        "matrix": [
            [1.01, 0.02, 0],
            [0, 0.99, 0.01],
            [0, 0, 1]
        ]
    },
    "tool": {
        "axis_in_sensor": [0, 0, -2],
        "tip_in_sensor_mm": [1.5, -2, -40]
    }
})";
    const Result<CalibrationFile> f = parseCalibrationFile(planner);
    ASSERT_TRUE(f) << f.message();
    ASSERT_TRUE(f->complete());
    EXPECT_EQ(*f->tipInSensorMm, Vector3d(1.5, -2, -40));
    EXPECT_EQ(*f->axisInSensor, Vector3d(0, 0, -1));  // normalised
    EXPECT_EQ(f->stage->matrix(0, 1), 0.02);
    EXPECT_EQ(f->stage->matrix(1, 2), 0.01);  // row-major
    EXPECT_TRUE(f->provenance.empty());
    const CalibrationSet set = f->calibrationSet().value();
    EXPECT_EQ(set.tool.tipInSensorMm, Vector3d(1.5, -2, -40));
    EXPECT_EQ(set.tool.baseInSensorMm, Vector3d(1.5, -2, -40 + kNominalNeedleLengthMm));
    EXPECT_EQ(set.stage.matrix, f->stage->matrix);

    // Either part alone.
    const Result<CalibrationFile> stageOnly = parseCalibrationFile(R"({"stage": {"matrix": [[1,0,0],[0,1,0],[0,0,1]]}})");
    ASSERT_TRUE(stageOnly);
    EXPECT_FALSE(stageOnly->tipInSensorMm);
    EXPECT_FALSE(stageOnly->complete());
    const Result<CalibrationSet> incomplete = stageOnly->calibrationSet();
    ASSERT_FALSE(incomplete);
    EXPECT_NE(incomplete.message().find("tool.tip_in_sensor_mm"), std::string::npos);
    EXPECT_TRUE(parseCalibrationFile(R"({"tool": {"tip_in_sensor_mm": [0, 0, -40]}})"));
}

TEST(CalibrationFile, RoundTripWithProvenance) {
    CalibrationFile f;
    f.tipInSensorMm = Vector3d(0.1, 0.2, -39.9);
    f.axisInSensor = Vector3d(0.01, -0.02, -1).normalized();
    StageCalibration st;
    st.matrix << 1.0000000000000002, 0.1, 0, 0, 0.9, 0.3, 1e-17, 0, 1.2;
    f.stage = st;
    f.provenance.createdUtc = utcTimestamp();
    f.provenance.method = "pivot, spin and stage calibrations";
    f.provenance.devices = "simulated (default, tracker fob-2004)";
    f.provenance.pivotRmsErrorMm = 0.41;
    f.provenance.stageResidualRmsMm = 0.32;
    const std::string text = calibrationFileToJson(f);
    const Result<CalibrationFile> back = parseCalibrationFile(text);
    ASSERT_TRUE(back) << back.message() << "\n" << text;
    EXPECT_EQ(*back->tipInSensorMm, *f.tipInSensorMm);  // bit for bit
    EXPECT_EQ(*back->axisInSensor, *f.axisInSensor);
    EXPECT_EQ(back->stage->matrix, f.stage->matrix);
    EXPECT_EQ(back->provenance.createdUtc, f.provenance.createdUtc);
    EXPECT_EQ(back->provenance.method, f.provenance.method);
    EXPECT_EQ(back->provenance.devices, f.provenance.devices);
    EXPECT_EQ(back->provenance.pivotRmsErrorMm, 0.41);
    EXPECT_FALSE(back->provenance.spinErrorDeg);
    EXPECT_EQ(back->provenance.stageResidualRmsMm, 0.32);
    EXPECT_EQ(f.provenance.createdUtc.size(), 20u);  // 2026-12-15T05:50:00Z
    EXPECT_EQ(f.provenance.createdUtc.back(), 'Z');

    // Saved and loaded through a file.
    const std::string path = std::string(VRCM_BINARY_DIR) + "/test-calibration-file.json";
    ASSERT_TRUE(saveCalibrationFile(path, f));
    const Result<CalibrationFile> loaded = loadCalibrationFile(path);
    ASSERT_TRUE(loaded) << loaded.message();
    EXPECT_EQ(loaded->stage->matrix, f.stage->matrix);
    std::remove(path.c_str());
    const Result<CalibrationFile> gone = loadCalibrationFile(path);
    ASSERT_FALSE(gone);
    EXPECT_EQ(gone.error().kind, ErrorKind::Io);
    EXPECT_EQ(gone.message(), path + ": cannot open file");
    const Status unwritable = saveCalibrationFile("/nonexistent-dir/cal.json", f);
    ASSERT_FALSE(unwritable);
    EXPECT_EQ(unwritable.kind(), ErrorKind::Io);
}

TEST(CalibrationFile, BadInputIsRefusedNamingTheField) {
    struct Case {
        const char* text;
        const char* expect;
    };
    const Case cases[] = {
        {"{", "cal.json: malformed JSON at line 1, column 1"},
        {"[1, 2]", "cal.json: the file must hold one JSON object"},
        {"{}", "cal.json: the file holds no calibration"},
        {R"({"tool": {}, "colour": 1})", "cal.json: colour: unknown key"},
        {R"({"tool": {"tip": [0,0,0]}})", "cal.json: tool.tip: unknown key"},
        {R"({"tool": {"tip_in_sensor_mm": [0,0]}})", "cal.json: tool.tip_in_sensor_mm: expected three finite numbers"},
        {R"({"tool": {"tip_in_sensor_mm": [0,"a",0]}})", "tool.tip_in_sensor_mm: expected three finite numbers"},
        {R"({"tool": {"axis_in_sensor": [0,0,0]}})", "cal.json: tool.axis_in_sensor: zero vector"},
        {R"({"stage": {"matrix": [[1,0,0],[0,1,0]]}})", "cal.json: stage.matrix: expected three rows"},
        {R"({"stage": {"matrix": [[1,0,0],[0,1,0],[1,1]]}})", "cal.json: stage.matrix[2]: expected three finite numbers"},
        {R"({"stage": {"matrix": [[1,0,0],[2,0,0],[0,0,1]]}})", "cal.json: stage.matrix: singular (axes coplanar)"},
        {R"({"stage": {"axes": 1}})", "cal.json: stage.axes: unknown key"},
        {R"({"tool": {"tip_in_sensor_mm": [0,0,-40]}, "provenance": {"when": "now"}})", "provenance.when: unknown key"},
        {R"({"tool": {"tip_in_sensor_mm": [0,0,-40]}, "provenance": {"method": 3}})", "provenance.method: expected a string"},
        {R"({"tool": {"tip_in_sensor_mm": [0,0,-40]}, "provenance": {"spin_error_deg": "x"}})",
         "provenance.spin_error_deg: expected a finite number"},
        {R"({"tool": 5})", "cal.json: tool: expected an object"},
    };
    for (const Case& c : cases) {
        const std::string e = refusal(c.text);
        EXPECT_NE(e.find(c.expect), std::string::npos) << c.text << " -> '" << e << "'";
        EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    }
}
