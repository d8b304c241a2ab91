#pragma once
// What the station draws of the needle (PlannerLogic::needle()), in the tracker frame.
#include <optional>

#include "control/geometry/Geometry.h"

namespace vrcm {

// The needle as the view draws it: from the ground truth where the devices offer one (with
// the sensor and the RCM point; the hub's snapshot, safe on the GUI thread during a job), or
// from the last OK tracker sample and the accepted tool calibration. Tracker frame.
struct NeedleDrawing {
    Vector3d tipMm = Vector3d::Zero();
    Vector3d baseMm = Vector3d::Zero();
    Pose sensorToTracker = Pose::Identity();
    std::optional<Vector3d> rcmPointMm;  // truth only
    bool truth = false;                  // from the ground truth (else measured)
};

}  // namespace vrcm
