#pragma once
// The article's heuristic functions (../shared/method.md, "Heuristic functions"), computed
// from tracker readings and the tool calibration only. All points are in the TRACKER frame.
//
// Cross product: h = |(base - tip) x (entry - target)| (raw, mm^2, as the article writes it)
// and its normalised form sin(theta) = h / (|base - tip| |entry - target|), theta the angle
// between the needle axis u = (tip - base)/|tip - base| and the path w = (target - entry)/D.
// It is zero for theta = 0 and for theta = 180 deg: the second is a wrong-way minimum (needle
// base toward the target). Distance metric: d = |tip - entry| and
// d_normal = |(target - tip) x u|, the distance from the target to the needle line; zero also
// when the needle points away from the target ((target - tip).u < 0, wrong way).
//
// The search strategies minimise an objective that equals the heuristic on the right side
// and is mirrored on the wrong side (f = h for theta <= 90 deg, f = 2 h_max - h beyond,
// continuous with zero slope at 90 deg), so a wrong-way minimum is never a minimum of the
// objective and can never be accepted as a solution.
#include "control/workflow/RunTypes.h"

namespace vrcm {

// Needle tip, base and direction in the tracker frame from one reading.
struct NeedleMeasurement {
    Vector3d tipMm = Vector3d::Zero();
    Vector3d baseMm = Vector3d::Zero();
    Vector3d direction() const { return (tipMm - baseMm).normalized(); }  // base -> tip
};
NeedleMeasurement measureNeedle(const Pose& sensorToTracker, const ControllerKnowledge& k);

// The heuristic functions themselves.
double crossProductRaw(const NeedleMeasurement& n, const Plan& plan);         // mm^2
double crossProductNormalised(const NeedleMeasurement& n, const Plan& plan);  // sin(theta)
double tipToEntryDistance(const NeedleMeasurement& n, const Plan& plan);      // d, mm
double needleLineToTargetDistance(const NeedleMeasurement& n, const Plan& plan);  // d_normal
// True when the needle points the wrong way (base toward the target): for the cross
// product u.w < 0, for the distance metric (target - tip).u < 0.
bool isWrongWay(HeuristicKind kind, const NeedleMeasurement& n, const Plan& plan);

// One evaluation of a heuristic at a reading, as the strategies consume it.
struct Evaluation {
    double value = 0.0;      // reported heuristic: sin(theta) (cross) or d_normal mm (distance)
    double objective = 0.0;  // wrong-way-aware value the strategies minimise (same units)
    bool wrongWay = false;
    // A residual vector with |residual| ~ value near the solution, for Gauss-Newton:
    // cross: u - w (unit-free), distance: (I - u u^T)(target - tip) (mm).
    Vector3d residual = Vector3d::Zero();
    // Standard errors from the reading's noise (first-order propagation): of the objective,
    // of each residual component, and the objective's error as an equivalent angle (deg).
    double objectiveSigma = 0.0;
    double residualSigma = 0.0;
    double angleSigmaDeg = 0.0;
    // The misalignment the reading shows (deg): cross: angle(u, entry -> target); distance:
    // angle(u, tip -> target).
    double angleDeg = 0.0;
    NeedleMeasurement needle;
    // The reading's sensor orientation (sensor to tracker) with its RMS standard error (deg),
    // and the needle direction the heuristic's zero asks for (cross: the path w; distance: tip
    // -> target): what a strategy that identifies the rotation joints from the motions it saw
    // needs (control/search/JacobianStrategy.h). haveOrientation is false for an evaluation
    // not made from a reading.
    bool haveOrientation = false;
    Matrix3d orientation = Matrix3d::Identity();
    double orientationSigmaDeg = 0.0;
    Vector3d aim = Vector3d::Zero();
};

// Evaluates `kind` at a reading (mean sensorToTracker pose) whose mean has the given standard
// errors (3-D position standard error in mm, RMS rotation standard error in deg).
Evaluation evaluateHeuristic(HeuristicKind kind, const Pose& sensorToTracker, const Plan& plan,
                             const ControllerKnowledge& k, double positionStdErrMm,
                             double rotationStdErrDeg);

}  // namespace vrcm
