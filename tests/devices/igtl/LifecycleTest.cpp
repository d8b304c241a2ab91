// The one lifecycle (devices/DeviceLifecycle.h) seen from every device: the same table, the
// same refusal wording for a request the table refuses, and a refusal that may be retried
// (Refused) told apart from a fault (Fault, Network, Protocol), including across the robot
// protocol.
#include <gtest/gtest.h>

#include <functional>
#include <thread>

#include "devices/files/ScenarioFile.h"
#include "devices/igtl/IgtlRobot.h"
#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/IgtlTracker.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/igtl/server/IgtlRobotServer.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;
using namespace vrcm::robotproto;

namespace {

// A port nothing listens on: bound, then closed.
int closedPort() {
    TcpListener l = TcpListener::bind("127.0.0.1", 0);
    return l.port();
}

IgtlRobotConfig robotAt(int port) {
    IgtlRobotConfig c;
    c.port = port;
    c.connectTimeoutS = 0.5;
    c.ackTimeoutS = 0.5;
    c.resultTimeoutS = 2.0;
    c.messageTimeoutS = 0.5;
    return c;
}

// One device under test, named as its refusals name it.
struct Device {
    std::string name;
    std::function<DeviceState()> state;
    std::function<Status(DeviceRequest)> request;
};

// Answers HELLO as a vrcm robot and ENABLE as told, then closes.
void scriptedRobot(TcpListener& l, const Reply& enableAnswer) {
    std::optional<TcpConnection> c = l.accept(3.0);
    if (!c) return;
    for (int i = 0; i < 2; ++i) {
        IgtlMessage m;
        if (readIgtl(*c, 2.0, 1.0, 1u << 20, m) != IgtlRead::Message) return;
        const auto id = idFrom(m.deviceName, "CMD_");
        if (!id) return;
        sendIgtl(*c, makeString(deviceFor("ACK_", *id), stringOf(m)), 1.0);
        const Reply r = i == 0 ? Reply{Outcome::Completed, std::nullopt, std::string(kProtocol) + " scripted"}
                               : enableAnswer;
        sendIgtl(*c, makeStatus(deviceFor("RES_", *id), encodeReply(r)), 1.0);
    }
    IgtlMessage m;
    try {
        (void)readIgtl(*c, 1.0, 1.0, 1u << 20, m);  // until the client goes
    } catch (const Failure&) {
    }
}

}  // namespace

TEST(Lifecycle, EveryDeviceRefusesAnInvalidRequestInOneWording) {
    SimulatedWorld world(loadScenario("default"), 1);
    IgtlTrackerConfig tc;
    tc.port = closedPort();
    IgtlTrackerClient igtlTracker(tc);
    IgtlRobotClient igtlRobot(robotAt(closedPort()));
    const std::vector<Device> devices = {
        {"tracker", [&] { return world.tracker().state(); }, [&](DeviceRequest r) { return world.tracker().request(r); }},
        {"robot", [&] { return world.robot().state(); }, [&](DeviceRequest r) { return world.robot().request(r); }},
        {"tracker", [&] { return igtlTracker.state(); }, [&](DeviceRequest r) { return igtlTracker.request(r); }},
        {"robot", [&] { return igtlRobot.state(); }, [&](DeviceRequest r) { return igtlRobot.request(r); }},
    };
    for (const Device& d : devices) {
        for (DeviceRequest r : {DeviceRequest::Enable, DeviceRequest::Disable, DeviceRequest::Disconnect}) {
            const Status s = d.request(r);
            ASSERT_FALSE(s) << d.name << " " << toString(r);
            EXPECT_EQ(s.kind(), ErrorKind::Refused);
            EXPECT_EQ(s.message(), d.name + ": '" + toString(r) + "' is not valid while disconnected");
            EXPECT_EQ(d.state(), DeviceState::Disconnected) << "a refused request does nothing";
        }
        // Fault is valid from anywhere; in Fault only Reset is.
        ASSERT_TRUE(d.request(DeviceRequest::Fault)) << d.name;
        EXPECT_EQ(d.state(), DeviceState::Fault);
        const Status connect = d.request(DeviceRequest::Connect);
        ASSERT_FALSE(connect);
        EXPECT_EQ(connect.kind(), ErrorKind::Refused);
        EXPECT_EQ(connect.message(), d.name + ": 'connect' is not valid while fault");
        ASSERT_TRUE(d.request(DeviceRequest::Reset)) << d.name;
        EXPECT_EQ(d.state(), DeviceState::Disconnected);
    }
}

TEST(Lifecycle, AFaultRefusesEveryMotionWithItsReasonUntilReset) {
    SimulatedWorld world(loadScenario("default"), 1);
    SimulatedRobot& robot = world.robot();
    const MotionResult disconnected = robot.rotate(1, 0);
    EXPECT_EQ(disconnected.outcome, MotionOutcome::RefusedNotEnabled);
    EXPECT_EQ(disconnected.reason, "robot is not enabled (disconnected)");
    world.connectAndEnable();
    ASSERT_TRUE(robot.rotate(1, 0).ok());
    ASSERT_TRUE(robot.request(DeviceRequest::Fault));
    EXPECT_EQ(robot.fault().kind(), ErrorKind::Fault);
    EXPECT_EQ(robot.fault().message(), "robot is in fault");
    const MotionResult m = robot.rotate(1, 0);
    EXPECT_EQ(m.outcome, MotionOutcome::RefusedFault);
    EXPECT_EQ(m.reason, "robot is in fault");
    ASSERT_TRUE(robot.request(DeviceRequest::Reset));
    EXPECT_TRUE(robot.fault()) << "reset clears the fault";
    ASSERT_TRUE(robot.request(DeviceRequest::Connect));
    const MotionResult connected = robot.rotate(1, 0);
    EXPECT_EQ(connected.outcome, MotionOutcome::RefusedNotEnabled);
    EXPECT_EQ(connected.reason, "robot is not enabled (connected)");
}

