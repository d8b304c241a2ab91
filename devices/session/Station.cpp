#include "devices/session/Station.h"

#include <cmath>

#include <stdexcept>

#include "devices/files/ScenarioFile.h"

namespace vrcm {

CalibrationSource CalibrationSource::ideal() {
    CalibrationSource s;
    s.kind = Kind::Ideal;
    return s;
}

CalibrationSource CalibrationSource::file(std::string path) {
    CalibrationSource s;
    s.kind = Kind::File;
    s.path = std::move(path);
    return s;
}

CalibrationSource CalibrationSource::givenSet(const CalibrationSet& calibration) {
    CalibrationSource s;
    s.kind = Kind::Given;
    s.given = calibration;
    return s;
}

CalibrationSource CalibrationSource::fromText(const std::string& text) {
    if (text == "simulate") return simulate();
    if (text == "ideal") return ideal();
    return file(text);
}

std::string CalibrationSource::name() const {
    switch (kind) {
        case Kind::Simulate: return "simulate";
        case Kind::Ideal: return "ideal";
        case Kind::File: return path;
        case Kind::Given: return "given";
    }
    return "?";
}

StationSetup StationSetup::forScenario(const Scenario& scenario, const RunParameters& params) {
    StationSetup s;
    s.plan.entryMm = scenario.plan.entryMm;
    s.plan.targetMm = scenario.plan.targetMm;
    s.planFrame = scenario.plan.frame;
    s.params = params;
    s.scenarioName = scenario.name;
    s.faults = scenario.faults;
    return s;
}

std::vector<const FaultInjector*> PreparedRun::faults() const {
    std::vector<const FaultInjector*> v;
    if (faults_)
        for (const auto& f : faults_->injectors) v.push_back(f.get());
    return v;
}

namespace {

// The safety supervisor's model (control/safety/SafetySupervisor.h): the run's plan,
// calibrations and parameters, plus what the devices' models say (the robot's ranges and
// execution errors, the tracker's noise and static field) and how good the stage calibration
// is (its fit residual). What is not known stays unknown, and the supervisor checks less.
SafetyModel safetyModelOf(const StationSetup& setup, const RunParameters& params, const CalibrationReport& cal,
                          DeviceSet& devices) {
    const CalibrationSet& c = cal.calibration;
    SafetyModel m = safetyModelFor(setup.plan, knowledgeFrom(c.tool, c.stage), params);
    const RobotSpec* robot = devices.robotModel();
    if (!robot && setup.requireScenario) robot = &setup.requireScenario->robot;
    if (robot) {
        for (int i = 0; i < 3; ++i) m.stageTravelMm(i) = robot->stage.limitsMm[i].max - robot->stage.limitsMm[i].min;
        m.alphaTravelDeg = robot->rotationStage.alphaLimitsDeg.max - robot->rotationStage.alphaLimitsDeg.min;
        m.betaTravelDeg = robot->rotationStage.betaLimitsDeg.max - robot->rotationStage.betaLimitsDeg.min;
        m.stageExecutionError = robot->stage.executionError;
        m.rotationExecutionError = robot->rotationStage.executionError;
    }
    const TrackerSpec* tracker = devices.trackerModel();
    if (!tracker && setup.requireScenario) tracker = &setup.requireScenario->tracker;
    if (tracker) {
        m.trackerPositionRmsMm = tracker->positionRmsMm;
        m.trackerOrientationRmsDeg = tracker->orientationRmsDeg;
        if (tracker->jitterCorrelationS > 0.0 && tracker->rateHz > 0.0)
            m.trackerSampleCorrelation = std::exp(-1.0 / (tracker->rateHz * tracker->jitterCorrelationS));
        // A smooth field errs by a few times its RMS at most (three: the tail of its Gaussian);
        // a local metal source has no such bound near its core.
        m.trackerStaticErrorMm = tracker->metal ? -1.0 : tracker->distortion ? 3.0 * tracker->distortion->positionRmsMm : 0.0;
        m.trackerStaticErrorDeg = tracker->metal ? -1.0
                                  : tracker->distortion
                                      ? 3.0 * tracker->distortion->orientationRmsDeg
                                      : 0.0;
    }
    if (cal.source.kind == CalibrationSource::Kind::Ideal) {
        m.stageResidualMm = 0.0;
    } else if (cal.procedures) {
        // The model takes a position's residual (a displacement errs by sqrt(2) of it); the
        // per-move fit's residual is already a displacement's, the difference of two measurements.
        const StageAxisCalibrationResult& fit = cal.procedures->stage.fit;
        m.stageResidualMm = fit.moves > 0 ? fit.residualRmsMm / std::sqrt(2.0) : fit.residualRmsMm;
        m.stageSpanMm = setup.calibrationOptions.stage.stepMm;
    }
    return m;
}

// The excursion margin's terms (RunParameters::toolTipUncertaintyMm, trackerStaticErrorMm,
// trackerStaticLengthMm, moveErrorBound), where the run leaves them to the station
// (negative): the pivot fit's standard error of the tip (0 for the true tool; 0, unknown, for
// a calibration file), and the tracker model's static field as the tip reads it, its position
// error b at the sensor and its orientation error r over the sensor-to-tip lever p (the part
// perpendicular to the lever, 2/3 of it in the mean),
//     sigma_static = sqrt(b^2 + (2/3) (r |p|)^2),  b, r the field's 3-D RMS (mm, rad),
// with the field's correlation length as the distance over which it changes. A local metal
// source has no such bound near its core and is not included. The translation's error bound:
// the stage calibration's (StageAxisCalibrationResult::moveErrorBound), else the default for
// an unknown stage.
void resolveExcursionMargin(RunParameters& params, const CalibrationReport& cal,
                            const std::optional<CalibrationPrecision>& precision,
                            const TrackerSpec* model) {
    if (params.toolTipUncertaintyMm < 0.0) {
        params.toolTipUncertaintyMm = 0.0;
        if (cal.source.kind != CalibrationSource::Kind::Ideal && precision)
            params.toolTipUncertaintyMm = precision->tipStandardErrorMm;
    }
    const bool field = model && model->distortion;
    if (params.trackerStaticErrorMm < 0.0) {
        params.trackerStaticErrorMm = 0.0;
        if (field) {
            const double b = model->distortion->positionRmsMm;
            const double r = degToRad(model->distortion->orientationRmsDeg) *
                             cal.calibration.tool.tipInSensorMm.norm();
            params.trackerStaticErrorMm = std::sqrt(b * b + 2.0 / 3.0 * r * r);
        }
    }
    if (params.trackerStaticLengthMm < 0.0)
        params.trackerStaticLengthMm = field ? model->distortion->correlationLengthMm : 0.0;
    if (params.moveErrorBound < 0.0) {
        const double b = precision ? precision->stageMoveErrorBound : -1.0;
        params.moveErrorBound = b >= 0.0 && std::isfinite(b)
                                    ? std::min(1.0, b)
                                    : SensingParameters::kUnknownMoveErrorFraction;
    }
}

}  // namespace

CalibrationPrecision precisionOf(const CalibrationRun& run) {
    CalibrationPrecision p;
    p.tipStandardErrorMm = run.pivot.fit.tipStandardErrorMm;
    p.spinErrorDeg = run.spin.fit.errorDeg;
    if (run.stage.fit.ok() && run.stage.fit.moves > 0) {
        p.stageMoveErrorFraction = run.stage.fit.moveErrorFraction;
        p.stageMoveErrorBound = run.stage.fit.moveErrorBound;
    }
    return p;
}

std::optional<CalibrationPrecision> precisionOf(const CalibrationReport& report) {
    if (report.precision) return report.precision;
    if (report.procedures) return precisionOf(*report.procedures);
    return std::nullopt;
}

RunParameters resolveRunParameters(const RunParameters& requested,
                                   const CalibrationReport& calibration,
                                   const TrackerSpec* trackerModel) {
    RunParameters p = requested;
    // The jitter's correlation time: the simulator's jitter_correlation_s; none known elsewhere.
    if (p.sensing.jitterCorrelationS < 0)
        p.sensing.jitterCorrelationS = trackerModel ? trackerModel->jitterCorrelationS : 0.0;
    const std::optional<CalibrationPrecision> precision = precisionOf(calibration);
    resolveExcursionMargin(p, calibration, precision, trackerModel);
    // The calibration floor (SensingParameters::floorMm / floorDeg): the pivot's tip and the
    // spin's axis standard errors the run's calibrations report (the simulated procedures; a
    // file's spin_error_deg; ideal: 0), combined in quadrature with the tracker model's static
    // field (its RMS), which no averaging removes either. Unknown parts count 0; a floor of 0
    // leaves the absolute targets.
    double mm = 0.0, deg = 0.0;
    if (precision) {
        mm = precision->tipStandardErrorMm;
        deg = precision->spinErrorDeg;
    } else if (calibration.file && calibration.file->provenance.spinErrorDeg) {
        deg = *calibration.file->provenance.spinErrorDeg;
    }
    if (trackerModel && trackerModel->distortion) {
        mm = std::hypot(mm, trackerModel->distortion->positionRmsMm);
        deg = std::hypot(deg, trackerModel->distortion->orientationRmsDeg);
    }
    if (p.sensing.floorMm < 0) p.sensing.floorMm = std::isfinite(mm) ? mm : 0.0;
    if (p.sensing.floorDeg < 0) p.sensing.floorDeg = std::isfinite(deg) ? deg : 0.0;
    // A translation's relative error (SensingParameters::moveErrorFraction): what the stage
    // calibration's moves estimate of it (StageAxisCalibrationResult::moveErrorFraction: the
    // execution error's estimate and the fitted matrix's own error). Without a stage
    // calibration (ideal, a file) or where its pattern cannot measure it, nothing tells:
    // SensingParameters::kUnknownMoveErrorFraction.
    if (p.sensing.moveErrorFraction < 0) {
        const double f = precision ? precision->stageMoveErrorFraction : -1.0;
        // At most 1: a stage whose moves miss by more than their length carries nothing.
        p.sensing.moveErrorFraction = f >= 0.0 && std::isfinite(f)
                                          ? std::min(1.0, f)
                                          : SensingParameters::kUnknownMoveErrorFraction;
    }
    return p;
}

namespace {

// "WHAT, which these devices (DESCRIPTION) WHY"
Error lacking(const DeviceSet& devices, const std::string& what, const std::string& why) {
    return Error{ErrorKind::BadInput, what + ", which these devices (" + devices.description() + ") " + why};
}

// The result of a run that never started because a calibration refused its data: the
// metrics of the untouched needle when the devices know the truth.
// The plan's points in the undistorted world, for the metrics (the plan itself in the World
// frame); nullopt when the plan is in the tracker's frame and the truth cannot map it.
std::optional<Plan> truthPlanOf(const StationSetup& setup, const GroundTruth* truth) {
    if (setup.planFrame == PlanFrame::World || !truth) return setup.plan;
    const std::optional<Vector3d> entry = truth->worldPointReadAs(setup.plan.entryMm);
    const std::optional<Vector3d> target = truth->worldPointReadAs(setup.plan.targetMm);
    if (!entry || !target) return std::nullopt;
    Plan p;
    p.entryMm = *entry;
    p.targetMm = *target;
    return p;
}

RunResult calibrationRefusedResult(const StationSetup& setup, const Plan& plan, const std::string& reason,
                                   const GroundTruth* truth) {
    RunResult r;
    r.scenario = setup.scenarioName;
    r.workflow = setup.params.workflow;
    r.strategy = setup.params.strategy;
    r.heuristic = setup.params.heuristic;
    r.status = RunStatus::CalibrationFailed;
    r.message = reason;
    if (truth) {
        const Vector3d axis = truth->axisInTracker();
        const Vector3d tip = truth->tipInTracker();
        r.haveTruth = true;
        r.initialAngleErrorDeg = angleErrorDeg(axis, plan);
        r.initialTargetDisplacementMm = predictedTargetDisplacementMm(axis, plan);
        r.finalAngleErrorDeg = r.initialAngleErrorDeg;
        r.finalEntryErrorMm = (tip - plan.entryMm).norm();
        r.finalTargetDisplacementMm = (tip - plan.targetMm).norm();
    }
    return r;
}

}  // namespace

Result<CalibrationReport> calibrate(DeviceSet& devices, const CalibrationSource& source,
                                    const CalibrationOptions& options, Tracker* tracker, Robot* robot) {
    CalibrationReport rep;
    rep.source = source;
    switch (source.kind) {
        case CalibrationSource::Kind::Given:
            rep.calibration = source.given;
            return rep;
        case CalibrationSource::Kind::File: {
            Result<CalibrationFile> f = loadCalibrationFile(source.path);
            if (!f) return f.error();
            Result<CalibrationSet> set = f->calibrationSet(options.nominalNeedleLengthMm);
            if (!set) return Error{set.error().kind, source.path + ": " + set.message()};
            rep.calibration = *set;
            rep.file = *f;
            return rep;
        }
        case CalibrationSource::Kind::Ideal: {
            if (Status s = devices.connectRobot(); !s) return s;
            const GroundTruth* truth = devices.truth();
            if (!truth) return lacking(devices, "the ideal calibration is the simulator's ground truth", "do not offer");
            rep.calibration = idealCalibrations(*truth);
            return rep;
        }
        case CalibrationSource::Kind::Simulate: break;
    }
    if (Status s = devices.enableRobot(); !s) return s;
    SimulatorControl* sim = devices.simulator();
    if (sim && sim->calibratesInWorld()) {
        Result<WorldCalibration> w = sim->calibrateInWorld();
        if (!w) {
            if (w.error().kind != ErrorKind::Refused) return w.error();
            rep.status = w.status();
            return rep;
        }
        rep.calibration.tool = w->tool;
        rep.calibration.stage = w->stage;
        rep.simTimeS = w->simTimeS;
        rep.precision = w->precision;
        return rep;
    }
    HandHeldMotion* hand = devices.handHeld();
    if (!hand) return lacking(devices, "simulated calibrations need a simulator", "are not: give a calibration file");
    if (Status s = devices.connectTracker(); !s) return s;
    CalibrationRun run = runCalibrations(tracker ? *tracker : devices.tracker(), robot ? *robot : devices.robot(),
                                         hand, options, devices.trackerModel(), devices.clock());
    rep.status = run.status;
    rep.calibration = run.calibration;
    rep.simTimeS = run.simTimeS;
    rep.procedures = std::move(run);
    return rep;
}

Result<PreparedRun> prepareRun(DeviceSet& devices, const StationSetup& setup) {
    if (const Status s = validate(setup.params); !s) return s.error();
    PreparedRun run;
    Tracker* trackerP = setup.tracker ? setup.tracker : &devices.tracker();
    Robot* robotP = setup.robot ? setup.robot : &devices.robot();
    if (!setup.faults.empty()) {
        run.faults_ = std::make_unique<PreparedRun::Faults>();
        for (const FaultSpec& f : setup.faults) {
            FaultInjector& in =
                *run.faults_->injectors.emplace_back(std::make_unique<FaultInjector>(f));
            trackerP =
                run.faults_->trackers.emplace_back(std::make_unique<FaultyTracker>(*trackerP, in))
                    .get();
            robotP =
                run.faults_->robots.emplace_back(std::make_unique<FaultyRobot>(*robotP, in)).get();
        }
    }
    Tracker& tracker = *trackerP;
    Robot& robot = *robotP;
    if (Status s = devices.connectRobot(); !s) return s;
    if (setup.requireTruth && !devices.truth()) {
        return lacking(devices, "the run's metrics come from a simulator's ground truth", "do not offer");
    }
    if (SimulatorControl* sim = devices.simulator()) {
        if (setup.requireScenario) {
            const SimulatorInfo info = sim->info();
            const std::string want = scenarioHash(scenarioToJson(*setup.requireScenario));
            if (info.scenarioHash != want) {
                return Error{ErrorKind::BadInput, "robot " + devices.robotUrl() + ": the simulator serves scenario '" +
                                                      info.scenario + "' (hash " + info.scenarioHash +
                                                      "), not the scenario given (hash " + want + ")"};
            }
        }
        if (setup.resetSimulator) {
            if (Status s = sim->reset(setup.seed); !s) return s;
        }
    }
    if (!setup.observers.empty()) {
        SessionDevices d;
        d.trackerUrl = devices.trackerUrl();
        d.robotUrl = devices.robotUrl();
        d.description = devices.description();
        d.truth = devices.truth() != nullptr;
        d.clock = devices.clock() != nullptr;
        if (SimulatorControl* sim = devices.simulator()) d.simulator = sim->info();
        for (SessionObserver* ob : setup.observers) {
            ob->onDevices(d);
            ob->onPlan(setup.plan);
        }
    }
    if (Status s = devices.enableRobot(); !s) return s;
    Result<CalibrationReport> cal = calibrate(devices, setup.calibration, setup.calibrationOptions, &tracker, &robot);
    if (!cal) return cal.error();
    const RunParameters params =
        cal->ok() ? resolveRunParameters(setup.params, *cal, devices.trackerModel()) : setup.params;
    for (SessionObserver* ob : setup.observers) {
        ob->onCalibration(*cal);
        ob->onParameters(params, setup.params);
    }
    if (Status s = devices.connectTracker(); !s) return s;
    const std::optional<Plan> truthPlan = truthPlanOf(setup, devices.truth());
    if (!truthPlan) {
        return lacking(devices, "a plan in the tracker's frame (plan.frame \"tracker\") is measured against the "
                                "world points the distorted tracker reads as it",
                       "cannot compute: give the plan in the world frame");
    }
    run.observers_ = setup.observers;
    run.calibration_ = std::move(cal).value();
    if (!run.calibration_.ok()) {
        run.refused_ =
            calibrationRefusedResult(setup, *truthPlan, run.calibration_.status.message(), devices.truth());
        return run;
    }
    const CalibrationSet& c = run.calibration_.calibration;
    const SafetyModel safety = safetyModelOf(setup, params, run.calibration_, devices);
    try {
        run.session_ = std::make_unique<RunSession>(tracker, robot, setup.plan, c.tool, c.stage, params,
                                                    devices.truth(), devices.clock(), setup.scenarioName,
                                                    *truthPlan, safety);
    } catch (const Failure& f) {
        return f.error();
    }
    for (SessionObserver* ob : setup.observers) run.session_->addObserver(ob);
    if (run.faults_) {
        RunSession* session = run.session_.get();
        for (auto& f : run.faults_->injectors) {
            f->onEstop = [session] { session->emergencyStop(); };
            f->arm();  // after the calibrations: the run's own motions
        }
    }
    return run;
}

RunResult PreparedRun::run(const std::function<void(const StepEvent&)>& onEvent) {
    if (session_) return session_->run(onEvent);
    for (SessionObserver* ob : observers_) ob->onResult(refused_);
    observers_.clear();  // told once
    return refused_;
}

void PreparedRun::requestStop() {
    if (session_) session_->requestStop();
}

void PreparedRun::emergencyStop() {
    if (session_) session_->emergencyStop();
}

Result<StationRun> runStation(DeviceSet& devices, const StationSetup& setup,
                              const std::function<void(const StepEvent&)>& onEvent) {
    Result<PreparedRun> prepared = prepareRun(devices, setup);
    if (!prepared) return prepared.error();
    PreparedRun run = std::move(prepared).value();
    StationRun out;
    out.result = run.run(onEvent);
    out.calibration = run.calibration();
    for (const FaultInjector* f : run.faults()) {
        out.faults.push_back(
            {f->spec(), f->begun(), f->begun() ? f->motionsSent() - f->motionsSentAtOnset() : 0});
    }
    return out;
}

}  // namespace vrcm
