#include "devices/sim/CalibrationSimulated.h"

#include <cmath>

namespace vrcm {

double pivotThresholdMm(const TrackerSpec& t) {
    const double rot = degToRad(t.orientationRmsDeg) * 150.0;
    return 3.0 * std::sqrt(t.positionRmsMm * t.positionRmsMm + rot * rot) + 0.5;
}

namespace {
PivotCalibrationOptions pivotOptions(const SimulatedWorld& w, const SimulatedCalibrationOptions& o) {
    PivotCalibrationOptions p = o.pivot;
    if (o.autoThresholds) p.maxRmsErrorMm = pivotThresholdMm(w.scenario().tracker);
    return p;
}
}  // namespace

PivotProcedureResult simulatePivotCalibration(SimulatedWorld& world, const SimulatedCalibrationOptions& o) {
    world.beginHandHeldPivot(o.pivotMotion);
    PivotProcedureResult r = runPivotCalibration(world.tracker(), o.pivotPoses, pivotOptions(world, o));
    world.endHandHeld();
    return r;
}

SpinProcedureResult simulateSpinCalibration(SimulatedWorld& world, const Vector3d& tipInSensorMm,
                                            const SimulatedCalibrationOptions& o) {
    world.beginHandHeldSpin(o.spinMotion);
    SpinProcedureResult r = runSpinCalibration(world.tracker(), tipInSensorMm, o.spinPoses, o.spin);
    world.endHandHeld();
    return r;
}

StageProcedureResult simulateStageCalibration(SimulatedWorld& world, const SimulatedCalibrationOptions& o) {
    return runStageAxisCalibration(world.tracker(), world.robot(), o.stage);
}

SimulatedCalibrationReport runSimulatedCalibrations(SimulatedWorld& world, const SimulatedCalibrationOptions& o) {
    SimulatedCalibrationReport rep;
    const double t0 = world.clock().nowS();
    auto done = [&](std::string why) {
        rep.reason = std::move(why);
        rep.ok = rep.reason.empty();
        rep.simTimeS = world.clock().nowS() - t0;
        return rep;
    };
    rep.pivot = simulatePivotCalibration(world, o);
    if (!rep.pivot.fit.ok) return done("pivot calibration refused: " + rep.pivot.fit.reason);
    rep.spin = simulateSpinCalibration(world, rep.pivot.fit.tipInSensorMm, o);
    if (!rep.spin.fit.ok) return done("spin calibration refused: " + rep.spin.fit.reason);
    rep.stage = simulateStageCalibration(world, o);
    if (!rep.stage.fit.ok) return done("stage calibration refused: " + rep.stage.fit.reason);
    rep.calibration.tool =
        makeToolCalibration(rep.pivot.fit.tipInSensorMm, rep.spin.fit.axisInSensor, o.nominalNeedleLengthMm);
    rep.calibration.stage = makeStageCalibration(rep.stage.fit);
    return done("");
}

CalibrationSet idealCalibrations(const GroundTruth& truth) {
    CalibrationSet c;
    c.tool = truth.trueTool();
    c.stage.matrix = truth.stageMatrix();
    return c;
}

}  // namespace vrcm
