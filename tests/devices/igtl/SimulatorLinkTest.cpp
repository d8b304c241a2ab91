// The simulator extension: a ServedSimulation behind IgtlRobotServer, read through
// IgtlSimulatorLink, against an in-process twin world with the same scenario and seed.
#include <gtest/gtest.h>

#include <thread>

#include "devices/sim/CalibrationSimulated.h"
#include "devices/igtl/server/IgtlRobotServer.h"
#include "devices/igtl/IgtlSimulator.h"
#include "devices/igtl/server/ServedSimulation.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

struct Served {
    Scenario scenario = loadScenario("table1-set2");
    ServedSimulation sim{scenario, 11};
    std::mutex worldMu;
    IgtlRobotServer server{sim.robot(), [] {
                               IgtlRobotServerConfig c;
                               c.port = 0;
                               return c;
                           }(),
                           &worldMu};
    Served() {
        server.helloDetails = [this] { return sim.helloDetails("lockstep"); };
        server.simulator = [this](const robotproto::Command& c) { return sim.handle(c); };
        server.start();
    }
    IgtlRobotConfig client() const {
        IgtlRobotConfig c;
        c.port = server.port();
        return c;
    }
};

void expectSameTruth(const GroundTruth& a, const GroundTruth& b) {
    EXPECT_TRUE(a.sensorToTracker().isApprox(b.sensorToTracker(), 0.0));
    EXPECT_TRUE(a.rcmToTracker().isApprox(b.rcmToTracker(), 0.0));
    EXPECT_EQ(a.tipInTracker(), b.tipInTracker());
    EXPECT_EQ(a.baseInTracker(), b.baseInTracker());
    EXPECT_EQ(a.axisInTracker(), b.axisInTracker());
    EXPECT_EQ(a.joints().stageMm, b.joints().stageMm);
    EXPECT_EQ(a.joints().alphaDeg, b.joints().alphaDeg);
    EXPECT_EQ(a.joints().depthMm, b.joints().depthMm);
    EXPECT_EQ(a.stageMatrix(), b.stageMatrix());
    EXPECT_EQ(a.trueTool().tipInSensorMm, b.trueTool().tipInSensorMm);
    EXPECT_EQ(a.trueTool().baseInSensorMm, b.trueTool().baseInSensorMm);
}

}  // namespace

TEST(IgtlSimulatorLink, TruthClockAndCalibrationsAreTheServedWorlds) {
    Served s;
    IgtlRobotClient robot(s.client());
    ASSERT_TRUE(robot.request(DeviceRequest::Connect).ok()) << robot.fault().message();
    IgtlSimulatorLink link(robot);
    EXPECT_EQ(link.hello().scenario, "table1-set2");
    EXPECT_EQ(link.hello().seed, 11u);
    EXPECT_EQ(link.hello().pace, "lockstep");
    EXPECT_EQ(link.hello().scenarioHash, scenarioHash(scenarioToJson(s.scenario)));

    SimulatedWorld twin(s.scenario, 11);
    twin.connectAndEnable();
    expectSameTruth(twin, link);
    EXPECT_EQ(link.nowS(), twin.clock().nowS());

    // Calibrations run in the served world give what they give in process.
    const CalibrationRun rep = runSimulatedCalibrations(twin);
    ASSERT_TRUE(rep.ok()) << rep.status.message();
    ASSERT_TRUE(link.calibratesInWorld());
    // A session starts disabled (docs/robot-protocol.md); the calibrations move the robot.
    ASSERT_TRUE(robot.request(DeviceRequest::Enable).ok()) << robot.fault().message();
    const Result<WorldCalibration> cal = link.calibrateInWorld();
    ASSERT_TRUE(cal) << cal.message();
    EXPECT_EQ(cal->tool.tipInSensorMm, rep.calibration.tool.tipInSensorMm);
    EXPECT_EQ(cal->tool.baseInSensorMm, rep.calibration.tool.baseInSensorMm);
    EXPECT_EQ(cal->stage.matrix, rep.calibration.stage.matrix);
    EXPECT_EQ(link.nowS(), twin.clock().nowS());
    EXPECT_EQ(cal->simTimeS, rep.simTimeS);
    EXPECT_GT(cal->simTimeS, 0.0);
    const CalibrationSet ideal = idealCalibrations(twin);
    const Result<WorldCalibration> ic = link.calibrate("ideal");
    ASSERT_TRUE(ic) << ic.message();
    EXPECT_EQ(ic->tool.tipInSensorMm, ideal.tool.tipInSensorMm);
    EXPECT_EQ(ic->stage.matrix, ideal.stage.matrix);
    // The truth the link reads gives the same ideal calibration (what the station uses).
    const CalibrationSet viaTruth = idealCalibrations(link);
    EXPECT_EQ(viaTruth.tool.tipInSensorMm, ideal.tool.tipInSensorMm);
    EXPECT_EQ(viaTruth.tool.baseInSensorMm, ideal.tool.baseInSensorMm);
    EXPECT_EQ(viaTruth.stage.matrix, ideal.stage.matrix);
    const Result<WorldCalibration> unknown = link.calibrate("guess");
    ASSERT_FALSE(unknown);
    EXPECT_EQ(unknown.error().kind, ErrorKind::BadInput);

    // A motion changes the truth; the link sees it (its cache follows the robot's commands).
    ASSERT_EQ(robot.state(), DeviceState::Enabled);
    ASSERT_TRUE(robot.rotate(2.5, -1.25).ok());
    ASSERT_TRUE(twin.robot().rotate(2.5, -1.25).ok());
    expectSameTruth(twin, link);

    // A reset with another seed gives a fresh world: the clock restarts.
    ASSERT_TRUE(link.reset(12));
    EXPECT_EQ(link.hello().seed, 12u);
    EXPECT_EQ(link.info().seed, 12u);
    EXPECT_EQ(link.info().scenario, "table1-set2");
    EXPECT_FALSE(link.setPlaybackSpeed(2.0));
    SimulatedWorld fresh(s.scenario, 12);
    fresh.connectAndEnable();
    expectSameTruth(fresh, link);
    EXPECT_EQ(link.nowS(), 0.0);
    (void)robot.request(DeviceRequest::Disconnect);
}

