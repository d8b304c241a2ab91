#include "app/planner/logic/PlannerLogic.h"

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlannerText.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/slicer/SlicerLink.h"

namespace vrcm {

PlannerLogic::PlannerLogic(QObject* parent) : QObject(parent) {
    qRegisterMetaType<vrcm::LogLevel>();
    const LogSink sink = [this](LogLevel level, const std::string& text) { log(level, text); };
    jobs_ = std::make_unique<RunController>();
    results_ = std::make_unique<ResultsLogic>();
    planning_ = std::make_unique<PlanningLogic>();
    devices_ = std::make_unique<DevicesLogic>(*jobs_, sink);
    calibration_ = std::make_unique<CalibrationLogic>(*jobs_, *devices_, sink);
    run_ = std::make_unique<RunLogic>(*jobs_, *devices_, *calibration_, *planning_, *results_, scenario_, sink);
    run_->setStepObserver([this](const StepEvent& e) {
        if (slicer_) slicer_->publishStep(e);
    });
    connect(run_.get(), &RunLogic::started, this, [this] {
        if (slicer_) slicer_->publishStatus("starting", "run " + scenario_.name);
    });
    connect(run_.get(), &RunLogic::emergencyStopped, this, [this] {
        if (slicer_) slicer_->publishStatus("estop", "E-STOP pressed: robot halted", false);
    });
}

Status PlannerLogic::startSlicerLink(const std::string& hostPort) {
    stopSlicerLink();  // one link at a time (a new one may want the same port)
    try {
        auto link = std::make_unique<SlicerLink>(slicerLinkConfig(hostPort));
        link->log = [this](const std::string& line) {
            // From the link's threads: into the log on the GUI thread.
            QMetaObject::invokeMethod(
                this, [this, line] { log(LogLevel::Info, line); }, Qt::QueuedConnection);
        };
        link->start();
        slicer_ = std::move(link);
    } catch (const Failure& f) {
        log(LogLevel::Error, std::string("Slicer link: ") + f.what());
        return Status::failure(f.error());
    }
    log(LogLevel::Info,
        "Slicer link on port " + std::to_string(slicer_->port()) +
            ": in 3D Slicer, OpenIGTLinkIF, add a Client connector to this host and port.");
    publishPlanToSlicer();
    slicer_->publishStatus("idle", "vrcm-planner connected");
    return {};
}

void PlannerLogic::stopSlicerLink() {
    if (!slicer_) return;
    slicer_->stop();
    slicer_.reset();
}

bool PlannerLogic::slicerLinkRunning() const { return slicer_ && slicer_->running(); }
int PlannerLogic::slicerLinkPort() const { return slicerLinkRunning() ? slicer_->port() : 0; }

void PlannerLogic::publishPlanToSlicer() {
    if (slicer_ && haveScenario_)
        slicer_->publishPlan(scenario_.plan.entryMm, scenario_.plan.targetMm);
}

PlannerLogic::~PlannerLogic() {
    // The worker first (it stops the robot and joins): it uses the devices until it ends.
    jobs_.reset();
    stopSlicerLink();
    run_.reset();
    calibration_.reset();
    devices_.reset();
}

Status PlannerLogic::setScenario(const Scenario& s) {
    if (jobs_->busy()) {
        log(LogLevel::Warning, "A run or calibration is under way: the scenario was not changed.");
        return Status::refused("a run or calibration is under way");
    }
    scenario_ = s;
    haveScenario_ = true;
    planning_->setScenario(s);
    calibration_->reset();
    run_->clearProgress();
    devices_->setScenario(s);
    log(LogLevel::Info, "Scenario '" + s.name + "' loaded.");
    publishPlanToSlicer();
    emit scenarioChanged();
    return {};
}

Status PlannerLogic::openScenario(const std::string& nameOrPath) {
    Scenario s;
    try {
        s = loadScenario(nameOrPath);
    } catch (const std::exception& e) {
        log(LogLevel::Error, e.what());
        return Status::badInput(e.what());
    }
    return setScenario(s);
}

Status PlannerLogic::saveScenario(const std::string& path) {
    if (!haveScenario_) return Status::refused("no scenario loaded");
    const Status s = writeFileAtomically(path, scenarioToJson(scenario_));
    log(s ? LogLevel::Info : LogLevel::Error, s ? "Scenario saved to " + path : s.message());
    return s;
}

std::string PlannerLogic::scenarioDescriptionHtml() const {
    const Scenario& s = scenario_;
    const TrackerSpec& t = s.tracker;
    return "<b>" + htmlEscaped(s.name) + "</b> · tracker <i>" + htmlEscaped(t.preset) +
           "</i>: " + significant(t.positionRmsMm, 3) + " mm / " + significant(t.orientationRmsDeg, 3) +
           "° RMS at " + significant(t.rateHz, 4) + " Hz" +
           (t.dropoutProbability > 0 ? ", " + significant(100 * t.dropoutProbability, 3) + "% dropouts" : std::string()) +
           "<br>plan depth " + fixed((s.plan.targetMm - s.plan.entryMm).norm(), 1) + " mm · needle tip " +
           fixed(s.robot.needle.tipMm.norm(), 1) + " mm off the fulcrum";
}

void PlannerLogic::setPlan(const Plan& plan) {
    planning_->setPlan(plan);
    scenario_.plan.entryMm = plan.entryMm;
    scenario_.plan.targetMm = plan.targetMm;
    publishPlanToSlicer();
    emit planChanged();
}

std::optional<NeedleDrawing> PlannerLogic::needle() const {
    const DeviceHub& hub = devices_->hub();
    NeedleDrawing n;
    if (const std::optional<TruthSnapshot> t = hub.truthSnapshot()) {
        n.tipMm = t->tipMm;
        n.baseMm = t->baseMm;
        n.sensorToTracker = t->sensorToTracker;
        n.rcmPointMm = t->rcmToTracker.translation();
        return n;
    }
    const CalibrationStore& cal = calibration_->store();
    if (!hub.tracker() || !cal.toolReady()) return std::nullopt;
    const std::optional<TrackerSample> s = hub.tracker()->lastSample();
    if (!s || s->status != ToolStatus::Ok) return std::nullopt;
    const ToolCalibration tool = cal.tool();
    const double depth = run_->progress().depthCommandedMm();
    const Vector3d along = depth * (s->sensorToTracker.linear() * tool.axisInSensor());
    n.tipMm = tool.tipInTracker(s->sensorToTracker) + along;
    n.baseMm = tool.baseInTracker(s->sensorToTracker) + along;
    n.sensorToTracker = s->sensorToTracker;
    return n;
}

StageAxesDrawing PlannerLogic::stageAxes() const {
    StageAxesDrawing a;
    a.originMm = planning_->stageAxesOriginMm();
    const std::optional<TruthSnapshot> truth = devices_->hub().truthSnapshot();
    if (truth) a.trueMatrix = truth->stageMatrix;
    if (const auto& stage = calibration_->store().stage) a.calibratedMatrix = stage->matrix;
    else if (calibration_->idealSelected() && truth) a.calibratedMatrix = truth->stageMatrix;
    return a;
}

}  // namespace vrcm
