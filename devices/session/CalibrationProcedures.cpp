#include "devices/session/CalibrationProcedures.h"

#include <algorithm>
#include <cmath>

#include "control/core/Text.h"
#include "control/sensing/PoseAverage.h"

namespace vrcm {

PoseCollection collectPoses(Tracker& tracker, int count, const PoseCollectionOptions& opt) {
    PoseCollection c;
    c.poses.reserve(static_cast<std::size_t>(std::max(count, 0)));
    while (static_cast<int>(c.poses.size()) < count) {
        const std::optional<TrackerSample> s = tracker.nextSample(opt.sampleTimeoutS);
        if (!s) {
            c.status = Status::refused("no tracker sample within " + std::to_string(opt.sampleTimeoutS) + " s");
            return c;
        }
        if (s->acquiredAtS < opt.notBeforeS) continue;
        if (s->status != ToolStatus::Ok) {
            if (++c.skipped > opt.maxSkipped) {
                c.status = Status::refused("tool not seen: " + std::to_string(c.skipped) +
                                           " samples not OK (last " + toString(s->status) + ")");
                return c;
            }
            continue;
        }
        if (c.poses.empty()) c.firstAcquiredAtS = s->acquiredAtS;
        c.lastAcquiredAtS = s->acquiredAtS;
        c.poses.push_back(s->sensorToTracker);
    }
    return c;
}

PivotProcedureResult runPivotCalibration(Tracker& tracker, int poses, const PivotCalibrationOptions& fitOptions,
                                         const PoseCollectionOptions& collect) {
    PivotProcedureResult r;
    const PoseCollection c = collectPoses(tracker, poses, collect);
    r.samplesSkipped = c.skipped;
    if (!c.ok()) {
        r.fit.status = Status::failure(c.status.kind(), "pivot: " + c.status.message());
        return r;
    }
    r.fit = calibratePivot(c.poses, fitOptions);
    return r;
}

SpinProcedureResult runSpinCalibration(Tracker& tracker, const Vector3d& tipInSensorMm, int poses,
                                       const SpinCalibrationOptions& fitOptions, const PoseCollectionOptions& collect) {
    SpinProcedureResult r;
    const PoseCollection c = collectPoses(tracker, poses, collect);
    r.samplesSkipped = c.skipped;
    if (!c.ok()) {
        r.fit.status = Status::failure(c.status.kind(), "spin: " + c.status.message());
        return r;
    }
    r.fit = calibrateSpin(c.poses, tipInSensorMm, fitOptions);
    return r;
}

namespace {

// The mean position of OK readings acquired after `notBeforeS`, or why there is none.
Result<Vector3d> measureStation(Tracker& tracker, const StageProcedureOptions& opt, double notBeforeS,
                                int& skipped) {
    PoseCollectionOptions co = opt.collect;
    co.notBeforeS = notBeforeS;
    const PoseCollection c = collectPoses(tracker, opt.samplesPerStation, co);
    skipped += c.skipped;
    if (!c.ok()) return c.status;
    Vector3d mean = Vector3d::Zero();
    for (const Pose& p : c.poses) mean += p.translation();
    mean /= static_cast<double>(c.poses.size());
    return mean;
}

}  // namespace

StageProcedureResult runStageAxisCalibration(Tracker& tracker, Robot& robot, const StageProcedureOptions& opt) {
    StageProcedureResult r;
    Vector3d offset = Vector3d::Zero();  // commanded position relative to the start
    double notBefore = -1e300;
    auto returnToStart = [&] {
        if (offset.isZero(0.0)) {
            r.returnedToStart = true;
            return;
        }
        ++r.motions;
        const MotionResult m = robot.moveStage(-offset);
        if (m.ok()) {
            offset.setZero();
            r.returnedToStart = true;
            notBefore = m.completedAtS + opt.settleS;
        }
    };
    // Ends the pattern with what stopped it: Refused (the robot's state, a refused motion) or
    // the tracker's or robot's failure (a fault, a lost link).
    auto finish = [&](ErrorKind kind, const std::string& why) {
        returnToStart();
        r.fit = StageAxisCalibrationResult{};
        r.fit.stations = static_cast<int>(r.stations.size());
        r.fit.moves = static_cast<int>(r.moves.size());
        r.fit.status = Status::failure(
            kind,
            why + (r.returnedToStart ? "" : "; the stage could not be returned to its start"));
        return r;
    };
    if (robot.state() != DeviceState::Enabled)
        return finish(ErrorKind::Refused,
                      std::string("stage: robot is not enabled (") + toString(robot.state()) + ")");

    Result<Vector3d> p = measureStation(tracker, opt, notBefore, r.samplesSkipped);
    if (!p) return finish(p.error().kind, "stage: " + p.message());
    r.stations.push_back({Vector3d::Zero(), *p, opt.samplesPerStation});
    Vector3d last = *p;
    // One move from the last measurement, measured after it: a station and a move.
    auto moveAndMeasure = [&](const Vector3d& dq,
                              const Vector3d& station) -> std::optional<MotionResult> {
        ++r.motions;
        const MotionResult m = robot.moveStage(dq);
        if (!m.ok()) return m;
        offset = station;
        notBefore = m.completedAtS + opt.settleS;
        p = measureStation(tracker, opt, notBefore, r.samplesSkipped);
        if (!p) return std::nullopt;
        r.stations.push_back({station, *p, opt.samplesPerStation});
        r.moves.push_back({dq, *p - last});
        last = *p;
        return m;
    };

    // A move the robot did not complete ends the calibration, saying why.
    auto motionFailed = [&](const MotionResult& m) {
        return finish(
            m.outcome == MotionOutcome::RefusedFault ? ErrorKind::Fault : ErrorKind::Refused,
            std::string("stage: motion ") + toString(m.outcome) + ": " + m.reason);
    };

    const int rounds = std::max(opt.rounds, 1);
    for (int round = 0; round < rounds; ++round)
        for (int axis = 0; axis < 3; ++axis) {
            for (int sign : {+1, -1}) {
                for (double amp = opt.stepMm; amp >= opt.minStepMm; amp *= 0.5) {
                    Vector3d station = Vector3d::Zero();
                    station[axis] = sign * amp;
                    // Out along one axis and straight back: single-axis moves, each measured.
                    std::optional<MotionResult> m = moveAndMeasure(station, station);
                    if (!m) return finish(p.error().kind, "stage: " + p.message());
                    if (m->outcome == MotionOutcome::RefusedLimit) continue;
                    if (!m->ok()) return motionFailed(*m);
                    m = moveAndMeasure(-station, Vector3d::Zero());
                    if (!m) return finish(p.error().kind, "stage: " + p.message());
                    if (!m->ok()) return motionFailed(*m);
                    break;
                }
            }
        }
    returnToStart();
    if (!r.returnedToStart)
        return finish(ErrorKind::Refused, "stage: the return to the start was refused");
    r.fit = calibrateStageAxesFromMoves(r.moves, opt.fit);
    r.fit.stations = static_cast<int>(r.stations.size());
    return r;
}

StageCalibration makeStageCalibration(const StageAxisCalibrationResult& fit) {
    StageCalibration s;
    s.matrix = fit.matrix;
    return s;
}

// ---- the station's calibrations ----------------------------------------------------------

namespace {

// Judges a residual against the jitter's: a warning when it is far above it (and above a floor
// that numerical noise of a noise-free tracker never reaches).
ResidualCheck judge(double residual, double jitterResidual, double warnRatio, double floor, const char* what,
                    const char* unit, const char* cause) {
    ResidualCheck c;
    c.residual = residual;
    c.jitterResidual = jitterResidual;
    c.warningRatio = warnRatio;
    if (residual > floor && residual > warnRatio * jitterResidual) {
        const std::string times = jitterResidual > 0.0 ? fixed(residual / jitterResidual, 1) + " times" : "far above";
        c.warning = std::string(what) + " residual " + fixed(residual, 3) + " " + unit + " is " + times +
                    " what the tracker's jitter leaves (" + fixed(jitterResidual, 3) + " " + unit + "): " + cause;
    }
    return c;
}

constexpr const char* kFieldCause =
    "its error depends on where the sensor is (field distortion), which averaging does not remove";

double lag1(const TrackerSpec& m) {
    return m.jitterCorrelationS > 0 ? ar1Correlation(1.0 / m.rateHz, m.jitterCorrelationS) : 0.0;
}

}  // namespace

double residualWarningRatio(int independentComponents) {
    if (independentComponents <= 0) return kDistortionWarningRatio;
    return std::max(kDistortionWarningRatio, 1.0 + 4.0 / std::sqrt(2.0 * independentComponents));
}

ResidualCheck pivotResidualCheck(const PivotCalibrationResult& f, const TrackerSpec& m) {
    const double sp = m.positionRmsMm, sr = degToRad(m.orientationRmsDeg);
    const double n3 = 3.0 * f.posesUsed;
    const double dof = n3 > 6.0 ? (n3 - 6.0) / n3 : 1.0;
    const double expected = std::sqrt((sp * sp + (2.0 / 3.0) * sr * sr * f.tipInSensorMm.squaredNorm()) * dof);
    // Consecutive poses share AR(1) jitter: their 3n components are worth 3 n_eff.
    const double neff = ar1EffectiveSamples(f.posesUsed, lag1(m));
    const double ratio = residualWarningRatio(static_cast<int>(3.0 * neff));
    return judge(f.rmsErrorMm, expected, ratio, 0.02, "pivot", "mm", kFieldCause);
}

ResidualCheck spinResidualCheck(const SpinCalibrationResult& f, const TrackerSpec& m) {
    const double pairs = 0.5 * f.posesUsed;
    const double dof = pairs > 1.0 ? (2.0 * pairs - 2.0) / (2.0 * pairs) : 1.0;
    const double expected = std::sqrt(4.0 / 3.0 * dof) * m.orientationRmsDeg;
    // Each pair's residual has 2 components; consecutive pairs share AR(1) jitter.
    const double neff = ar1EffectiveSamples(static_cast<int>(pairs), lag1(m));
    const double ratio = residualWarningRatio(static_cast<int>(2.0 * neff));
    return judge(f.residualRmsDeg, expected, ratio, 0.005, "spin", "deg", kFieldCause);
}

ResidualCheck stageResidualCheck(const StageAxisCalibrationResult& f, int samplesPerStation, const TrackerSpec& m) {
    // Station means of n_eff effective samples: per-axis variance sigma_p^2 / (3 n_eff).
    const double neff = ar1EffectiveSamples(std::max(samplesPerStation, 1), lag1(m));
    const double v = m.positionRmsMm * m.positionRmsMm / 3.0 / neff;
    if (f.moves == 0 || f.acrossNoiseGain <= 0.0) {
        // A station fit (no per-move figures): reported, never judged; its open-loop execution
        // errors raise the residual as a field does.
        ResidualCheck c;
        c.residual = f.residualRmsMm;
        const double j3 = 3.0 * f.stations;
        c.jitterResidual = m.positionRmsMm * std::sqrt((j3 > 12.0 ? (j3 - 12.0) / j3 : 1.0) / neff);
        return c;
    }
    // Only the residual across the moves is judged: an execution error moves the stage along
    // the axes it commanded, so it cannot explain that part; the jitter and a position-dependent
    // field (straight moves read as bent ones) can.
    return judge(
        f.acrossResidualRmsMm, std::sqrt(v * f.acrossNoiseGain),
        residualWarningRatio(f.acrossComponents), 0.02, "stage (across the moves)", "mm",
        "the measured moves bend in a way neither the jitter nor execution errors (which act along "
        "the moves) explain: its error depends on where the sensor is (field distortion)");
}

std::vector<std::string> CalibrationRun::warnings() const {
    std::vector<std::string> w;
    for (const ResidualCheck* c : {&pivot.residuals, &spin.residuals, &stage.residuals})
        if (c->warned()) w.push_back(c->warning);
    return w;
}

double totalPositionRmsMm(const TrackerSpec& t) {
    const double f = t.distortion ? t.distortion->positionRmsMm : 0.0;
    return std::sqrt(t.positionRmsMm * t.positionRmsMm + f * f);
}

double totalOrientationRmsDeg(const TrackerSpec& t) {
    const double f = t.distortion ? t.distortion->orientationRmsDeg : 0.0;
    return std::sqrt(t.orientationRmsDeg * t.orientationRmsDeg + f * f);
}

PivotProcedureResult pivotCalibration(Tracker& tracker, HandHeldMotion* hand, const CalibrationOptions& o,
                                      const TrackerSpec* model) {
    PivotCalibrationOptions fit = o.pivot;
    if (o.autoThresholds && model)
        fit.maxRmsErrorMm = pivotRmsThresholdMm(totalPositionRmsMm(*model), totalOrientationRmsDeg(*model));
    if (hand) hand->beginHandHeldPivot(o.pivotMotion);
    PivotProcedureResult r = runPivotCalibration(tracker, o.pivotPoses, fit);
    if (hand) hand->endHandHeld();
    if (model && r.fit.posesUsed > 0) r.residuals = pivotResidualCheck(r.fit, *model);
    return r;
}

SpinProcedureResult spinCalibration(Tracker& tracker, HandHeldMotion* hand, const Vector3d& tipInSensorMm,
                                    const CalibrationOptions& o, const TrackerSpec* model) {
    if (hand) hand->beginHandHeldSpin(o.spinMotion);
    SpinProcedureResult r = runSpinCalibration(tracker, tipInSensorMm, o.spinPoses, o.spin);
    if (hand) hand->endHandHeld();
    if (model && r.fit.ok()) r.residuals = spinResidualCheck(r.fit, *model);
    return r;
}

StageProcedureResult stageCalibration(Tracker& tracker, Robot& robot, const CalibrationOptions& o,
                                      const TrackerSpec* model) {
    StageProcedureResult r = runStageAxisCalibration(tracker, robot, o.stage);
    if (model && r.fit.ok())
        r.residuals = stageResidualCheck(r.fit, o.stage.samplesPerStation, *model);
    return r;
}

CalibrationRun runCalibrations(Tracker& tracker, Robot& robot, HandHeldMotion* hand, const CalibrationOptions& o,
                               const TrackerSpec* model, const Clock* clock) {
    CalibrationRun run;
    const double t0 = clock ? clock->nowS() : 0.0;
    // The first failure, its kind kept (a refused fit, or the device failure that stopped it).
    auto done = [&](const char* what, const Status& failed) {
        if (!failed.ok())
            run.status = Status::failure(
                failed.kind(), std::string(what) + " calibration refused: " + failed.message());
        run.simTimeS = clock ? clock->nowS() - t0 : 0.0;
        return run;
    };
    run.pivot = pivotCalibration(tracker, hand, o, model);
    if (!run.pivot.fit.ok()) return done("pivot", run.pivot.fit.status);
    run.spin = spinCalibration(tracker, hand, run.pivot.fit.tipInSensorMm, o, model);
    if (!run.spin.fit.ok()) return done("spin", run.spin.fit.status);
    run.stage = stageCalibration(tracker, robot, o, model);
    if (!run.stage.fit.ok()) return done("stage", run.stage.fit.status);
    run.calibration.tool =
        makeToolCalibration(run.pivot.fit.tipInSensorMm, run.spin.fit.axisInSensor, o.nominalNeedleLengthMm);
    run.calibration.stage = makeStageCalibration(run.stage.fit);
    return done("", Status::success());
}

CalibrationSet idealCalibrations(const GroundTruth& truth) {
    CalibrationSet c;
    c.tool = truth.trueTool();
    c.stage.matrix = truth.stageMatrix();
    return c;
}

}  // namespace vrcm
