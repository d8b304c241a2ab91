#pragma once
// Spin calibration (as PLUS does it): the needle axis in the sensor frame from rotations of
// the tool about its own shaft. For a relative rotation R_rel = R_a^T R_b (sensor frame) about
// the shaft, (R_rel - I) u = 0, so u is the eigenvector of the smallest eigenvalue of
//     A = sum (R_rel - I)^T (R_rel - I).
// Pairs are (k, k + ceil(n/2)): each pose is used once, the pairs are independent, and for a
// slow continuous spin they are far apart in angle. The sign is chosen so that u points from
// the base to the tip, using the tip from the pivot calibration and the assumption that the
// sensor sits on the base side of the tip along the shaft (it is mounted on the tool holder,
// above the tip): u . tip_sensor > 0.
//
// errorDeg is the first-order standard error of the axis direction (RMS angle, degrees):
// with residuals r = (R_rel - I) u, sigma^2 = sum |r|^2 / (2m - 2) (the residuals lie in the
// plane normal to u) and var(angle) = sigma^2 (1/lambda_2 + 1/lambda_3).
#include <string>
#include <vector>

#include "control/calibration/Calibration.h"
#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

struct SpinCalibrationOptions {
    int minPoses = 10;
    double minSpinDeg = 15.0;     // the largest relative rotation must reach this
    double maxErrorDeg = 5.0;     // refuse a less certain axis
    double minTipAlongAxisMm = 1.0;  // |u . tip| below this: the sign is ambiguous, refuse
};

struct SpinCalibrationResult {
    Status status =
        Status::refused("spin calibration not run");  // Refused, or the collection's failure
    bool ok() const { return status.ok(); }
    Vector3d axisInSensor = Vector3d::UnitZ();  // unit, base -> tip, sensor frame
    double errorDeg = 0.0;
    int posesUsed = 0;
    double spinRangeDeg = 0.0;                  // largest relative rotation among the pairs
    // RMS over the pairs of |(R_rel - I) u| (as an angle): what the fitted axis leaves
    // unexplained. Jitter of RMS angle s alone leaves about sqrt(4/3) s.
    double residualRmsDeg = 0.0;
};

SpinCalibrationResult calibrateSpin(const std::vector<Pose>& sensorToTracker, const Vector3d& tipInSensorMm,
                                    const SpinCalibrationOptions& options = {});

// The tool calibration the controller uses: tip from the pivot, base = tip - length * axis.
ToolCalibration makeToolCalibration(const Vector3d& tipInSensorMm, const Vector3d& axisInSensor,
                                    double nominalLengthMm = kNominalNeedleLengthMm);

}  // namespace vrcm
