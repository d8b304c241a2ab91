#pragma once
// The three calibrations run in the simulated world, as `vrcm run --calibration simulate` and
// `vrcm calibrate` do: the tool is taken off the holder and pivoted in a divot by hand, then
// spun about its shaft (SimulatedWorld's hand-held motions, seen through the noisy tracker),
// put back, and the stage-axis procedure moves the robot. The results become the
// ToolCalibration and StageCalibration the controller uses. idealCalibrations() gives the
// same two from the ground truth (`--calibration ideal`).
#include <string>

#include "control/calibration/Calibration.h"
#include "devices/session/CalibrationProcedures.h"
#include "devices/GroundTruth.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm {

struct SimulatedCalibrationOptions {
    int pivotPoses = 200;
    int spinPoses = 100;
    HandHeldPivotMotion pivotMotion;
    HandHeldSpinMotion spinMotion;
    PivotCalibrationOptions pivot;   // maxRmsErrorMm is replaced when autoThresholds is set
    SpinCalibrationOptions spin;
    StageProcedureOptions stage;
    // Derive the pivot acceptance threshold from the tracker's nominal accuracy (what a user
    // reads on the data sheet): 3 * sqrt(rms_pos^2 + (rms_rot_rad * 150 mm)^2) + 0.5 mm.
    bool autoThresholds = true;
    double nominalNeedleLengthMm = kNominalNeedleLengthMm;
};

struct CalibrationSet {
    ToolCalibration tool;
    StageCalibration stage;
};

struct SimulatedCalibrationReport {
    bool ok = false;
    std::string reason;            // first refusal, empty when ok
    PivotProcedureResult pivot;
    SpinProcedureResult spin;
    StageProcedureResult stage;
    CalibrationSet calibration;    // meaningful when ok
    double simTimeS = 0.0;         // simulated time the three calibrations took
};

// Pivot acceptance threshold for a tracker spec (see autoThresholds).
double pivotThresholdMm(const TrackerSpec& tracker);

// Each step separately (the world's tracker must be Connected or Enabled; the stage step
// needs the robot Enabled). Pivot and spin leave the tool back on the robot.
PivotProcedureResult simulatePivotCalibration(SimulatedWorld& world, const SimulatedCalibrationOptions& o = {});
SpinProcedureResult simulateSpinCalibration(SimulatedWorld& world, const Vector3d& tipInSensorMm,
                                            const SimulatedCalibrationOptions& o = {});
StageProcedureResult simulateStageCalibration(SimulatedWorld& world, const SimulatedCalibrationOptions& o = {});

// All three, in that order; stops at the first refusal.
SimulatedCalibrationReport runSimulatedCalibrations(SimulatedWorld& world,
                                                    const SimulatedCalibrationOptions& o = {});

// The true tool transform and stage matrix.
CalibrationSet idealCalibrations(const GroundTruth& truth);

}  // namespace vrcm
