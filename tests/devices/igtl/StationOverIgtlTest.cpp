// The station on OpenIGTLink devices: a vrcm-sim-server's world (served in this process on
// 127.0.0.1, lockstep) is found behind the robot's HELLO and offers truth, clock and control;
// the run through it is the in-process run. A robot that is no simulator offers none of them.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "devices/DeviceFactory.h"
#include "devices/files/ScenarioFile.h"
#include "devices/igtl/IgtlSimulator.h"
#include "devices/igtl/server/ServedSimulation.h"
#include "devices/igtl/server/IgtlRobotServer.h"
#include "devices/igtl/server/IgtlTrackerServer.h"
#include "devices/session/Station.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

struct ServedLockstep {
    explicit ServedLockstep(const Scenario& s, unsigned long long seed) : scenario(s), sim(s, seed) {
        IgtlTrackerServerConfig tc;
        tc.port = 0;
        tc.pace = IgtlTrackerServerConfig::Pace::Lockstep;
        tracker = std::make_unique<IgtlTrackerServer>(sim.tracker(), tc, &worldMu);
        IgtlRobotServerConfig rc;
        rc.port = 0;
        rc.robotName = "vrcm-sim";
        robot = std::make_unique<IgtlRobotServer>(sim.robot(), rc, &worldMu);
        robot->helloDetails = [this] { return sim.helloDetails("lockstep"); };
        robot->simulator = [this](const robotproto::Command& c) { return sim.handle(c); };
        tracker->start();
        robot->start();
    }
    std::string trackerUrl(bool poll = true) const {
        return "igtl://127.0.0.1:" + std::to_string(tracker->port()) + (poll ? "/NeedleToTracker?mode=poll" : "");
    }
    // One controller at a time: wait until the server has seen the last one go.
    void waitUntilFree() const {
        for (int i = 0; i < 500 && robot->controllerConnected(); ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }
    std::string robotUrl() const { return "igtl://127.0.0.1:" + std::to_string(robot->port()); }
    Scenario scenario;
    ServedSimulation sim;
    std::mutex worldMu;
    std::unique_ptr<IgtlTrackerServer> tracker;
    std::unique_ptr<IgtlRobotServer> robot;
};

}  // namespace

TEST(StationOverIgtl, TheServedWorldIsFoundAndTheRunIsTheInProcessRun) {
    const Scenario sc = loadScenario("table1-set1");
    ServedLockstep served(sc, 1);
    for (CalibrationSource src : {CalibrationSource::simulate(), CalibrationSource::ideal()}) {
        Result<std::unique_ptr<DeviceSet>> net = makeDevices(served.trackerUrl(), served.robotUrl());
        ASSERT_TRUE(net) << net.message();
        DeviceSet& d = **net;
        EXPECT_EQ(d.truth(), nullptr);  // not known before the robot is connected
        served.waitUntilFree();
        const Status connected = d.connectRobot();
        ASSERT_TRUE(connected) << connected.message();
        ASSERT_NE(d.truth(), nullptr);
        ASSERT_NE(d.clock(), nullptr);
        ASSERT_NE(d.simulator(), nullptr);
        EXPECT_EQ(d.handHeld(), nullptr);
        EXPECT_TRUE(d.simulator()->calibratesInWorld());
        EXPECT_NE(d.description().find("vrcm-sim-server, scenario table1-set1"), std::string::npos);

        RunParameters p;
        StationSetup setup = StationSetup::forScenario(sc, p);
        setup.calibration = src;
        setup.seed = 4;
        setup.requireScenario = &sc;
        setup.requireTruth = true;
        Result<StationRun> overNet = runStation(d, setup);
        ASSERT_TRUE(overNet) << overNet.message();
        d.disconnect();

        DeviceContext c;
        c.scenario = sc;
        std::unique_ptr<DeviceSet> local = makeDevices("sim", "sim", c).value();
        const StationRun inProcess = runStation(*local, setup).value();
        const RunResult& a = overNet->result;
        const RunResult& b = inProcess.result;
        EXPECT_EQ(a.status, b.status) << a.message;
        EXPECT_EQ(a.steps.rotation, b.steps.rotation);
        EXPECT_EQ(a.steps.translation, b.steps.translation);
        EXPECT_EQ(a.steps.samples, b.steps.samples);
        EXPECT_EQ(a.initialAngleErrorDeg, b.initialAngleErrorDeg);
        EXPECT_EQ(a.finalAngleErrorDeg, b.finalAngleErrorDeg);
        EXPECT_EQ(a.finalTargetDisplacementMm, b.finalTargetDisplacementMm);
        EXPECT_EQ(a.simTimeS, b.simTimeS);
        EXPECT_EQ(overNet->calibration.simTimeS, inProcess.calibration.simTimeS);
        EXPECT_EQ(overNet->calibration.calibration.stage.matrix, inProcess.calibration.calibration.stage.matrix);
    }
}

