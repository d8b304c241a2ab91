#pragma once
// The station's scene file (File > Save scene / Open scene; docs/scene-format.md): everything
// the planner needs to come back to where the operator was, in one JSON file, as 3D Slicer's
// .mrml scene holds a whole session's set-up:
//   {"schema": "vrcm-scene", "version": "1.0",
//    "scenario": {...},                      the world, as a scenario file holds it
//    "plan": {"entry_mm": [..], "target_mm": [..]},       tracker frame, mm
//    "devices": {"tracker": URL, "robot": URL},
//    "calibration": {...},                   optional: the accepted parts, as a calibration file
//    "ideal_calibration": false,             the devices' ground truth stood for the calibrations
//    "workflow": {"workflow", "strategy", "heuristic", "parameters": {KEY: number},
//                 "insert", "confirm_insertion"},
//    "camera": {"position_mm", "focal_point_mm", "view_up", "view_angle_deg"},  optional
//    "image": {...}}                         optional (1.1): the volume, fiducials, the plan on
//                                            the image and the registration ImageToTracker
// Strict as every file of the station (devices/files/StrictJson.h): a key that is not one of
// these is refused naming it, so is a wrong type or a newer major version; the embedded
// scenario and calibration are read by their own readers (their refusals name the field,
// prefixed "scenario." / "calibration."). Whether the plan is within reach, the URLs
// connectable, the choice runnable is the planner's to check when it applies the scene.
// The registration is saved with where it came from and when (as Slicer's scene keeps its
// transforms); it holds only while the patient or phantom has not moved relative to the
// tracker, which the planner says when it restores one.
#include <map>
#include <optional>
#include <string>

#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/Scenario.h"

namespace vrcm {

constexpr const char* kSceneSchema = "vrcm-scene";
constexpr int kSceneMajor = 1;
constexpr int kSceneMinor = 1;

struct SceneCamera {
    Vector3d positionMm = Vector3d(0, 0, 500);
    Vector3d focalPointMm = Vector3d::Zero();
    Vector3d viewUp = Vector3d::UnitY();
    double viewAngleDeg = 30.0;
};

struct SceneWorkflow {
    std::string workflow = "hybrid";
    std::string strategy = "jacobian";
    std::string heuristic = "cross";
    std::map<std::string, double> parameters;
    bool insert = true;
    bool confirmInsertion = true;
};

struct SceneFiducial {
    std::string label;
    Vector3d ras = Vector3d::Zero();    // image RAS, mm
    std::optional<Vector3d> trackerMm;  // where it was touched, tracker frame
};

struct SceneRegistration {
    Pose imageToTracker = Pose::Identity();  // rigid (checked on reading)
    std::string source;                      // how it was made
    std::string created;                     // ISO 8601 UTC
    std::optional<double> freMm;
    int points = 0;
};

// The Image module's state (issue 14): volume file (or the scenario's sample phantom), the
// fiducials, the plan on the image and the registration.
struct SceneImage {
    std::string volume;          // a volume file or DICOM folder; "" for none or the sample phantom
    std::string dicomSeries;     // the series chosen in a folder of several
    bool samplePhantom = false;  // the scenario's generated CT phantom (devices/phantom)
    std::vector<SceneFiducial> fiducials;
    std::optional<Vector3d> entryRas, targetRas;
    bool planOnImage = false;
    std::optional<SceneRegistration> registration;
};

struct StationScene {
    Scenario scenario;
    Plan plan;
    std::string trackerUrl = "sim", robotUrl = "sim";
    std::optional<CalibrationFile> calibration;
    bool idealCalibration = false;
    SceneWorkflow workflow;
    std::optional<SceneCamera> camera;
    std::optional<SceneImage> image;
};

// `origin` (a file name) prefixes messages. BadInput for content.
Result<StationScene> parseSceneFile(const std::string& jsonText,
                                    const std::string& origin = "scene");
// Io when the file cannot be read (the message names the path).
Result<StationScene> loadSceneFile(const std::string& path);
std::string sceneFileToJson(const StationScene& scene);
// Written whole or not at all (devices/files/AtomicFile.h).
Status saveSceneFile(const std::string& path, const StationScene& scene);

}  // namespace vrcm
