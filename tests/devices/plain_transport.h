#pragma once
// Test transports "plain" and "other", written as a new transport would be (docs/devices.md,
// "Adding a transport"): devices that offer nothing beyond tracking and motion (no truth, no
// clock, no simulated person), here the faces of a simulated world of their own, so tests can
// see what the station does with devices that are not a simulator.
#include <gtest/gtest.h>

#include "devices/DeviceFactory.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm::test {

class PlainDeviceSet : public DeviceSet {
public:
    PlainDeviceSet(std::string t, std::string r, const Scenario& s)
        : DeviceSet(std::move(t), std::move(r)), world_(s) {}
    Tracker& tracker() override { return world_.tracker(); }
    Robot& robot() override { return world_.robot(); }
    std::string description() const override { return "plain devices"; }

private:
    SimulatedWorld world_;
};

class WorldTracker : public Tracker {
public:
    explicit WorldTracker(const Scenario& s) : world_(s) {}
    DeviceState state() const override { return world_.tracker().state(); }
    Status request(DeviceRequest r) override { return world_.tracker().request(r); }
    std::string toolName() const override { return world_.tracker().toolName(); }
    std::optional<TrackerSample> nextSample(double t) override { return world_.tracker().nextSample(t); }

private:
    mutable SimulatedWorld world_;
};

class WorldRobot : public Robot {
public:
    explicit WorldRobot(const Scenario& s) : world_(s) {}
    DeviceState state() const override { return world_.robot().state(); }
    Status request(DeviceRequest r) override { return world_.robot().request(r); }
    MotionResult moveStage(const Vector3d& dq) override { return world_.robot().moveStage(dq); }
    MotionResult rotate(double a, double b) override { return world_.robot().rotate(a, b); }
    MotionResult insert(double d) override { return world_.robot().insert(d); }
    void stop() override { world_.robot().stop(); }

private:
    mutable SimulatedWorld world_;
};

class PlainTransport : public Transport {
public:
    explicit PlainTransport(std::string scheme) : scheme_(std::move(scheme)) {}
    std::string scheme() const override { return scheme_; }
    std::string urlForm() const override { return scheme_ + "://"; }
    std::string help() const override { return scheme_ + "://: plain test devices"; }
    Status check(const DeviceUrl& u, DeviceRole role) const override {
        return checkOptions(u, role, {"colour"});
    }
    Result<std::unique_ptr<Tracker>> makeTracker(const DeviceUrl&, const DeviceContext& c) const override {
        if (!c.scenario) return Error{ErrorKind::BadInput, "no scenario"};
        return std::unique_ptr<Tracker>(std::make_unique<WorldTracker>(*c.scenario));
    }
    Result<std::unique_ptr<Robot>> makeRobot(const DeviceUrl&, const DeviceContext& c) const override {
        if (!c.scenario) return Error{ErrorKind::BadInput, "no scenario"};
        return std::unique_ptr<Robot>(std::make_unique<WorldRobot>(*c.scenario));
    }
    Result<std::unique_ptr<DeviceSet>> makeDeviceSet(const DeviceUrl& t, const DeviceUrl& r,
                                                     const DeviceContext& c) const override {
        if (!c.scenario) return Error{ErrorKind::BadInput, "no scenario"};
        return std::unique_ptr<DeviceSet>(std::make_unique<PlainDeviceSet>(t.text, r.text, *c.scenario));
    }

private:
    std::string scheme_;
};

// Registers "plain" and "other" once per test program.
inline void registerPlainTransports() {
    static const bool once = [] {
        EXPECT_TRUE(registerTransport(std::make_unique<PlainTransport>("plain")));
        EXPECT_TRUE(registerTransport(std::make_unique<PlainTransport>("other")));
        return true;
    }();
    (void)once;
}

}  // namespace vrcm::test
