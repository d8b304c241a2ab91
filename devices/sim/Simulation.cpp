#include "devices/sim/Simulation.h"

#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm {

// The device faces: the present world's tracker and robot, whichever world that is.
class Simulation::Faces {
public:
    class FaceTracker : public Tracker {
    public:
        explicit FaceTracker(Simulation& s) : s_(s) {}
        DeviceState state() const override { return s_.world()->tracker().state(); }
        Status request(DeviceRequest r) override { return s_.world()->tracker().request(r); }
        std::string toolName() const override { return s_.world()->tracker().toolName(); }
        std::optional<TrackerSample> nextSample(double timeoutS) override {
            return s_.world()->tracker().nextSample(timeoutS);
        }

    private:
        Simulation& s_;
    };
    class FaceRobot : public Robot {
    public:
        explicit FaceRobot(Simulation& s) : s_(s) {}
        DeviceState state() const override { return s_.world()->robot().state(); }
        Status request(DeviceRequest r) override { return s_.world()->robot().request(r); }
        MotionResult moveStage(const Vector3d& dq) override { return s_.world()->robot().moveStage(dq); }
        MotionResult rotate(double a, double b) override { return s_.world()->robot().rotate(a, b); }
        MotionResult insert(double d) override { return s_.world()->robot().insert(d); }
        // The copy of the world's pointer keeps it alive even if a reset replaces it now.
        void stop() override { s_.world()->robot().stop(); }

    private:
        Simulation& s_;
    };
    explicit Faces(Simulation& s) : tracker(s), robot(s) {}
    FaceTracker tracker;
    FaceRobot robot;
};

namespace {

// Brings a fresh device to the lifecycle state its predecessor was in.
template <class Device>
void bringTo(Device& d, DeviceState s) {
    switch (s) {
        case DeviceState::Disconnected: return;
        case DeviceState::Connected: (void)d.request(DeviceRequest::Connect); return;
        case DeviceState::Enabled:
            (void)d.request(DeviceRequest::Connect);
            (void)d.request(DeviceRequest::Enable);
            return;
        case DeviceState::Fault: (void)d.request(DeviceRequest::Fault); return;
    }
}

void applyPacing(SimulatedWorld& w, double speed) {
    w.clock().setRealTimePacing(speed > 0.0, speed > 0.0 ? speed : 1.0);
}

}  // namespace

Simulation::Simulation(Scenario scenario, std::optional<unsigned long long> seed)
    : scenario_(std::move(scenario)),
      world_(std::make_shared<SimulatedWorld>(scenario_, seed)),
      seed_(world_->seed()),
      faces_(std::make_unique<Faces>(*this)) {}

Simulation::~Simulation() = default;

Tracker& Simulation::tracker() { return faces_->tracker; }
Robot& Simulation::robot() { return faces_->robot; }

std::shared_ptr<SimulatedWorld> Simulation::world() const {
    std::lock_guard<std::mutex> lk(mu_);
    return world_;
}

unsigned long long Simulation::seed() const {
    std::lock_guard<std::mutex> lk(mu_);
    return seed_;
}

SimulatorInfo Simulation::info() const {
    SimulatorInfo i;
    i.scenario = scenario_.name;
    i.scenarioHash = scenarioHash(scenarioToJson(scenario_));
    std::lock_guard<std::mutex> lk(mu_);
    i.seed = seed_;
    return i;
}

Status Simulation::reset(std::optional<unsigned long long> seed) {
    const std::shared_ptr<SimulatedWorld> old = world();
    auto fresh = std::make_shared<SimulatedWorld>(scenario_, seed);
    bringTo(fresh->tracker(), old->tracker().state());
    bringTo(fresh->robot(), old->robot().state());
    std::lock_guard<std::mutex> lk(mu_);
    applyPacing(*fresh, speed_);
    world_ = std::move(fresh);
    seed_ = world_->seed();
    return {};
}

Status Simulation::setPlaybackSpeed(double factor) {
    if (!(factor >= 0.0)) return Status::badInput("playback speed must be 0 (as fast as possible) or positive");
    std::lock_guard<std::mutex> lk(mu_);
    speed_ = factor;
    applyPacing(*world_, speed_);
    return {};
}

void Simulation::restartPacing() {
    std::lock_guard<std::mutex> lk(mu_);
    applyPacing(*world_, speed_);  // re-anchors simulated time to wall time, from now
}

Pose Simulation::sensorToTracker() const { return world()->sensorToTracker(); }
Pose Simulation::sensorAsRead() const { return world()->sensorAsRead(); }
Pose Simulation::rcmToTracker() const { return world()->rcmToTracker(); }
Vector3d Simulation::tipInTracker() const { return world()->tipInTracker(); }
Vector3d Simulation::baseInTracker() const { return world()->baseInTracker(); }
Vector3d Simulation::axisInTracker() const { return world()->axisInTracker(); }
JointValues Simulation::joints() const { return world()->joints(); }
Matrix3d Simulation::stageMatrix() const { return world()->stageMatrix(); }
ToolCalibration Simulation::trueTool() const { return world()->trueTool(); }
std::optional<Vector3d> Simulation::worldPointReadAs(const Vector3d& readingMm) const {
    return world()->worldPointReadAs(readingMm);
}
double Simulation::nowS() const { return world()->clock().nowS(); }
void Simulation::beginHandHeldPivot(const HandHeldPivotMotion& m) { world()->beginHandHeldPivot(m); }
void Simulation::beginHandHeldSpin(const HandHeldSpinMotion& m) { world()->beginHandHeldSpin(m); }
void Simulation::beginHandHeldTouch(const HandHeldTouchMotion& m) {
    world()->beginHandHeldTouch(m);
}
void Simulation::endHandHeld() { world()->endHandHeld(); }

}  // namespace vrcm
