#include "app/planner/logic/PlannerLogic.h"

#include <QDateTime>
#include <QTimer>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/ImageLogic.h"
#include "app/planner/logic/PlannerBrp.h"
#include "app/planner/logic/PlannerText.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunChoices.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/SessionReviewLogic.h"
#include "control/core/Text.h"
#include "devices/DeviceFactory.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/PointDigitising.h"
#include "devices/slicer/SlicerLink.h"

namespace vrcm {

PlannerLogic::PlannerLogic(QObject* parent) : QObject(parent) {
    qRegisterMetaType<vrcm::LogLevel>();
    const LogSink sink = [this](LogLevel level, const std::string& text) { log(level, text); };
    jobs_ = std::make_unique<RunController>();
    results_ = std::make_unique<ResultsLogic>();
    review_ = std::make_unique<SessionReviewLogic>();
    planning_ = std::make_unique<PlanningLogic>();
    devices_ = std::make_unique<DevicesLogic>(*jobs_, sink);
    calibration_ = std::make_unique<CalibrationLogic>(*jobs_, *devices_, sink);
    run_ = std::make_unique<RunLogic>(*jobs_, *devices_, *calibration_, *planning_, *results_, scenario_, sink);
    image_ = std::make_unique<ImageLogic>(sink);
    run_->setPlanCheck([this] { return image_->runProblem(); });
    run_->setStepObserver([this](const StepEvent& e) {
        if (slicer_) slicer_->publishStep(e);
        if (brp_) brp_->onStep(e);
    });
    connect(run_.get(), &RunLogic::started, this, [this] {
        if (slicer_) slicer_->publishStatus("starting", "run " + scenario_.name);
    });
    connect(run_.get(), &RunLogic::emergencyStopped, this, [this] {
        if (slicer_) slicer_->publishStatus("estop", "E-STOP pressed: robot halted", false);
        if (brp_) brp_->onStationEmergencyStop();
    });
    // The errors the station shows reach Slicer too (an error status code, the reason).
    connect(run_.get(), &RunLogic::refused, this, [this](const QString& why) {
        if (slicer_) slicer_->publishStatus("refused", "run refused: " + why.toStdString(), false);
    });
    connect(run_.get(), &RunLogic::failed, this, [this](const QString& why) {
        if (slicer_) slicer_->publishStatus("failed", "run failed: " + why.toStdString(), false);
    });
    connect(devices_.get(), &DevicesLogic::connectFailed, this, [this](const QString& why) {
        if (slicer_) slicer_->publishStatus("device-error", why.toStdString(), false);
    });
    // A run or a calibration shows the live station: a session under review closes first.
    connect(jobs_.get(), &RunController::jobChanged, this, [this](RunController::Job job) {
        if (job != RunController::Job::None) closeReview("a run or calibration started");
    });
    idleNeedleTimer_ = new QTimer(this);
    idleNeedleTimer_->setInterval(200);
    connect(idleNeedleTimer_, &QTimer::timeout, this, [this] { publishIdleNeedle(); });
}

Status PlannerLogic::startBrpEndpoint(const std::string& hostPort) {
    stopBrpEndpoint();  // one endpoint at a time (a new one may want the same port)
    try {
        const BrpServerConfig cfg = brpServerConfig(hostPort);
        const double depthMm = haveScenario_ ? planning_->plan().depthMm() : 50.0;
        auto brp = std::make_unique<PlannerBrp>(*this, cfg, depthMm);
        brp->setRobotModel(planning_->robot());
        brp->start();
        brp_ = std::move(brp);
        log(LogLevel::Info,
            "BRP robot endpoint on port " + std::to_string(brp_->port()) +
                ": navigation software (ProstateBRP protocol) drives this station's robot; a "
                "target without an entry gets its entry " +
                fixed(depthMm, 1) + " mm back along its z axis.");
    } catch (const Failure& f) {
        log(LogLevel::Error, std::string("BRP endpoint: ") + f.what());
        return Status::failure(f.error());
    }
    updateIdleNeedleTimer();
    publishIdleNeedle();
    return {};
}

void PlannerLogic::stopBrpEndpoint() {
    brp_.reset();
    updateIdleNeedleTimer();
}

int PlannerLogic::brpPort() const { return brp_ ? brp_->port() : 0; }

void PlannerLogic::updateIdleNeedleTimer() {
    if (slicer_ || brp_)
        idleNeedleTimer_->start();
    else
        idleNeedleTimer_->stop();
}

void PlannerLogic::publishIdleNeedle() {
    if (run_->running()) return;  // the run's steps stream it
    const DeviceHub& hub = devices_->hub();
    if (!hub.truth() && hub.tracker()) {
        const std::optional<TrackerSample> s = hub.tracker()->lastSample();
        if (s && s->status != ToolStatus::Ok) {
            if (slicer_)
                slicer_->publishNeedle(Pose::Identity(), s->status, SlicerLink::wallClockS());
            return;
        }
    }
    const std::optional<NeedleDrawing> n = needle();
    if (!n || (n->tipMm - n->baseMm).norm() < 1e-9) return;
    const Pose pose = SlicerLink::needleFrame(n->tipMm, (n->tipMm - n->baseMm).normalized());
    if (brp_) brp_->setIdleNeedle(pose);
    if (slicer_) slicer_->publishNeedle(pose, ToolStatus::Ok, SlicerLink::wallClockS());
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
        const std::uint64_t generation = ++slicerGeneration_;
        slicerRecord_ = SlicerInboundRecord{};
        link->onInbound = [this, generation](const SlicerInboundEvent& e) {
            QMetaObject::invokeMethod(
                this,
                [this, generation, e] {
                    if (generation == slicerGeneration_) onSlicerInbound(e);
                },
                Qt::QueuedConnection);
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
    updateIdleNeedleTimer();
    publishIdleNeedle();
    return {};
}

void PlannerLogic::stopSlicerLink() {
    if (!slicer_) return;
    slicer_->stop();
    slicer_.reset();
    ++slicerGeneration_;
    updateIdleNeedleTimer();
}

void PlannerLogic::onSlicerInbound(const SlicerInboundEvent& e) {
    using Kind = SlicerInboundEvent::Kind;
    if (e.record.version >= slicerRecord_.version) slicerRecord_ = e.record;
    if (e.kind == Kind::Points || e.kind == Kind::Registration) {
        // Slicer sends a node on every modification (a dragged point many times a second): one
        // report for what came within 100 ms.
        if (slicerReportPending_) return;
        slicerReportPending_ = true;
        QTimer::singleShot(100, this, [this] {
            slicerReportPending_ = false;
            std::string line = "From 3D Slicer (not used until accepted):";
            for (const std::string& l : slicerInboundLines()) line += " " + l + ";";
            line.pop_back();
            log(LogLevel::Info, line);
            emit slicerInboundChanged();
        });
        return;
    }
    if (e.kind != Kind::Command) return;  // refusals and the unused: the link logs them
    RunLogic& run = *run_;
    if (e.command != SlicerCommand::Start) emit slicerHaltRequested();
    switch (e.command) {
        case SlicerCommand::Start:
            if (jobs_->busy()) {
                log(LogLevel::Warning, "3D Slicer asked to start a run: refused, " +
                                           std::string(run.running() ? "a run" : "a calibration") +
                                           " is under way.");
                return;
            }
            log(LogLevel::Info, "3D Slicer asked to start a run: asking the operator.");
            emit slicerStartRequested();
            return;
        case SlicerCommand::Pause:
            if (!run.running() || run.paused()) {
                log(LogLevel::Info, "3D Slicer asked to pause: no run is going.");
                return;
            }
            log(LogLevel::Warning, "3D Slicer asked to pause: run paused.");
            run.pause();
            return;
        case SlicerCommand::Stop:
            if (!jobs_->busy()) {
                log(LogLevel::Info, "3D Slicer asked to stop: nothing is under way.");
                return;
            }
            log(LogLevel::Warning,
                std::string("3D Slicer asked to stop: ") +
                    (run.running() ? "stopping the run." : "stopping the calibration."));
            jobs_->stop();
            return;
    }
}

std::vector<std::string> PlannerLogic::slicerInboundLines() const {
    const auto at = [](double wallS) {
        return QDateTime::fromMSecsSinceEpoch(static_cast<qint64>(wallS * 1000.0))
            .toString("HH:mm:ss")
            .toStdString();
    };
    const auto mm = [](const Vector3d& p) {
        return "(" + fixed(p.x(), 2) + ", " + fixed(p.y(), 2) + ", " + fixed(p.z(), 2) + ") mm";
    };
    const SlicerInboundRecord& r = slicerRecord_;
    const std::string frame = r.registration ? " image RAS" : " tracker";
    std::vector<std::string> out;
    for (const auto& [name, item] :
         {std::pair<const char*, const std::optional<SlicerPointItem>*>{"Entry", &r.entry},
          {"Target", &r.target}}) {
        out.push_back(*item ? std::string(name) + frame + " " + mm((*item)->positionMm) + " from " +
                                  (*item)->source + " at " + at((*item)->receivedS)
                            : std::string(name) + ": not received");
    }
    if (r.registration) {
        out.push_back("ImageToTracker (rigid) translation " +
                      mm(r.registration->imageToTracker.translation()) + " from " +
                      r.registration->source + " at " + at(r.registration->receivedS));
    } else {
        out.push_back("no ImageToTracker: the points are tracker coordinates");
    }
    if (const std::optional<SlicerPlan> p = slicerPlan()) {
        Plan plan;
        plan.entryMm = p->entryMm;
        plan.targetMm = p->targetMm;
        const std::string reach = planning_->reachProblem(plan);
        out.push_back("plan in the tracker frame: entry " + mm(p->entryMm) + ", target " +
                      mm(p->targetMm) + (reach.empty() ? ", within reach" : ": " + reach));
    }
    return out;
}

bool PlannerLogic::slicerLinkRunning() const { return slicer_ && slicer_->running(); }
int PlannerLogic::slicerLinkPort() const { return slicerLinkRunning() ? slicer_->port() : 0; }

void PlannerLogic::publishPlanToSlicer() {
    if (slicer_ && haveScenario_)
        slicer_->publishPlan(scenario_.plan.entryMm, scenario_.plan.targetMm);
}

PlannerLogic::~PlannerLogic() {
    // The BRP endpoint first (its threads wait for the logic, never the other way round), then
    // the worker (it stops the robot and joins): it uses the devices until it ends.
    brp_.reset();
    jobs_.reset();
    stopSlicerLink();
    run_.reset();
    calibration_.reset();
    devices_.reset();
}

void PlannerLogic::closeReview(const std::string& why) {
    if (!review_->active()) return;
    review_->close();
    log(LogLevel::Info, "Session review closed (" + why + "): the live station is shown.");
}

Status PlannerLogic::openSession(const std::string& path) {
    if (jobs_->busy()) {
        log(LogLevel::Warning,
            "A run or calibration is under way: the session " + path + " was not opened.");
        return Status::refused("a run or calibration is under way");
    }
    const Status s = review_->open(path);
    if (!s.ok()) {
        log(LogLevel::Error, "Cannot open the session: " + s.error().message);
        return s;
    }
    log(LogLevel::Info, "Session " + path + " opened: " + review_->descriptionText() + ".");
    return s;
}

StationScene PlannerLogic::scene() const {
    StationScene s;
    s.scenario = scenario_;
    s.plan = planning_->plan();
    s.trackerUrl = devices_->trackerUrl();
    s.robotUrl = devices_->robotUrl();
    s.calibration = calibration_->acceptedFile();
    s.idealCalibration = calibration_->idealSelected();
    const RunChoice& c = run_->choice();
    s.workflow = {c.workflow, c.strategy, c.heuristic, c.parameters, c.insert, c.confirmInsertion};
    s.image = image_->sceneImage();
    return s;
}

Status PlannerLogic::applyScene(const StationScene& scene, const std::string& source) {
    const auto refuse = [&](const std::string& why) {
        log(LogLevel::Warning, "Scene " + source + " not opened: " + why);
        return Status::refused(why);
    };
    if (jobs_->busy()) return refuse("a run or calibration is under way");
    // Everything checked before anything changes.
    if (const Result<DeviceUrl> u = parseDeviceUrl(scene.trackerUrl, DeviceRole::Tracker); !u)
        return refuse("devices.tracker: " + u.message());
    if (const Result<DeviceUrl> u = parseDeviceUrl(scene.robotUrl, DeviceRole::Robot); !u)
        return refuse("devices.robot: " + u.message());
    RunChoice choice;
    choice.workflow = scene.workflow.workflow;
    choice.strategy = scene.workflow.strategy;
    choice.heuristic = scene.workflow.heuristic;
    choice.parameters = scene.workflow.parameters;
    choice.insert = scene.workflow.insert;
    choice.confirmInsertion = scene.workflow.confirmInsertion;
    if (const Result<RunParameters> p = runParametersFor(choice); !p)
        return refuse("workflow: " + p.message());
    PlanningLogic check;
    check.setScenario(scene.scenario);
    if ((scene.plan.targetMm - scene.plan.entryMm).norm() < 1e-6)
        return refuse("plan: the entry and the target are the same point");
    if (const std::string why = check.reachProblem(scene.plan); !why.empty())
        return refuse("plan: " + why);
    std::optional<ImageLogic::PreparedScene> image;
    if (scene.image) {
        auto prepared = image_->prepareScene(*scene.image, scene.scenario);
        if (!prepared) return refuse(prepared.message());
        image = std::move(prepared).value();
    }

    devices_->setUrls(scene.trackerUrl, scene.robotUrl);
    const Status s = setScenario(scene.scenario);
    if (!s.ok()) return s;
    setPlan(scene.plan);
    run_->setChoice(choice);
    if (image) image_->applyScene(std::move(*image), source);
    if (scene.calibration) calibration_->accept(*scene.calibration, source);
    if (scene.idealCalibration) {
        if (const Status i = calibration_->setIdealSelected(true); !i.ok())
            log(LogLevel::Warning, "Scene " + source + ": the ideal calibration was chosen, but " +
                                       i.message() + ": choose it again after connecting.");
    }
    log(LogLevel::Info, "Scene opened from " + source + ".");
    emit sceneApplied();
    return {};
}

Status PlannerLogic::setScenario(const Scenario& s) {
    if (jobs_->busy()) {
        log(LogLevel::Warning, "A run or calibration is under way: the scenario was not changed.");
        return Status::refused("a run or calibration is under way");
    }
    closeReview("another scenario was loaded");
    scenario_ = s;
    haveScenario_ = true;
    planning_->setScenario(s);
    calibration_->reset();
    run_->clearProgress();
    devices_->setScenario(s);
    if (brp_) brp_->setRobotModel(planning_->robot());
    image_->newWorld();
    log(LogLevel::Info, "Scenario '" + s.name + "' loaded.");
    // Said now, not first at Run (issue 16 defect 5): a plan out of reach cannot be run.
    if (const std::string why = planning_->reachProblem(planning_->plan()); !why.empty())
        log(LogLevel::Warning, "The scenario's plan is out of reach: " + why);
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
    const Plan& before = planning_->plan();
    const bool changed = plan.entryMm != before.entryMm || plan.targetMm != before.targetMm;
    planning_->setPlan(plan);
    // The last run's overlay and counts were of the old plan (issue 16 defect 5).
    if (changed) run_->clearProgress();
    if (changed) closeReview("the plan changed");
    if (changed) image_->followStationPlan(plan);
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
        n.truth = true;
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

Status PlannerLogic::touchFiducial(int index) {
    const auto refuse = [this](const std::string& why) {
        log(LogLevel::Warning, "Touch refused: " + why);
        return Status::refused(why);
    };
    if (jobs_->busy()) return refuse("a run or calibration is under way");
    if (index < 0 || index >= int(image_->fiducials().size())) return refuse("no such fiducial");
    if (!devices_->isConnected()) return refuse("connect the devices first (Devices panel)");
    DeviceHub& hub = devices_->hub();
    const GroundTruth* truth = hub.truth();
    std::optional<Vector3d> tip = calibration_->store().tip;
    std::string tipFrom = "the accepted pivot calibration";
    if (calibration_->idealSelected() && truth) {
        tip = truth->trueTool().tipInSensorMm;
        tipFrom = "the ideal calibration";
    }
    if (!tip)
        return refuse(
            "the needle tip is not calibrated: run and accept the pivot calibration (Calibration), "
            "or "
            "choose the ideal calibration in simulation");
    HandHeldMotion* hand = hub.handHeld();
    DigitiseOptions options;
    if (hand) {
        const std::optional<Vector3d> where = image_->simulatedTouchPoint(index);
        if (!where)
            return refuse(
                "the simulated world holds only the sample phantom: its person can touch only the "
                "sample "
                "phantom's fiducials (File > Open sample phantom)");
        options.touch.pointMm = *where;
    }
    MonitoredTracker* tracker = hub.tracker();
    GuardedRobot* robot = hub.robot();
    const TrackerSpec* model = hub.trackerModel();
    const Clock* clock = hub.clock();
    const std::string label = image_->fiducials()[std::size_t(index)].label;
    touching_ = index;
    log(LogLevel::Info, "Touching " + label + ": hold the needle tip on it (" + tipFrom + ").");
    emit touchStarted(index);
    const Vector3d tipInSensor = *tip;
    const bool started = jobs_->startBackground(
        [=]() -> std::function<void()> {
            const DigitiseResult r =
                digitisePoint(*tracker, hand, tipInSensor, options, model, clock);
            return [this, index, label, r] {
                touching_ = -1;
                if (!r.ok()) {
                    log(LogLevel::Warning, "Touch of " + label + " refused: " + r.status.message());
                    emit touchFinished(index, false, QString::fromStdString(r.status.message()));
                    return;
                }
                char b[160];
                std::snprintf(b, sizeof b, "touched (%d samples, spread %.2f mm RMS, SE %.3f mm)",
                              r.point.samplesUsed, r.point.rmsSpreadMm, r.point.standardErrorMm);
                // The fiducial list may have changed meanwhile: the label finds it.
                const auto& list = image_->fiducials();
                for (int i = 0; i < int(list.size()); ++i)
                    if (list[std::size_t(i)].label == label)
                        image_->setTrackerPoint(i, r.point.pointMm, b);
                log(LogLevel::Info, label + " " + b + ".");
                emit touchFinished(index, true, QString::fromStdString(b));
            };
        },
        robot);
    if (!started) {
        touching_ = -1;
        emit touchFinished(index, false, "the worker is busy");
        return refuse("the worker is busy");
    }
    return {};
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
