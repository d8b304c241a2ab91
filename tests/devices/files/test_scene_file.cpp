// The station's scene file (devices/files/SceneFile.h): a round trip keeps every field exactly;
// a misspelt key, a wrong type, another schema, a newer major version, a bad embedded scenario
// or calibration and a degenerate camera are refused with one message naming the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "devices/files/ScenarioFile.h"
#include "devices/files/SceneFile.h"

using namespace vrcm;

namespace {

StationScene example() {
    StationScene s;
    s.scenario = loadScenario("skewed");
    s.plan.entryMm = Vector3d(1.25, -3.5, 10.0 / 3.0);
    s.plan.targetMm = Vector3d(4.0, 2.0, -70.123456789012);
    s.trackerUrl = "igtl://127.0.0.1:18944/NeedleToTracker";
    s.robotUrl = "sim";
    CalibrationFile c;
    c.tipInSensorMm = Vector3d(0.5, -1.0, 101.3);
    c.axisInSensor = Vector3d(0.0, 0.6, 0.8);
    c.provenance.method = "pivot and spin (planner)";
    c.provenance.pivotRmsErrorMm = 0.21;
    s.calibration = c;
    s.idealCalibration = false;
    s.workflow.workflow = "virtual-rcm";
    s.workflow.strategy = "fixed";
    s.workflow.heuristic = "distance";
    s.workflow.parameters = {{"fixed.incrementDeg", 0.75}};
    s.workflow.insert = false;
    s.workflow.confirmInsertion = false;
    s.camera =
        SceneCamera{Vector3d(300, -200.5, 150), Vector3d(10, 20, -30), Vector3d(0, 0, 1), 25.0};
    return s;
}

std::string refusal(const std::string& text) {
    const Result<StationScene> r = parseSceneFile(text, "scene.json");
    EXPECT_FALSE(r.ok()) << "accepted: " << text.substr(0, 200);
    if (r.ok()) return {};
    EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
    return r.error().message;
}

// The example's text with `from` replaced by `to` (its first occurrence, or its last with
// `last`: the scene's own plan comes after the embedded scenario's; the test fails when `from`
// is absent).
std::string edited(const std::string& from, const std::string& to, bool last = false) {
    std::string t = sceneFileToJson(example());
    const std::size_t at = last ? t.rfind(from) : t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
}

}  // namespace

TEST(SceneFile, RoundTripKeepsEveryField) {
    const StationScene a = example();
    const Result<StationScene> r = parseSceneFile(sceneFileToJson(a), "scene.json");
    ASSERT_TRUE(r.ok()) << r.message();
    const StationScene& b = *r;
    EXPECT_EQ(scenarioToJson(b.scenario), scenarioToJson(a.scenario));
    EXPECT_EQ(b.plan.entryMm, a.plan.entryMm) << "exactly, not to a printed precision";
    EXPECT_EQ(b.plan.targetMm, a.plan.targetMm);
    EXPECT_EQ(b.trackerUrl, a.trackerUrl);
    EXPECT_EQ(b.robotUrl, a.robotUrl);
    ASSERT_TRUE(b.calibration.has_value());
    EXPECT_EQ(*b.calibration->tipInSensorMm, *a.calibration->tipInSensorMm);
    EXPECT_LT((*b.calibration->axisInSensor - *a.calibration->axisInSensor).norm(), 1e-12);
    EXPECT_FALSE(b.calibration->stage.has_value());
    EXPECT_EQ(b.calibration->provenance.method, a.calibration->provenance.method);
    EXPECT_EQ(b.idealCalibration, a.idealCalibration);
    EXPECT_EQ(b.workflow.workflow, "virtual-rcm");
    EXPECT_EQ(b.workflow.strategy, "fixed");
    EXPECT_EQ(b.workflow.heuristic, "distance");
    EXPECT_EQ(b.workflow.parameters, a.workflow.parameters);
    EXPECT_FALSE(b.workflow.insert);
    EXPECT_FALSE(b.workflow.confirmInsertion);
    ASSERT_TRUE(b.camera.has_value());
    EXPECT_EQ(b.camera->positionMm, a.camera->positionMm);
    EXPECT_EQ(b.camera->focalPointMm, a.camera->focalPointMm);
    EXPECT_EQ(b.camera->viewUp, a.camera->viewUp);
    EXPECT_EQ(b.camera->viewAngleDeg, 25.0);

    // No calibration, no camera: both stay absent.
    StationScene bare = example();
    bare.calibration.reset();
    bare.camera.reset();
    const Result<StationScene> r2 = parseSceneFile(sceneFileToJson(bare), "scene.json");
    ASSERT_TRUE(r2.ok()) << r2.message();
    EXPECT_FALSE(r2->calibration.has_value());
    EXPECT_FALSE(r2->camera.has_value());

    // Saved whole and read back from disk.
    const std::string path =
        (std::filesystem::temp_directory_path() / "vrcm-test-scene.vrcm-scene.json").string();
    ASSERT_TRUE(saveSceneFile(path, a).ok());
    const Result<StationScene> f = loadSceneFile(path);
    ASSERT_TRUE(f.ok()) << f.message();
    EXPECT_EQ(f->plan.targetMm, a.plan.targetMm);
    std::filesystem::remove(path);
    const Result<StationScene> gone = loadSceneFile(path);
    ASSERT_FALSE(gone.ok());
    EXPECT_EQ(gone.error().kind, ErrorKind::Io);
    EXPECT_NE(gone.message().find(path), std::string::npos);
}

