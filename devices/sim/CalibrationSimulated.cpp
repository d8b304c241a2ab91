#include "devices/sim/CalibrationSimulated.h"

namespace vrcm {

PivotProcedureResult simulatePivotCalibration(SimulatedWorld& world, const CalibrationOptions& o) {
    return pivotCalibration(world.tracker(), &world, o, &world.scenario().tracker);
}

SpinProcedureResult simulateSpinCalibration(SimulatedWorld& world, const Vector3d& tipInSensorMm,
                                            const CalibrationOptions& o) {
    return spinCalibration(world.tracker(), &world, tipInSensorMm, o, &world.scenario().tracker);
}

StageProcedureResult simulateStageCalibration(SimulatedWorld& world, const CalibrationOptions& o) {
    return stageCalibration(world.tracker(), world.robot(), o, &world.scenario().tracker);
}

CalibrationRun runSimulatedCalibrations(SimulatedWorld& world, const CalibrationOptions& o) {
    return runCalibrations(world.tracker(), world.robot(), &world, o, &world.scenario().tracker, &world.clock());
}

}  // namespace vrcm