TEST(IgtlSimulatorLink, ARealRobotIsNotASimulator) {
    SimulatedWorld world(loadScenario("default"), 1);
    (void)world.robot().request(DeviceRequest::Connect);
    IgtlRobotServerConfig cfg;
    cfg.port = 0;
    IgtlRobotServer server(world.robot(), cfg);  // no simulator hook: a "real" robot
    server.start();
    IgtlRobotConfig rc;
    rc.port = server.port();
    IgtlRobotClient robot(rc);
    ASSERT_TRUE(robot.request(DeviceRequest::Connect).ok());
    try {
        IgtlSimulatorLink link(robot);
        FAIL() << "a link to a robot that is not a simulator";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("is not a vrcm-sim-server"), std::string::npos);
    }
    const auto r = robot.call(robotproto::Command{robotproto::Verb::SimTruth, {}, {}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->outcome, robotproto::Outcome::Refused);
    EXPECT_EQ(r->reason, "this robot is not a simulator");
    (void)robot.request(DeviceRequest::Disconnect);
}

// The robot faults on its own (no command of ours): the server reports it, the client faults.
TEST(IgtlSimulatorLink, ARobotFaultingOnItsOwnFaultsTheClient) {
    Served s;
    IgtlRobotClient robot(s.client());
    ASSERT_TRUE(robot.request(DeviceRequest::Connect).ok());
    ASSERT_TRUE(robot.request(DeviceRequest::Enable).ok());
    {
        std::lock_guard<std::mutex> lk(s.worldMu);
        (void)s.sim.robot().request(DeviceRequest::Fault);
    }
    for (int i = 0; i < 300 && robot.state() != DeviceState::Fault; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_EQ(robot.state(), DeviceState::Fault);
    EXPECT_NE(robot.fault().message().find("robot reports a fault"), std::string::npos)
        << robot.fault().message();
    EXPECT_EQ(robot.moveStage(Vector3d(1, 0, 0)).outcome, MotionOutcome::RefusedFault);
}

TEST(IgtlSimulatorLink, HelloAndSnapshotTextAreStrict) {
    EXPECT_FALSE(parseSimulatorHello("vrcm-robot/1 vrcm-sim"));  // no hash, no seed
    EXPECT_FALSE(parseSimulatorHello("vrcm-robot/1 arm scenario=a scenario_hash=1 seed=1"));
    const auto h = parseSimulatorHello("vrcm-robot/1 vrcm-sim scenario=a scenario_hash=ab seed=7 pace=realtime");
    ASSERT_TRUE(h);
    EXPECT_EQ(h->seed, 7u);
    EXPECT_EQ(h->pace, "realtime");
    const Result<IgtlSimulatorLink::Snapshot> bad = IgtlSimulatorLink::parseSnapshot("sensor 1 2 3");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().kind, ErrorKind::Protocol);
    EXPECT_NE(bad.message().find("'sensor' needs 12 numbers"), std::string::npos) << bad.message();
    IgtlSimulatorLink::Snapshot good;
    good.tip = Vector3d(1, 2, 3);
    std::string text = IgtlSimulatorLink::formatSnapshot(good);
    const Result<IgtlSimulatorLink::Snapshot> snap = IgtlSimulatorLink::parseSnapshot(text);
    ASSERT_TRUE(snap) << snap.message();
    EXPECT_EQ(snap->tip, good.tip);
    const Result<IgtlSimulatorLink::Snapshot> extra = IgtlSimulatorLink::parseSnapshot(text + " extra");
    ASSERT_FALSE(extra);
    EXPECT_EQ(extra.message(), "trailing words");
}

// SIM_RESET gives a world ready to move, whatever the last one came to (stopped, faulted).
TEST(ServedSimulation, AResetWorldIsConnectedAndEnabledAndKeepsItsFaces) {
    ServedSimulation sim(loadScenario("default"), 5);
    Robot& robot = sim.robot();
    EXPECT_EQ(robot.state(), DeviceState::Enabled);
    EXPECT_EQ(sim.tracker().state(), DeviceState::Enabled);
    (void)robot.request(DeviceRequest::Fault);
    const auto before = sim.world();
    const robotproto::Reply r = sim.handle(robotproto::Command{robotproto::Verb::SimReset, {}, "6"});
    EXPECT_EQ(r.outcome, robotproto::Outcome::Completed);
    EXPECT_EQ(r.reason, "seed=6");
    EXPECT_NE(sim.world(), before);
    EXPECT_EQ(&sim.robot(), &robot);
    EXPECT_EQ(robot.state(), DeviceState::Enabled);
    EXPECT_EQ(sim.seed(), 6u);
    EXPECT_NE(sim.helloDetails("lockstep").find("seed=6 pace=lockstep"), std::string::npos);
    EXPECT_TRUE(robot.rotate(1.0, 0.0).ok());
    robot.stop();
    sim.handle(robotproto::Command{robotproto::Verb::SimReset, {}, ""});
    EXPECT_EQ(sim.seed(), 6u);  // the last seed again
    EXPECT_EQ(robot.state(), DeviceState::Enabled);
    const robotproto::Reply bad = sim.handle(robotproto::Command{robotproto::Verb::SimReset, {}, "99999999999999999999"});
    EXPECT_EQ(bad.outcome, robotproto::Outcome::BadCommand);
}
