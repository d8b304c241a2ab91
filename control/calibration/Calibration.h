#pragma once
// Calibration results as the controller uses them (../shared/method.md, "What must be known").
// Plain value types; produced by the pivot, spin and stage-axis calibrations (or, for
// `--calibration ideal`, from the simulator's ground truth).
#include "control/geometry/Geometry.h"

namespace vrcm {

// The sensor-to-tool relation: needle tip and base points in the SENSOR frame, valid at
// insertion depth 0 (at depth d both move by d * axisInSensor()). From calibration, base is
// tip - nominalLengthMm * axis (only the direction base -> tip is measurable by the tracker);
// from ground truth it is the true base point.
struct ToolCalibration {
    Vector3d tipInSensorMm = Vector3d::Zero();
    Vector3d baseInSensorMm = Vector3d::Zero();
    // Unit vector from base to tip, in the sensor frame.
    Vector3d axisInSensor() const { return (tipInSensorMm - baseInSensorMm).normalized(); }
    // Tip and base in the tracker frame for a sensor pose (depth 0).
    Vector3d tipInTracker(const Pose& sensorToTracker) const { return sensorToTracker * tipInSensorMm; }
    Vector3d baseInTracker(const Pose& sensorToTracker) const { return sensorToTracker * baseInSensorMm; }
};

// The Cartesian stage in tracker coordinates: dp_tracker = matrix * dq, with dq in commanded
// mm and dp in tracker mm (column i = axis i's direction times its scale).
struct StageCalibration {
    Matrix3d matrix = Matrix3d::Identity();
    // The stage increment that moves a tracked point by dpTrackerMm (matrix^-1 dp).
    Vector3d commandFor(const Vector3d& dpTrackerMm) const { return matrix.lu().solve(dpTrackerMm); }
};

// The nominal needle length used to place the base point from a calibrated axis.
constexpr double kNominalNeedleLengthMm = 100.0;

}  // namespace vrcm
