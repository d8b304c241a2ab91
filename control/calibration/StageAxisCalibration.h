#pragma once
// Stage-axis calibration (../shared/method.md, "What must be known", 2): the stage is moved to
// a set of stations q_j (commanded mm, relative to where it started) while the rotation stage
// is still, so every point of the tool translates by M q_j. With p_j the averaged tracked
// sensor position at station j, the least-squares fit of
//     p_j = c + M q_j     (c: position at q = 0)
// gives M (tracker mm per commanded mm; column i = axis i's direction times its scale). A
// pattern whose stations do not span three dimensions is refused, as is a fit whose measured
// motion is degenerate (condition number of M above the threshold).
#include <array>
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

struct StageStation {
    Vector3d commandedMm = Vector3d::Zero();  // commanded position relative to the start
    Vector3d positionMm = Vector3d::Zero();   // mean tracked position, tracker frame
    int samples = 1;                          // readings averaged
};

struct StageAxisCalibrationOptions {
    double maxConditionNumber = 1000.0;
    double rankTolerance = 1e-6;  // relative singular value of the centred pattern
};

struct StageAxisCalibrationResult {
    Status status =
        Status::refused("stage calibration not run");  // Refused, or what stopped the pattern
    bool ok() const { return status.ok(); }
    Matrix3d matrix = Matrix3d::Identity();      // M, dp_tracker = M dq
    std::array<Vector3d, 3> axesInTracker{Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ()};
    Vector3d scale = Vector3d::Ones();           // |column i| of M
    Vector3d interAxisAnglesDeg = Vector3d::Zero();  // angles (1,2), (1,3), (2,3)
    double residualRmsMm = 0.0;                  // 3-D RMS of p_j - c - M q_j
    double conditionNumber = 0.0;                // of M (sigma_max / sigma_min)
    int stations = 0;
    Vector3d originMm = Vector3d::Zero();        // c
};

StageAxisCalibrationResult calibrateStageAxes(const std::vector<StageStation>& stations,
                                              const StageAxisCalibrationOptions& options = {});

}  // namespace vrcm
