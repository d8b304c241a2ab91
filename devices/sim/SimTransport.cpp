#include "devices/sim/SimTransport.h"

#include "devices/ForwardingDevices.h"
#include "devices/sim/Simulation.h"

namespace vrcm {

namespace {

class SimDeviceSet : public DeviceSet {
public:
    SimDeviceSet(std::string trackerUrl, std::string robotUrl, std::shared_ptr<Simulation> sim)
        : DeviceSet(std::move(trackerUrl), std::move(robotUrl)), sim_(std::move(sim)) {}
    Tracker& tracker() override { return sim_->tracker(); }
    Robot& robot() override { return sim_->robot(); }
    std::string description() const override {
        return "simulated (" + sim_->scenario().name + ", tracker " + sim_->scenario().tracker.preset + ")";
    }
    const GroundTruth* truth() const override { return sim_.get(); }
    const Clock* clock() const override { return sim_.get(); }
    HandHeldMotion* handHeld() override { return sim_.get(); }
    SimulatorControl* simulator() override { return sim_.get(); }
    const TrackerSpec* trackerModel() const override { return &sim_->scenario().tracker; }
    const RobotSpec* robotModel() const override { return &sim_->scenario().robot; }
    bool connectsWithoutWaiting() const override { return true; }  // one process, no I/O

private:
    std::shared_ptr<Simulation> sim_;
};

// A tracker or robot made alone: the face of a world it owns.
class OwnTracker : public ForwardingTracker {
  public:
    explicit OwnTracker(std::shared_ptr<Simulation> s) : s_(std::move(s)) {}

  protected:
    Tracker& target() const override { return s_->tracker(); }

  private:
    std::shared_ptr<Simulation> s_;
};

class OwnRobot : public ForwardingRobot {
  public:
    explicit OwnRobot(std::shared_ptr<Simulation> s) : s_(std::move(s)) {}

  protected:
    Robot& target() const override { return s_->robot(); }

  private:
    std::shared_ptr<Simulation> s_;
};

class SimTransport : public Transport {
public:
    std::string scheme() const override { return "sim"; }
    std::string urlForm() const override { return "'sim'"; }
    std::string help() const override {
        return "sim: the loaded scenario's simulated tracker and robot (one world, with its ground truth).";
    }
    Status check(const DeviceUrl& u, DeviceRole role) const override {
        if (!u.host.empty() || u.port || !u.path.empty() || !u.options.empty()) {
            return Status::failure(deviceUrlError(role, u.text, "the simulator takes no host, path or options ('sim')"));
        }
        return {};
    }
    Result<std::unique_ptr<Tracker>> makeTracker(const DeviceUrl& u, const DeviceContext& c) const override {
        Result<std::shared_ptr<Simulation>> s = simulation(u, DeviceRole::Tracker, c);
        if (!s) return s.error();
        return std::unique_ptr<Tracker>(std::make_unique<OwnTracker>(*s));
    }
    Result<std::unique_ptr<Robot>> makeRobot(const DeviceUrl& u, const DeviceContext& c) const override {
        Result<std::shared_ptr<Simulation>> s = simulation(u, DeviceRole::Robot, c);
        if (!s) return s.error();
        return std::unique_ptr<Robot>(std::make_unique<OwnRobot>(*s));
    }
    Result<std::unique_ptr<DeviceSet>> makeDeviceSet(const DeviceUrl& t, const DeviceUrl& r,
                                                     const DeviceContext& c) const override {
        if (Status s = check(r, DeviceRole::Robot); !s) return s;
        Result<std::shared_ptr<Simulation>> s = simulation(t, DeviceRole::Tracker, c);
        if (!s) return s.error();
        return std::unique_ptr<DeviceSet>(std::make_unique<SimDeviceSet>(t.text, r.text, *s));
    }
    bool combinesWithOthers() const override { return false; }

private:
    Result<std::shared_ptr<Simulation>> simulation(const DeviceUrl& u, DeviceRole role,
                                                   const DeviceContext& c) const {
        if (Status s = check(u, role); !s) return s;
        if (!c.scenario) {
            return deviceUrlError(role, u.text, "the simulator needs a scenario (none is loaded)");
        }
        return std::make_shared<Simulation>(*c.scenario, c.seed);
    }
};

}  // namespace

std::unique_ptr<Transport> makeSimTransport() { return std::make_unique<SimTransport>(); }

}  // namespace vrcm
