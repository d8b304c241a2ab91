#pragma once
// Pivot calibration (after PLUS's vtkIGSIOPivotCalibrationAlgo): the needle tip rests in a
// divot while the tool is pivoted; every sensor pose (R_k, t_k) then satisfies
//     R_k * tip_sensor + t_k = pivot_point_tracker,
// which is stacked into the 3n x 6 least-squares problem [R_k  -I] [tip; pivot] = -t_k.
// Poses whose residual lies beyond mean + 3 sd of the residuals are rejected and the fit is
// repeated until none is. The calibration is refused, with a reason, for too few poses, too
// little rotation (the problem is then ill-posed) or an RMS error above the threshold.
// Input poses are sensorToTracker readings whose status was OK (callers skip the others).
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

struct PivotCalibrationOptions {
    int minPoses = 10;
    double minRotationDeg = 15.0;   // largest rotation between two poses must reach this
    double maxRmsErrorMm = 5.0;     // refuse above this RMS residual
    double outlierSigma = 3.0;      // reject residuals beyond mean + outlierSigma * sd
    int maxOutlierIterations = 10;
};

struct PivotCalibrationResult {
    // Refused (the data do not determine the fit: too few poses, too little rotation, an RMS
    // error above the threshold) or the failure that stopped the collection; the figures below
    // are filled as far as the fit got (a refused RMS still reports rmsErrorMm).
    Status status = Status::refused("pivot calibration not run");
    bool ok() const { return status.ok(); }
    Vector3d tipInSensorMm = Vector3d::Zero();    // tip offset, sensor frame
    Vector3d pivotPointMm = Vector3d::Zero();     // divot, tracker frame
    double meanErrorMm = 0.0;                     // mean |R_k tip + t_k - pivot| over used poses
    double rmsErrorMm = 0.0;                      // RMS of the same
    int posesUsed = 0;
    int outliers = 0;
    double rotationSpanDeg = 0.0;                 // largest rotation between two poses (approx.)
    // First-order standard error of the tip estimate (3-D RMS), from the residuals and the
    // pose geometry: the heteroscedasticity-consistent (sandwich) covariance
    // (A^T A)^-1 (sum_k A_k^T e_k e_k^T A_k) (A^T A)^-1 * 3n / (3n - 6), tip block's trace.
    double tipStandardErrorMm = 0.0;
};

PivotCalibrationResult calibratePivot(const std::vector<Pose>& sensorToTracker,
                                      const PivotCalibrationOptions& options = {});

// The acceptance threshold (maxRmsErrorMm) for a tracker of the given nominal accuracy, the
// 3-D RMS figures a data sheet gives (mm, deg):
//     3 sqrt(rms_pos^2 + (rms_rot_rad * 150 mm)^2) + 0.5 mm.
// The tip's position error per pose is the position noise plus the orientation noise over
// the sensor-to-tip lever (150 mm: a needle tip seen from a sensor on its holder); data at
// the nominal accuracy stay well inside three times that; the 0.5 mm leave room for the tip
// moving in the divot. An ideal tracker gives 0.5 mm.
double pivotRmsThresholdMm(double positionRmsMm, double orientationRmsDeg);

// The largest rotation angle between two of the poses' orientations, found by two
// farthest-point passes (exact for two poses, a close lower bound in general; O(n)).
double rotationSpanDeg(const std::vector<Pose>& poses);

}  // namespace vrcm