TEST(SceneFile, BadInputIsRefusedNamingTheField) {
    EXPECT_NE(refusal(edited("\"schema\"", "\"schemaa\"")).find("scene.json: schemaa: unknown key"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"vrcm-scene\"", "\"vrcm-session-log\""))
                  .find("schema: 'vrcm-session-log' is not a vrcm scene"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"version\": \"1.0\"", "\"version\": \"2.0\""))
                  .find("newer than this vrcm reads"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"version\": \"1.0\"", "\"version\": \"one\""))
                  .find("version: 'one' is not MAJOR.MINOR"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"confirm_insertion\"", "\"confirm_insert\""))
                  .find("workflow.confirm_insert: unknown key"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"insert\": false", "\"insert\": 0"))
                  .find("workflow.insert: expected true or false"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"fixed.incrementDeg\": 0.75", "\"fixed.incrementDeg\": \"big\""))
                  .find("workflow.parameters[\"fixed.incrementDeg\"]: expected a finite number"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"entry_mm\": [", "\"entry_mm\": [\"a\", ", true))
                  .find("plan.entry_mm: expected three numbers"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"tracker\": \"igtl", "\"trackers\": \"igtl"))
                  .find("devices.trackers: unknown key"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"view_angle_deg\": 25.0", "\"view_angle_deg\": 190"))
                  .find("camera.view_angle_deg"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"focal_point_mm\": [\n      10.0,\n      20.0,\n      -30.0\n    ]",
                             "\"focal_point_mm\": [300.0, -200.5, 150.0]"))
                  .find("camera: position_mm and focal_point_mm must differ"),
              std::string::npos);
    // The embedded files are read by their own readers; their messages are prefixed.
    const std::string scenario = refusal(edited("\"robot\"", "\"robots\""));
    EXPECT_EQ(scenario.rfind("scene.json: scenario", 0), 0u) << scenario;
    const std::string calibration = refusal(edited("\"tip_in_sensor_mm\"", "\"tip_in_sensor\""));
    EXPECT_EQ(calibration.rfind("scene.json: calibration", 0), 0u) << calibration;
    EXPECT_NE(refusal("[]").find("expected an object"), std::string::npos);
    EXPECT_NE(
        refusal("{\"schema\": \"vrcm-scene\", \"version\": \"1.0\"}").find("scenario: missing"),
        std::string::npos);
}
