#pragma once
// A scenario: the simulated world (robot ground truth, tracker model) and the plan, exactly
// as ../shared/contract.md defines the JSON file. All poses are child-to-parent; units are mm
// and degrees here as in the file (radians only inside the maths).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "control/geometry/Geometry.h"
#include "devices/sim/FaultSpec.h"

namespace vrcm {

struct Range {
    double min = 0.0;
    double max = 0.0;
    bool contains(double v) const { return v >= min && v <= max; }
};

struct StageSpec {
    std::array<Vector3d, 3> axes{Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ()};
    Vector3d scale = Vector3d::Ones();  // true mm per commanded mm
    std::array<Range, 3> limitsMm{Range{-150, 150}, Range{-150, 150}, Range{-150, 150}};
    double executionError = 0.0;        // sigma of the relative execution error per move
    Vector3d startMm = Vector3d::Zero();
};

struct RotationStageSpec {
    Range alphaLimitsDeg{-90, 90};
    Range betaLimitsDeg{-90, 90};
    Eigen::Vector2d scale = Eigen::Vector2d::Ones();  // true degree per commanded degree
    double executionError = 0.0;
    double startAlphaDeg = 0.0;
    double startBetaDeg = 0.0;
};

struct NeedleSpec {
    Vector3d tipMm{0, 0, -40};   // in the RCM frame; the RCM point is the origin
    Vector3d baseMm{0, 0, 60};
};

struct InsertionSpec {
    Range limitsMm{0, 150};
    double scale = 1.0;
};

struct RobotSpec {
    Pose baseToTracker = Pose::Identity();      // "base"
    StageSpec stage;
    Pose rcmToCarriage = Pose::Identity();      // "passive_arm"
    RotationStageSpec rotationStage;
    NeedleSpec needle;
    Pose sensorToRcm = Pose::Identity();        // "sensor"
    InsertionSpec insertion;
    double stepTimeS = 0.04;
};

// A static, smooth, seeded error field over the tracker volume (docs/scenario-format.md,
// "Tracker error models"): a position bias b(p) and an orientation bias r(p) (a small rotation
// of the reported orientation) as functions of the sensor's true position p, with the given
// 3-D RMS over a cube of side volumeSizeMm centred at volumeCenterMm and a squared-exponential
// spatial correlation of length correlationLengthMm. The same pose always reads the same bias.
struct DistortionSpec {
    double positionRmsMm = 0.0;
    double orientationRmsDeg = 0.0;
    double correlationLengthMm = 100.0;
    Vector3d volumeCenterMm = Vector3d::Zero();
    double volumeSizeMm = 300.0;
    // The field's own seed; absent: drawn from the world's seed (a new field every trial).
    std::optional<unsigned long long> seed;
};

// A local distortion source (metal): a bias that grows as 1/r^3 towards positionMm,
// positionErrorMm and orientationErrorDeg at referenceDistanceMm, held at its core radius.
struct MetalSpec {
    Vector3d positionMm = Vector3d::Zero();
    double referenceDistanceMm = 100.0;
    double positionErrorMm = 1.0;      // radial, away from the metal
    double orientationErrorDeg = 0.5;  // about orientationAxis
    Vector3d orientationAxis = Vector3d::UnitZ();  // unit
    double coreRadiusMm = 10.0;
};

struct TrackerSpec {
    std::string preset = "fob-2004";
    double positionRmsMm = 2.54;     // 3-D RMS of the jitter; per-axis sigma = rms / sqrt(3)
    double orientationRmsDeg = 0.5;
    double rateHz = 100.0;
    double latencyMs = 0.0;
    double dropoutProbability = 0.0;
    // AR(1) correlation time of the jitter (s): consecutive samples correlate with
    // exp(-1 / (rate_hz * jitterCorrelationS)); 0: white (independent samples).
    double jitterCorrelationS = 0.0;
    std::optional<DistortionSpec> distortion;  // absent: no static field
    std::optional<MetalSpec> metal;            // absent: no local source
};

// In which frame the plan's coordinates are true: World, points of the undistorted world
// (a plan from images registered to it); Tracker, the readings of the distorted tracker at the
// physical points (a plan digitised with the same tracker, as in the article). The controller
// gets the numbers as written either way; the ground-truth metrics use the physical points.
enum class PlanFrame { World, Tracker };
const char* toString(PlanFrame f);  // "world", "tracker"

struct PlanSpec {
    Vector3d entryMm = Vector3d::Zero();   // tracker frame (see frame)
    Vector3d targetMm = Vector3d::Zero();  // tracker frame (see frame)
    PlanFrame frame = PlanFrame::World;
};

struct Scenario {
    std::string name;
    unsigned long long seed = 1;
    RobotSpec robot;
    TrackerSpec tracker;
    PlanSpec plan;
    // Injected faults (docs/scenario-format.md, "faults"): the station applies them between
    // the controller and the devices, whatever the devices are. Empty: none.
    std::vector<FaultSpec> faults;
};

}  // namespace vrcm