TEST(Lifecycle, ALinkThatCannotBeMadeIsANetworkFailureNotAFault) {
    IgtlRobotClient robot(robotAt(closedPort()));
    const Status s = robot.request(DeviceRequest::Connect);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.kind(), ErrorKind::Network);
    EXPECT_EQ(s.message().rfind("robot: cannot connect to 127.0.0.1:", 0), 0u) << s.message();
    EXPECT_EQ(robot.state(), DeviceState::Disconnected);
    IgtlTrackerConfig tc;
    tc.port = closedPort();
    IgtlTrackerClient tracker(tc);
    const Status t = tracker.request(DeviceRequest::Connect);
    ASSERT_FALSE(t);
    EXPECT_EQ(t.kind(), ErrorKind::Network);
    EXPECT_EQ(tracker.state(), DeviceState::Disconnected);
}

TEST(Lifecycle, ProtocolOutcomesMapToRefusedOrFaultBothWays) {
    EXPECT_EQ(outcomeFor(ErrorKind::Refused), Outcome::Refused);
    EXPECT_EQ(outcomeFor(ErrorKind::BadInput), Outcome::Refused);
    for (ErrorKind k : {ErrorKind::Fault, ErrorKind::Network, ErrorKind::Protocol, ErrorKind::Io})
        EXPECT_EQ(outcomeFor(k), Outcome::Fault) << toString(k);
    for (Outcome o : {Outcome::Refused, Outcome::Busy, Outcome::Limit, Outcome::NotEnabled, Outcome::Stopped})
        EXPECT_EQ(errorKindFor(o), ErrorKind::Refused) << outcomeName(o);
    EXPECT_EQ(errorKindFor(Outcome::Fault), ErrorKind::Fault);
    EXPECT_EQ(errorKindFor(Outcome::BadCommand), ErrorKind::Protocol);
}

// A robot that declines ENABLE leaves the client connected, free to try again; a robot that
// answers it with a fault puts the client in Fault with the robot's reason.
TEST(Lifecycle, ARobotsRefusalMayBeRetriedItsFaultIsRecoveredByReset) {
    {
        TcpListener l = TcpListener::bind("127.0.0.1", 0);
        std::thread srv([&] { scriptedRobot(l, Reply{Outcome::Refused, std::nullopt, "door open"}); });
        IgtlRobotClient robot(robotAt(l.port()));
        ASSERT_TRUE(robot.request(DeviceRequest::Connect));
        const Status s = robot.request(DeviceRequest::Enable);
        ASSERT_FALSE(s);
        EXPECT_EQ(s.kind(), ErrorKind::Refused);
        EXPECT_EQ(s.message(), "robot refused enable: refused (door open)");
        EXPECT_EQ(robot.state(), DeviceState::Connected);
        EXPECT_TRUE(robot.fault());
        (void)robot.request(DeviceRequest::Disconnect);
        srv.join();
    }
    {
        TcpListener l = TcpListener::bind("127.0.0.1", 0);
        std::thread srv([&] { scriptedRobot(l, Reply{Outcome::Fault, std::nullopt, "drive overheated"}); });
        IgtlRobotClient robot(robotAt(l.port()));
        ASSERT_TRUE(robot.request(DeviceRequest::Connect));
        const Status s = robot.request(DeviceRequest::Enable);
        ASSERT_FALSE(s);
        EXPECT_EQ(s.kind(), ErrorKind::Fault);
        EXPECT_EQ(s.message(), "robot is in fault: robot answered enable with fault (drive overheated)");
        EXPECT_EQ(robot.state(), DeviceState::Fault);
        EXPECT_EQ(robot.rotate(1, 0).outcome, MotionOutcome::RefusedFault);
        ASSERT_TRUE(robot.request(DeviceRequest::Reset));
        EXPECT_EQ(robot.state(), DeviceState::Disconnected);
        srv.join();
    }
}

// The served robot's refusal reaches the controller as a refusal (not a fault).
TEST(Lifecycle, AServedRobotsRefusalArrivesAsARefusal) {
    SimulatedWorld world(loadScenario("default"), 1);
    (void)world.robot().request(DeviceRequest::Connect);
    IgtlRobotServerConfig scfg;
    scfg.port = 0;
    IgtlRobotServer server(world.robot(), scfg);
    server.start();
    IgtlRobotClient robot(robotAt(server.port()));
    ASSERT_TRUE(robot.request(DeviceRequest::Connect)) << robot.fault().message();
    (void)world.robot().request(DeviceRequest::Disconnect);  // the served robot goes off line
    const Status s = robot.request(DeviceRequest::Enable);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.kind(), ErrorKind::Refused) << s.message();
    EXPECT_EQ(s.message(), "robot refused enable: refused (robot: 'enable' is not valid while disconnected)");
    EXPECT_EQ(robot.state(), DeviceState::Connected);
    (void)robot.request(DeviceRequest::Disconnect);
    server.stop();
}