TEST(StationOverIgtl, ALockstepServerNeedsAPollingTrackerAndAnotherScenarioIsRefused) {
    const Scenario sc = loadScenario("table1-set1");
    ServedLockstep served(sc, 1);
    std::unique_ptr<DeviceSet> stream = makeDevices(served.trackerUrl(false), served.robotUrl()).value();
    const Status s = stream->connectRobot();
    ASSERT_FALSE(s);
    EXPECT_EQ(s.kind(), ErrorKind::BadInput);
    EXPECT_NE(s.message().find("add ?mode=poll"), std::string::npos) << s.message();
    EXPECT_EQ(stream->robot().state(), DeviceState::Disconnected);
    EXPECT_EQ(stream->truth(), nullptr);

    std::unique_ptr<DeviceSet> d = makeDevices(served.trackerUrl(), served.robotUrl()).value();
    served.waitUntilFree();
    const Scenario other = loadScenario("skewed");
    StationSetup setup = StationSetup::forScenario(other, RunParameters{});
    setup.requireScenario = &other;
    const Result<PreparedRun> r = prepareRun(*d, setup);
    ASSERT_FALSE(r);
    EXPECT_NE(r.message().find("the simulator serves scenario 'table1-set1'"), std::string::npos) << r.message();
    EXPECT_NE(r.message().find("not the scenario given"), std::string::npos);
}

TEST(StationOverIgtl, ARobotThatIsNoSimulatorOffersNoTruth) {
    SimulatedWorld world(loadScenario("default"), 1);
    world.connectAndEnable();
    IgtlRobotServerConfig rc;
    rc.port = 0;
    IgtlRobotServer server(world.robot(), rc);
    server.start();
    IgtlTrackerServerConfig tc;
    tc.port = 0;
    tc.pace = IgtlTrackerServerConfig::Pace::Lockstep;
    IgtlTrackerServer trackerServer(world.tracker(), tc);
    trackerServer.start();
    std::unique_ptr<DeviceSet> d =
        makeDevices("igtl://127.0.0.1:" + std::to_string(trackerServer.port()) + "/NeedleToTracker?mode=poll",
                    "igtl://127.0.0.1:" + std::to_string(server.port()))
            .value();
    ASSERT_TRUE(d->enableRobot());
    EXPECT_EQ(d->truth(), nullptr);
    EXPECT_EQ(d->simulator(), nullptr);
    StationSetup setup = StationSetup::forScenario(world.scenario(), RunParameters{});
    setup.calibration = CalibrationSource::ideal();
    const Result<PreparedRun> ideal = prepareRun(*d, setup);
    ASSERT_FALSE(ideal);
    EXPECT_NE(ideal.message().find("do not offer"), std::string::npos) << ideal.message();
    // Given calibrations: a run without metrics (no truth), on the real-like devices.
    setup.calibration = CalibrationSource::givenSet(idealCalibrations(world));
    Result<PreparedRun> run = prepareRun(*d, setup);
    ASSERT_TRUE(run) << run.message();
    const RunResult r = run->run();
    EXPECT_EQ(r.status, RunStatus::Ok) << r.message;
    EXPECT_FALSE(r.haveTruth);
    d->disconnect();
}
