// The station's scene file (devices/files/SceneFile.h): a round trip keeps every field exactly;
// a misspelt key, a wrong type, another schema, a newer major version, a bad embedded scenario
// or calibration and a degenerate camera are refused with one message naming the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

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
    EXPECT_NE(refusal(edited("\"version\": \"1.1\"", "\"version\": \"2.0\""))
                  .find("newer than this vrcm reads"),
              std::string::npos);
    EXPECT_NE(refusal(edited("\"version\": \"1.1\"", "\"version\": \"one\""))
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

// Scene format 1.1: the Image module's state (issue 14; the registration, issue 16).
TEST(SceneFile, TheImagePartRoundTripsAndARegistrationMustBeRigid) {
    StationScene a = example();
    SceneImage im;
    im.volume = "/data/ct/phantom.nrrd";
    im.fiducials = {{"F-1", Vector3d(10.5, -20.25, 30.0), Vector3d(1.0, 2.0, 3.0)},
                    {"F-2", Vector3d(-10.0, 5.0, 1.0 / 3.0), std::nullopt}};
    im.entryRas = Vector3d(0.0, 80.0, 0.0);
    im.targetRas = Vector3d(0.0, 20.0, 5.0);
    im.planOnImage = true;
    SceneRegistration reg;
    reg.imageToTracker = makePose(rotationFromAxisAngleDeg(Vector3d(1, 2, 3).normalized(), 33.0),
                                  Vector3d(100.0, -50.0, 1.0 / 7.0));
    reg.source = "fiducial registration (7 points)";
    reg.created = "2026-12-23T19:40:00Z";
    reg.freMm = 0.42;
    reg.points = 7;
    im.registration = reg;
    a.image = im;
    const std::string text = sceneFileToJson(a);
    EXPECT_NE(text.find("\"version\": \"1.1\""), std::string::npos);
    const Result<StationScene> r = parseSceneFile(text, "scene.json");
    ASSERT_TRUE(r.ok()) << r.message();
    ASSERT_TRUE(r->image.has_value());
    const SceneImage& b = *r->image;
    EXPECT_EQ(b.volume, im.volume);
    EXPECT_FALSE(b.samplePhantom);
    ASSERT_EQ(b.fiducials.size(), 2u);
    EXPECT_EQ(b.fiducials[0].label, "F-1");
    EXPECT_EQ(b.fiducials[0].ras, im.fiducials[0].ras);
    EXPECT_EQ(*b.fiducials[0].trackerMm, *im.fiducials[0].trackerMm);
    EXPECT_FALSE(b.fiducials[1].trackerMm.has_value());
    EXPECT_EQ(b.fiducials[1].ras, im.fiducials[1].ras) << "exactly";
    EXPECT_EQ(*b.entryRas, *im.entryRas);
    EXPECT_EQ(*b.targetRas, *im.targetRas);
    EXPECT_TRUE(b.planOnImage);
    ASSERT_TRUE(b.registration.has_value());
    EXPECT_EQ(b.registration->imageToTracker.matrix(), reg.imageToTracker.matrix()) << "exactly";
    EXPECT_EQ(b.registration->source, reg.source);
    EXPECT_EQ(b.registration->created, reg.created);
    EXPECT_EQ(*b.registration->freMm, 0.42);
    EXPECT_EQ(b.registration->points, 7);

    // A 1.0 scene (no image) is still read; one without the key has no image.
    std::string old = sceneFileToJson(example());
    old.replace(old.find("\"version\": \"1.1\""), 16, "\"version\": \"1.0\"");
    const Result<StationScene> r0 = parseSceneFile(old, "old.json");
    ASSERT_TRUE(r0.ok()) << r0.message();
    EXPECT_FALSE(r0->image.has_value());

    // Refusals name the field.
    const auto with = [&](const std::string& from, const std::string& to) {
        std::string t = text;
        const std::size_t at = t.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) t.replace(at, from.size(), to);
        return t;
    };
    EXPECT_NE(refusal(with("\"source\": \"fiducial", "\"sauce\": \"fiducial"))
                  .find("image.registration.sauce: unknown key"),
              std::string::npos);
    EXPECT_NE(refusal(with("\"label\": \"F-2\"", "\"label\": \"F-1\""))
                  .find("image.fiducials[1].label: 'F-1' is used twice"),
              std::string::npos);
    EXPECT_NE(refusal(with("\"sample_phantom\": false", "\"sample_phantom\": true"))
                  .find("image: a sample phantom and a volume file cannot both be set"),
              std::string::npos);
    // A scaled matrix (first element doubled) is not a registration; nor a reflection.
    for (const double factor : {2.0, -1.0}) {
        nlohmann::json doc = nlohmann::json::parse(text);
        auto& row = doc["image"]["registration"]["image_to_tracker"][0];
        row[0] = factor * row[0].get<double>();
        if (factor < 0) {
            row[1] = -row[1].get<double>();
            row[2] = -row[2].get<double>();
        }
        EXPECT_NE(refusal(doc.dump(2))
                      .find("image.registration.image_to_tracker: is not a rigid transform"),
                  std::string::npos)
            << factor;
    }
}
