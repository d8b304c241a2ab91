#pragma once
// The station's calibrations (devices/session/CalibrationProcedures.h) run in a SimulatedWorld,
// with its simulated person and its tracker's model, as `vrcm calibrate` and vrcm-sim-server's
// SIM_CALIBRATE do: the tool is taken off the holder and pivoted in a divot by hand, then spun
// about its shaft (seen through the noisy tracker), put back, and the stage-axis procedure
// moves the robot.
#include "devices/session/CalibrationProcedures.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm {

// Transitional (issue 9): the planner's name for CalibrationOptions, until it uses the
// station's calibrations.
using SimulatedCalibrationOptions = CalibrationOptions;

// Each step separately (the world's tracker must be Connected or Enabled; the stage step
// needs the robot Enabled). Pivot and spin leave the tool back on the robot.
PivotProcedureResult simulatePivotCalibration(SimulatedWorld& world, const CalibrationOptions& o = {});
SpinProcedureResult simulateSpinCalibration(SimulatedWorld& world, const Vector3d& tipInSensorMm,
                                            const CalibrationOptions& o = {});
StageProcedureResult simulateStageCalibration(SimulatedWorld& world, const CalibrationOptions& o = {});

// All three, in that order; stops at the first refusal. simTimeS from the world's clock.
CalibrationRun runSimulatedCalibrations(SimulatedWorld& world, const CalibrationOptions& o = {});

}  // namespace vrcm
