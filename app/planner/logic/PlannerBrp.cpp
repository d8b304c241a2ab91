#include "app/planner/logic/PlannerBrp.h"

#include <QMetaObject>
#include <chrono>
#include <future>
#include <thread>

#include "app/planner/PlanGeometry.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "control/core/Text.h"
#include "devices/brp/BrpStation.h"

namespace vrcm {

namespace {
// How long START_UP waits for devices that connect on the worker (a network robot's timeout is
// seconds; this only bounds a connection that neither succeeds nor fails).
constexpr auto kConnectWait = std::chrono::seconds(60);

std::string mm(const Vector3d& p) {
    return "(" + fixed(p.x(), 1) + ", " + fixed(p.y(), 1) + ", " + fixed(p.z(), 1) + ") mm";
}
}  // namespace

PlannerBrp::PlannerBrp(PlannerLogic& logic, BrpServerConfig cfg, double depthMm) : logic_(logic) {
    BrpConfig bc;
    bc.depthMm = depthMm;
    protocol_ = std::make_unique<BrpProtocol>(*this, bc);
    server_ = std::make_unique<BrpServer>(*protocol_, std::move(cfg));
    server_->log = [this](const std::string& line) {
        // The needle streams at the run's step rate: the log keeps the exchange, not the stream.
        if (line.rfind("BRP -> TRANSFORM CURRENT_POSITION", 0) == 0) return;
        QMetaObject::invokeMethod(
            this, [this, line] { logic_.log(LogLevel::Info, line); }, Qt::QueuedConnection);
    };
    RunLogic& run = logic_.run();
    connect(&run, &RunLogic::finished, this,
            [this](const RunRecord& record) { onRunEnded(record.number, record.result); });
    connect(&run, &RunLogic::failed, this, [this](const QString& why) {
        RunResult r;  // the session could not be built on the worker
        r.status = RunStatus::Fault;
        r.message = why.toStdString();
        onRunEnded(0, r);
    });
}

PlannerBrp::~PlannerBrp() {
    {
        std::lock_guard<std::mutex> lk(mu_);
        shutdown_ = true;  // every wait of the protocol's threads ends now
    }
    cv_.notify_all();
    server_->stop();
}

void PlannerBrp::start() { server_->start(); }
int PlannerBrp::port() const { return server_->port(); }

template <typename T>
std::optional<T> PlannerBrp::onGui(std::function<T()> f) {
    auto done = std::make_shared<std::promise<T>>();
    std::future<T> result = done->get_future();
    QMetaObject::invokeMethod(
        this, [f = std::move(f), done] { done->set_value(f()); }, Qt::QueuedConnection);
    for (;;) {
        if (result.wait_for(std::chrono::milliseconds(20)) == std::future_status::ready)
            return result.get();
        std::lock_guard<std::mutex> lk(mu_);
        if (shutdown_) return std::nullopt;
    }
}

void PlannerBrp::onStep(const StepEvent& e) {
    if (!e.haveMeasurement) return;
    const Pose needle = BrpStation::needleOf(e);
    {
        std::lock_guard<std::mutex> lk(mu_);
        needle_ = needle;
        if (runNumber_ != 0 && !ended_) pending_.push_back(needle);
    }
    cv_.notify_all();
}

void PlannerBrp::setIdleNeedle(const std::optional<Pose>& needleToTracker) {
    std::lock_guard<std::mutex> lk(mu_);
    if (needleToTracker && (runNumber_ == 0 || ended_)) needle_ = needleToTracker;
}

void PlannerBrp::setRobotModel(const RobotSpec& robot) {
    std::lock_guard<std::mutex> lk(mu_);
    robot_ = robot;
}

void PlannerBrp::onStationEmergencyStop() {
    std::lock_guard<std::mutex> lk(mu_);
    estop_ = true;
}

void PlannerBrp::onRunEnded(int number, const RunResult& r) {
    {
        std::lock_guard<std::mutex> lk(mu_);
        if (runNumber_ == 0 || ended_ || (number != 0 && number != runNumber_)) return;
        ended_ = r;
        runRobot_ = nullptr;
    }
    cv_.notify_all();
}

Status PlannerBrp::startUp() {
    {
        std::lock_guard<std::mutex> lk(mu_);
        estop_ = false;
        stop_ = false;
    }
    const Status closing = Status::refused("the planner is closing");
    // The Devices panel's devices, connected now if they are not.
    const std::optional<Status> asked = onGui<Status>([this]() -> Status {
        if (logic_.jobs().busy())
            return Status::refused("a run or calibration is under way at the station");
        if (logic_.devices().isConnected()) return {};
        logic_.log(LogLevel::Info, "BRP START_UP: connecting the Devices panel's devices.");
        return logic_.devices().connectDevices();
    });
    if (!asked) return closing;
    if (!*asked) return *asked;
    const auto until = std::chrono::steady_clock::now() + kConnectWait;
    for (;;) {
        // Devices that connect on the worker: connected, or the job ended without them.
        const std::optional<int> state = onGui<int>([this] {
            if (logic_.devices().isConnected()) return 1;
            return logic_.jobs().busy() ? 0 : -1;
        });
        if (!state) return closing;
        if (*state == 1) break;
        if (*state == -1)
            return Status::failure(ErrorKind::Network,
                                   "the devices did not connect (the station's log says why)");
        if (std::chrono::steady_clock::now() > until)
            return Status::failure(ErrorKind::Network, "the devices did not connect within 60 s");
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // The calibrations are the operator's: made and reviewed at the station, never here.
    const std::optional<std::string> missing = onGui<std::string>([this] {
        return logic_.calibration().ready() ? std::string() : logic_.calibration().missingText();
    });
    if (!missing) return closing;
    if (!missing->empty())
        return Status::refused("the station is not calibrated: " + *missing +
                               " (the operator calibrates in the Calibration panel)");
    std::lock_guard<std::mutex> lk(mu_);
    if (estop_)
        return Status::failure(ErrorKind::Fault, "E-STOP during START_UP: the robot is halted");
    return {};
}

std::string PlannerBrp::reachProblem(const Plan& plan) const {
    std::lock_guard<std::mutex> lk(mu_);
    return robot_ ? planReachProblem(*robot_, plan) : std::string();
}

RunResult PlannerBrp::place(const Plan& plan, const std::function<void(const Pose&)>& onNeedle) {
    RunResult refused;
    refused.scenario = "brp";
    refused.status = RunStatus::BadInput;
    {
        std::lock_guard<std::mutex> lk(mu_);
        if (estop_ || stop_) {
            refused.status = estop_ ? RunStatus::Estop : RunStatus::Stopped;
            refused.message = estop_ ? "E-STOP pressed: START_UP again before moving"
                                     : "stopped before the motion began";
            return refused;
        }
    }
    // The target becomes the station's plan only when a run can start with it; nothing changes
    // otherwise.
    const std::optional<std::string> why = onGui<std::string>([this, plan]() -> std::string {
        RunLogic& run = logic_.run();
        if (logic_.jobs().busy()) return "a run or calibration is under way at the station";
        if (std::string blocked = run.blockedReason(); !blocked.empty()) return blocked;
        logic_.log(LogLevel::Info, "BRP MOVE_TO_TARGET: the plan is now entry " + mm(plan.entryMm) +
                                       ", target " + mm(plan.targetMm) +
                                       " (tracker frame); running the Workflow panel's choice.");
        logic_.setPlan(plan);
        {
            std::lock_guard<std::mutex> lk(mu_);
            pending_.clear();
            ended_.reset();
        }
        const Status s = run.start();
        if (!s) return s.message();
        std::lock_guard<std::mutex> lk(mu_);
        runNumber_ = run.runsStarted();
        runRobot_ = logic_.devices().hub().robot();
        return {};
    });
    if (!why) {
        refused.status = RunStatus::Stopped;
        refused.message = "the planner is closing";
        return refused;
    }
    if (!why->empty()) {
        refused.message = *why;
        return refused;
    }
    // The run goes on at the station; its needle poses are sent from here (never from the GUI
    // thread: a send may wait for a slow client), its end is the result.
    std::unique_lock<std::mutex> lk(mu_);
    for (;;) {
        cv_.wait(lk, [this] { return shutdown_ || ended_ || !pending_.empty(); });
        while (!pending_.empty()) {
            const Pose p = pending_.front();
            pending_.pop_front();
            lk.unlock();
            if (onNeedle) onNeedle(p);
            lk.lock();
        }
        if (ended_) {
            RunResult r = *ended_;
            runNumber_ = 0;
            return r;
        }
        if (shutdown_) {
            runNumber_ = 0;
            RunResult r = refused;
            r.status = RunStatus::Stopped;
            r.message = "the planner is closing";
            return r;
        }
    }
}

void PlannerBrp::clearStop() {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = false;
}

void PlannerBrp::requestStop() {
    {
        std::lock_guard<std::mutex> lk(mu_);
        stop_ = true;
    }
    QMetaObject::invokeMethod(
        this,
        [this] {
            if (logic_.run().running()) logic_.run().stop();
        },
        Qt::QueuedConnection);
}

void PlannerBrp::emergencyStop() {
    // The run's E-STOP first, from this thread (the run controller is thread-safe): its
    // session's flag, then its robot's halt, so that the run ends as an E-STOP and never as the
    // halted robot's refusal of its next motion. Then the robot of the run under way (Robot::
    // stop() may be called from any thread while the controlling thread moves it; the hub keeps
    // it while the run lasts), then the station's E-STOP on the GUI thread (the log, the view).
    logic_.jobs().emergencyStop();
    {
        std::lock_guard<std::mutex> lk(mu_);
        estop_ = true;
        if (runRobot_) runRobot_->stop();
    }
    QMetaObject::invokeMethod(
        this,
        [this] {
            logic_.log(LogLevel::Error, "BRP EMERGENCY from the navigation software.");
            logic_.run().emergencyStop();
        },
        Qt::QueuedConnection);
}

std::optional<Pose> PlannerBrp::needlePose() {
    std::lock_guard<std::mutex> lk(mu_);
    return needle_;
}

}  // namespace vrcm
