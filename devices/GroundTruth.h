#pragma once
// The simulated world's ground truth, for metrics, tests and the "ideal" calibration. The
// controller never sees this interface: it works from tracker readings and its calibrations.
// Every point and direction here is in the tracker frame unless its name says otherwise; all
// values are noise-free and current (at the clock's present time).
#include <optional>

#include "control/calibration/Calibration.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

// True joint values: stage coordinates in nominal (commanded) mm as the contract defines q
// (commanded increments accumulated with their execution errors), rotation-stage angles in
// true degrees, insertion depth in true mm.
struct JointValues {
    Vector3d stageMm = Vector3d::Zero();
    double alphaDeg = 0.0;
    double betaDeg = 0.0;
    double depthMm = 0.0;
};

class GroundTruth {
public:
    virtual ~GroundTruth() = default;
    // The robot-mounted sensor: T_tracker_sensor of the contract.
    virtual Pose sensorToTracker() const = 0;
    // The sensor's pose as the tracker reads it without its jitter: through the tracker's
    // static distortion (devices/sim/TrackerDistortion.h) where it has one, else the pose.
    virtual Pose sensorAsRead() const { return sensorToTracker(); }
    // The rotated RCM frame, T_base * Trans(S q) * T_arm * Rx(alpha) * Ry(beta).
    virtual Pose rcmToTracker() const = 0;
    // Needle tip and base at the current depth, and the unit axis base -> tip.
    virtual Vector3d tipInTracker() const = 0;
    virtual Vector3d baseInTracker() const = 0;
    virtual Vector3d axisInTracker() const = 0;
    virtual JointValues joints() const = 0;
    // Tracker mm per commanded mm: R_base * S (column i = s_i * R_base * a_i).
    virtual Matrix3d stageMatrix() const = 0;
    // The true tool transform: needle tip and base in the sensor frame at depth 0 (the
    // tool calibration's reference; at depth d both move by d along the axis).
    virtual ToolCalibration trueTool() const = 0;
    // The point of the undistorted world whose position the tracker reads as readingMm (the
    // inverse of the tracker's static distortion, devices/sim/TrackerDistortion.h; the reading
    // itself for a tracker without one). nullopt when this truth does not know the tracker's
    // distortion: a plan given in the tracker's frame (docs/scenario-format.md, plan.frame)
    // then has no ground truth to be measured against.
    virtual std::optional<Vector3d> worldPointReadAs(const Vector3d& readingMm) const {
        (void)readingMm;
        return std::nullopt;
    }
};

}  // namespace vrcm
