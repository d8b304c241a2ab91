#include "devices/brp/BrpStation.h"

#include "devices/slicer/SlicerLink.h"

namespace vrcm {

BrpStationSetup::BrpStationSetup() {
    params.workflow = WorkflowKind::VirtualRcm;
    params.insert = false;
}

BrpStation::BrpStation(DeviceSet& devices, BrpStationSetup setup)
    : devices_(devices), setup_(std::move(setup)) {}

Pose BrpStation::needleOf(const StepEvent& e) {
    const Vector3d dir = e.measuredDirection.normalized();
    return SlicerLink::needleFrame(e.measuredTipMm + e.depthCommandedMm * dir, dir);
}

Status BrpStation::startUp() {
    {
        std::lock_guard<std::mutex> lk(mu_);
        estop_ = false;
        stop_ = false;
    }
    if (Status s = devices_.connectRobot(); !s) return s;
    if (Status s = devices_.enableRobot(); !s) return s;
    Result<CalibrationReport> cal =
        calibrate(devices_, setup_.calibration, setup_.calibrationOptions);
    if (!cal) return cal.status();
    if (!cal->ok())
        return Status::refused("the " + setup_.calibration.name() +
                               " calibration refused: " + cal->status.message());
    if (Status s = devices_.connectTracker(); !s) return s;
    // The needle as it stands: one OK sample through the tool calibration (none: not known yet).
    std::optional<Pose> needle;
    for (int i = 0; i < 50 && !needle; ++i) {
        const std::optional<TrackerSample> smp = devices_.tracker().nextSample(0.5);
        if (!smp) break;
        if (smp->status != ToolStatus::Ok) continue;
        const ToolCalibration& tool = cal->calibration.tool;
        const Vector3d dir = smp->sensorToTracker.linear() * tool.axisInSensor();
        needle = SlicerLink::needleFrame(tool.tipInTracker(smp->sensorToTracker), dir);
    }
    std::lock_guard<std::mutex> lk(mu_);
    if (estop_)
        return Status::failure(ErrorKind::Fault, "EMERGENCY during START_UP: the robot is halted");
    calibration_ = cal->calibration;
    if (needle) needle_ = needle;
    return {};
}

std::string BrpStation::reachProblem(const Plan& plan) const {
    const RobotSpec* model = devices_.robotModel();
    if (!model || !setup_.reachProblem) return {};
    return setup_.reachProblem(*model, plan);
}

RunResult BrpStation::place(const Plan& plan, const std::function<void(const Pose&)>& onNeedle) {
    RunResult refused;
    refused.scenario = setup_.scenarioName;
    refused.workflow = setup_.params.workflow;
    StationSetup setup;
    {
        std::lock_guard<std::mutex> lk(mu_);
        if (!calibration_) {
            refused.status = RunStatus::BadInput;
            refused.message = "no calibrations: START_UP first";
            return refused;
        }
        setup.calibration = CalibrationSource::givenSet(*calibration_);
    }
    setup.plan = plan;
    setup.params = setup_.params;
    setup.scenarioName = setup_.scenarioName;
    setup.resetSimulator = false;  // the robot goes on from where it stands
    Result<PreparedRun> prepared = prepareRun(devices_, setup);
    if (!prepared) {
        refused.status =
            prepared.error().kind == ErrorKind::BadInput ? RunStatus::BadInput : RunStatus::Fault;
        refused.message = prepared.message();
        return refused;
    }
    PreparedRun* run = nullptr;
    {
        std::lock_guard<std::mutex> lk(mu_);
        if (estop_ || stop_) {  // pressed while the run was prepared: it never starts
            refused.status = estop_ ? RunStatus::Estop : RunStatus::Stopped;
            refused.message = estop_ ? "emergency stop before the motion began"
                                     : "stopped before the motion began";
            return refused;
        }
        run_ = std::make_unique<PreparedRun>(std::move(prepared).value());
        run = run_.get();
    }
    const RunResult result = run->run([&](const StepEvent& e) {
        if (!e.haveMeasurement) return;
        const Pose needle = needleOf(e);
        {
            std::lock_guard<std::mutex> lk(mu_);
            needle_ = needle;
        }
        if (onNeedle) onNeedle(needle);
    });
    std::lock_guard<std::mutex> lk(mu_);
    run_.reset();
    return result;
}

void BrpStation::clearStop() {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = false;
}

void BrpStation::requestStop() {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
    if (run_) run_->requestStop();
}

void BrpStation::emergencyStop() {
    {
        // The run's E-STOP (its flag, then its robot's halt) before anything else halts the
        // robot: the run then ends as an E-STOP, never as the halted robot's refusal of its
        // next motion.
        std::lock_guard<std::mutex> lk(mu_);
        estop_ = true;
        if (run_) run_->emergencyStop();
    }
    devices_.robot().stop();  // with no run under way too
}

std::optional<Pose> BrpStation::needlePose() {
    std::lock_guard<std::mutex> lk(mu_);
    return needle_;
}

}  // namespace vrcm
