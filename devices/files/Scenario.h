#pragma once
// A scenario: the simulated world (robot ground truth, tracker model) and the plan, exactly
// as ../shared/contract.md defines the JSON file. All poses are child-to-parent; units are mm
// and degrees here as in the file (radians only inside the maths).
#include <array>
#include <string>

#include "control/geometry/Geometry.h"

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

struct TrackerSpec {
    std::string preset = "fob-2004";
    double positionRmsMm = 2.54;     // 3-D RMS; per-axis sigma = rms / sqrt(3)
    double orientationRmsDeg = 0.5;
    double rateHz = 100.0;
    double latencyMs = 0.0;
    double dropoutProbability = 0.0;
};

struct PlanSpec {
    Vector3d entryMm = Vector3d::Zero();   // tracker frame
    Vector3d targetMm = Vector3d::Zero();  // tracker frame
};

struct Scenario {
    std::string name;
    unsigned long long seed = 1;
    RobotSpec robot;
    TrackerSpec tracker;
    PlanSpec plan;
};

}  // namespace vrcm
