// The robot protocol: text round trips, IgtlRobotClient driving the simulator through
// IgtlRobotServer exactly as in process, stop, and every misbehaviour of either side.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "devices/igtl/IgtlRobot.h"
#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/server/IgtlRobotServer.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;
using namespace vrcm::robotproto;

namespace {

IgtlRobotConfig clientFor(int port) {
    IgtlRobotConfig c;
    c.port = port;
    c.ackTimeoutS = 0.5;
    c.resultTimeoutS = 2.0;
    c.messageTimeoutS = 0.5;
    return c;
}

bool sameJoints(const JointValues& a, const JointValues& b) {
    return a.stageMm == b.stageMm && a.alphaDeg == b.alphaDeg && a.betaDeg == b.betaDeg &&
           a.depthMm == b.depthMm;
}

// A scripted robot: accepts one controller and answers as the test says.
struct ScriptedRobot {
    TcpListener listener = TcpListener::bind("127.0.0.1", 0);
    std::optional<TcpConnection> conn;
    bool accept() {
        conn = listener.accept(3.0);
        return conn.has_value();
    }
    // The next command (id, text); nullopt when none within timeoutS.
    std::optional<std::pair<std::uint32_t, std::string>> nextCommand(double timeoutS = 2.0) {
        IgtlMessage m;
        if (!conn) return std::nullopt;
        try {
            if (readIgtl(*conn, timeoutS, 1.0, 1u << 20, m) != IgtlRead::Message) {
                return std::nullopt;
            }
        } catch (const Failure&) {
            return std::nullopt;
        }
        const auto id = idFrom(m.deviceName, "CMD_");
        if (!id) return std::nullopt;
        return std::make_pair(*id, stringOf(m));
    }
    void ack(std::uint32_t id, const std::string& text) {
        sendIgtl(*conn, makeString(deviceFor("ACK_", id), text), 1.0);
    }
    void result(std::uint32_t id, const Reply& r) {
        sendIgtl(*conn, makeStatus(deviceFor("RES_", id), encodeReply(r)), 1.0);
    }
    // Answers HELLO and ENABLE properly.
    void handshakeAndEnable() {
        for (int i = 0; i < 2; ++i) {
            auto c = nextCommand();
            ASSERT_TRUE(c);
            ack(c->first, c->second);
            result(c->first, Reply{Outcome::Completed, std::nullopt,
                                    i == 0 ? std::string(kProtocol) + " scripted" : ""});
        }
    }
};

// A raw controller for the server tests.
struct RawController {
    TcpConnection c;
    std::uint32_t id = 1;
    explicit RawController(int port) : c(TcpConnection::connect("127.0.0.1", port, 2.0)) {}
    void command(const std::string& text) {
        sendIgtl(c, makeString(deviceFor("CMD_", id++), text), 1.0);
    }
    // Reads until RES_<id-1>; returns it (throws on timeout).
    Reply resultOfLast() {
        const std::uint32_t want = id - 1;
        for (;;) {
            IgtlMessage m;
            if (readIgtl(c, 2.0, 1.0, 1u << 20, m) != IgtlRead::Message) {
                throw std::runtime_error("no reply");
            }
            if (m.type == "STATUS" && m.deviceName == deviceFor("RES_", want)) {
                return decodeReply(statusOf(m));
            }
        }
    }
    bool closedByServer(double timeoutS) {
        const Deadline d = deadlineIn(timeoutS);
        for (;;) {
            IgtlMessage m;
            try {
                const IgtlRead r = readIgtl(c, secondsUntil(d), 1.0, 1u << 20, m);
                if (r == IgtlRead::Closed) return true;
                if (r == IgtlRead::Idle) return false;
            } catch (const Failure&) {
                return true;
            }
        }
    }
};

}  // namespace

TEST(RobotProtocol, CommandTextRoundTripsAndBadTextIsNamed) {
    const Command c{Verb::MoveStage, {0.1, -2.5, 1.0 / 3.0}, {}};
    const Result<Command> back = parseCommand(formatCommand(c));
    ASSERT_TRUE(back) << back.message();
    EXPECT_EQ(back->verb, Verb::MoveStage);
    EXPECT_EQ(back->args, c.args);  // exact
    EXPECT_EQ(formatCommand(Command{Verb::Hello, {}, "vrcm 0.1"}), "HELLO vrcm 0.1");
    const Result<Command> jump = parseCommand("JUMP 1");
    ASSERT_FALSE(jump);
    EXPECT_EQ(jump.error().kind, ErrorKind::BadInput);
    EXPECT_EQ(jump.message(), "unknown command 'JUMP'");
    const Result<Command> rotate = parseCommand("ROTATE 1");
    ASSERT_FALSE(rotate);
    EXPECT_EQ(rotate.message(), "ROTATE takes 2 arguments, got 1");
    const Result<Command> nan = parseCommand("INSERT nan");
    ASSERT_FALSE(nan);
    EXPECT_EQ(nan.message(), "INSERT: argument 1 'nan' is not a finite number");
    EXPECT_FALSE(parseCommand("  "));
    EXPECT_EQ(idFrom("CMD_12", "CMD_"), 12u);
    EXPECT_FALSE(idFrom("CMD_", "CMD_"));
    EXPECT_FALSE(idFrom("CMD_1x", "CMD_"));
    EXPECT_FALSE(idFrom("CMD_0", "CMD_"));
    EXPECT_FALSE(idFrom("CMD_99999999999", "CMD_"));
    const Reply r{Outcome::Limit, 1.25, "alpha out of range"};
    const Reply r2 = decodeReply(encodeReply(r));
    EXPECT_EQ(r2.outcome, Outcome::Limit);
    EXPECT_EQ(r2.deviceTimeS, 1.25);
    EXPECT_EQ(r2.reason, "alpha out of range");
    IgtlStatus wrongCode = encodeReply(r);
    wrongCode.code = 1;
    EXPECT_THROW(decodeReply(wrongCode), Failure);
}

// The client drives the served simulator; the same motions on an in-process twin give the
// same results (outcome, reason, completion time) and the same true joints, refusals included.
TEST(IgtlRobot, DrivesTheServedSimulatorExactlyAsInProcess) {
    const Scenario sc = loadScenario("skewed");
    SimulatedWorld local(sc, 3);
    SimulatedWorld served(sc, 3);
    local.connectAndEnable();
    (void)served.robot().request(DeviceRequest::Connect);
    IgtlRobotServerConfig scfg;
    scfg.port = 0;
    IgtlRobotServer server(served.robot(), scfg);
    server.start();
    IgtlRobotClient robot(clientFor(server.port()));
    ASSERT_TRUE(robot.request(DeviceRequest::Connect).ok()) << robot.fault().message();
    EXPECT_EQ(robot.robotHello().rfind(kProtocol, 0), 0u) << robot.robotHello();
    EXPECT_EQ(robot.state(), DeviceState::Connected);
    const MotionResult early = robot.rotate(1, 1);
    EXPECT_EQ(early.outcome, MotionOutcome::RefusedNotEnabled);  // refused before any byte
    ASSERT_TRUE(robot.request(DeviceRequest::Enable).ok()) << robot.fault().message();
    EXPECT_EQ(served.robot().state(), DeviceState::Enabled);

    auto both = [&](const std::function<MotionResult(Robot&)>& f) {
        const MotionResult a = f(local.robot());
        const MotionResult b = f(robot);
        EXPECT_EQ(a.outcome, b.outcome);
        EXPECT_EQ(a.reason, b.reason);
        EXPECT_EQ(a.completedAtS, b.completedAtS);
        EXPECT_TRUE(sameJoints(local.joints(), served.joints()));
        return b;
    };
    EXPECT_TRUE(both([](Robot& r) { return r.moveStage(Vector3d(1.0 / 3.0, -2, 0.5)); }).ok());
    EXPECT_TRUE(both([](Robot& r) { return r.rotate(0.123456789, -3); }).ok());
    const MotionResult lim = both([](Robot& r) { return r.rotate(500, 0); });
    EXPECT_EQ(lim.outcome, MotionOutcome::RefusedLimit);
    EXPECT_FALSE(lim.reason.empty());
    EXPECT_EQ(robot.state(), DeviceState::Enabled);  // a limit refusal is not a fault
    EXPECT_TRUE(both([](Robot& r) { return r.insert(12.5); }).ok());
    EXPECT_EQ(local.clock().nowS(), served.clock().nowS());
    EXPECT_EQ(server.motionsExecuted(), 4u);

    // Disconnecting leaves the robot disabled.
    EXPECT_TRUE(robot.request(DeviceRequest::Disconnect).ok());
    for (int i = 0; i < 100 && served.robot().state() == DeviceState::Enabled; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_EQ(served.robot().state(), DeviceState::Connected);
    server.stop();
}

// stop() from another thread ends the motion under way as Stopped; the robot drops to
// Connected and refuses motions until enabled again. The simulated motion is played in real
// time (2 s per step), so the stop certainly lands while it is under way.
TEST(IgtlRobot, StopFromAnotherThreadEndsTheMotion) {
    Scenario sc = loadScenario("default");
    sc.robot.stepTimeS = 2.0;
    SimulatedWorld served(sc, 1);
    (void)served.robot().request(DeviceRequest::Connect);
    DevicePacer pacer(1.0);
    pacer.anchor(served.clock().nowS());
    IgtlRobotServerConfig scfg;
    scfg.port = 0;
    IgtlRobotServer server(served.robot(), scfg, nullptr, &pacer);
    server.start();
    IgtlRobotConfig cfg = clientFor(server.port());
    cfg.resultTimeoutS = 10.0;
    IgtlRobotClient robot(cfg);
    ASSERT_TRUE(robot.request(DeviceRequest::Connect).ok()) << robot.fault().message();
    ASSERT_TRUE(robot.request(DeviceRequest::Enable).ok()) << robot.fault().message();
    std::thread stopper([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        robot.stop();
    });
    const MotionResult r = robot.moveStage(Vector3d(1, 0, 0));
    stopper.join();
    EXPECT_EQ(r.outcome, MotionOutcome::Stopped) << r.reason;
    EXPECT_EQ(robot.state(), DeviceState::Connected);
    EXPECT_EQ(robot.rotate(1, 0).outcome, MotionOutcome::RefusedNotEnabled);
    ASSERT_TRUE(robot.request(DeviceRequest::Enable).ok()) << robot.fault().message();
    EXPECT_EQ(robot.state(), DeviceState::Enabled);
    (void)robot.request(DeviceRequest::Disconnect);
    server.stop();
}

TEST(IgtlRobot, ARobotThatNeverAnswersIsRefusedAtConnect) {
    ScriptedRobot srv;
    IgtlRobotConfig cfg = clientFor(srv.listener.port());
    cfg.ackTimeoutS = 0.2;
    IgtlRobotClient robot(cfg);
    std::thread t([&] {
        if (srv.accept()) srv.nextCommand();  // reads HELLO, answers nothing
    });
    const Status a = robot.request(DeviceRequest::Connect);
    t.join();
    EXPECT_FALSE(a.ok());
    EXPECT_NE(a.message().find("did not acknowledge CMD_1 (HELLO vrcm) within 0.2 s"),
              std::string::npos)
        << a.message();
    EXPECT_EQ(robot.state(), DeviceState::Disconnected);
}

// A robot that acknowledges a motion but never reports its end: the client faults after the
// result timeout, asks the robot to STOP, and refuses every later motion.
TEST(IgtlRobot, ARobotThatStopsAnsweringFaultsTheClient) {
    ScriptedRobot srv;
    IgtlRobotConfig cfg = clientFor(srv.listener.port());
    cfg.resultTimeoutS = 0.3;
    IgtlRobotClient robot(cfg);
    std::atomic<bool> sawStop{false};
    std::thread t([&] {
        if (!srv.accept()) return;
        srv.handshakeAndEnable();
        auto move = srv.nextCommand();
        if (!move) return;
        srv.ack(move->first, move->second);  // ...and then silence
        auto stop = srv.nextCommand(3.0);
        sawStop = stop && stop->second == "STOP";
    });
    ASSERT_TRUE(robot.request(DeviceRequest::Connect).ok()) << robot.fault().message();
    ASSERT_TRUE(robot.request(DeviceRequest::Enable).ok()) << robot.fault().message();
    const MotionResult r = robot.moveStage(Vector3d(1, 2, 3));
    t.join();
    EXPECT_EQ(r.outcome, MotionOutcome::RefusedFault);
    EXPECT_NE(r.reason.find("did not report the end of CMD_3 (MOVE_STAGE 1 2 3) within 0.3 s"),
              std::string::npos)
        << r.reason;
    EXPECT_EQ(robot.state(), DeviceState::Fault);
    EXPECT_TRUE(sawStop.load());
    const MotionResult later = robot.rotate(1, 1);
    EXPECT_EQ(later.outcome, MotionOutcome::RefusedFault);
    EXPECT_TRUE(robot.request(DeviceRequest::Reset).ok());
    EXPECT_EQ(robot.state(), DeviceState::Disconnected);
}

TEST(IgtlRobot, MalformedOrUnexpectedRepliesFaultTheClient) {
    struct Case {
        const char* name;
        std::function<void(ScriptedRobot&, std::uint32_t, const std::string&)> reply;
        const char* expect;
    };
    const std::vector<Case> cases = {
        {"bad CRC",
         [](ScriptedRobot& s, std::uint32_t id, const std::string& text) {
             std::vector<std::uint8_t> b = encodeIgtl(makeString(deviceFor("ACK_", id), text));
             b.back() ^= 0x01;
             s.conn->sendAll(b.data(), b.size(), deadlineIn(1.0));
         },
         "CRC mismatch"},
        {"echo mismatch",
         [](ScriptedRobot& s, std::uint32_t id, const std::string&) {
             s.ack(id, "MOVE_STAGE 9 9 9");
         },
         "but it was 'MOVE_STAGE 1 2 3'"},
        {"unknown id",
         [](ScriptedRobot& s, std::uint32_t, const std::string& text) { s.ack(99, text); },
         "CMD_99, which is not pending"},
        {"unexpected type",
         [](ScriptedRobot& s, std::uint32_t id, const std::string&) {
             sendIgtl(*s.conn, makeTransform(deviceFor("ACK_", id), Pose::Identity()), 1.0);
         },
         "unexpected TRANSFORM 'ACK_3'"},
        {"unknown outcome",
         [](ScriptedRobot& s, std::uint32_t id, const std::string& text) {
             s.ack(id, text);
             sendIgtl(*s.conn,
                      makeStatus(deviceFor("RES_", id), IgtlStatus{1, 0, "maybe", "t=1"}), 1.0);
         },
         "unknown outcome 'maybe'"},
        {"robot closes", [](ScriptedRobot& s, std::uint32_t, const std::string&) { s.conn.reset(); },
         "robot closed the connection"},
        {"absurd body size",
         [](ScriptedRobot& s, std::uint32_t id, const std::string& text) {
             std::vector<std::uint8_t> b = encodeIgtl(makeString(deviceFor("ACK_", id), text));
             b[42] = 0x01;  // 2^56 bytes
             s.conn->sendAll(b.data(), b.size(), deadlineIn(1.0));
         },
         "exceeds the limit"},
        {"truncated header",
         [](ScriptedRobot& s, std::uint32_t id, const std::string& text) {
             std::vector<std::uint8_t> b = encodeIgtl(makeString(deviceFor("ACK_", id), text));
             s.conn->sendAll(b.data(), 40, deadlineIn(1.0));
             s.conn.reset();
         },
         "truncated OpenIGTLink header"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        ScriptedRobot srv;
        IgtlRobotClient robot(clientFor(srv.listener.port()));
        std::thread t([&] {
            if (!srv.accept()) return;
            srv.handshakeAndEnable();
            auto move = srv.nextCommand();
            if (move) c.reply(srv, move->first, move->second);
            srv.nextCommand(0.5);  // let the client see it before the script ends
        });
        ASSERT_TRUE(robot.request(DeviceRequest::Connect).ok()) << robot.fault().message();
        ASSERT_TRUE(robot.request(DeviceRequest::Enable).ok()) << robot.fault().message();
        const MotionResult r = robot.moveStage(Vector3d(1, 2, 3));
        t.join();
        EXPECT_EQ(r.outcome, MotionOutcome::RefusedFault);
        EXPECT_EQ(robot.state(), DeviceState::Fault);
        EXPECT_NE(robot.fault().message().find(c.expect), std::string::npos) << robot.fault().message();
    }
}

// The server executes nothing from a malformed or unexpected message: it ends the session and
// leaves the robot stopped and disabled; the true joints never change.
TEST(IgtlRobotServer, MalformedCommandsNeverMoveTheRobot) {
    struct Case {
        const char* name;
        std::function<void(RawController&)> send;
        bool sessionEnds;
    };
    const std::vector<Case> cases = {
        {"bad CRC",
         [](RawController& r) {
             std::vector<std::uint8_t> b =
                 encodeIgtl(makeString(deviceFor("CMD_", r.id++), "MOVE_STAGE 5 0 0"));
             b[b.size() - 2] ^= 0x10;
             r.c.sendAll(b.data(), b.size(), deadlineIn(1.0));
         },
         true},
        {"truncated body",
         [](RawController& r) {
             std::vector<std::uint8_t> b =
                 encodeIgtl(makeString(deviceFor("CMD_", r.id++), "MOVE_STAGE 5 0 0"));
             r.c.sendAll(b.data(), b.size() - 3, deadlineIn(1.0));
         },
         true},
        {"absurd body size",
         [](RawController& r) {
             std::vector<std::uint8_t> b =
                 encodeIgtl(makeString(deviceFor("CMD_", r.id++), "MOVE_STAGE 5 0 0"));
             b[43] = 0x40;
             r.c.sendAll(b.data(), b.size(), deadlineIn(1.0));
         },
         true},
        {"unknown type",
         [](RawController& r) {
             IgtlMessage m = makeString(deviceFor("CMD_", r.id++), "MOVE_STAGE 5 0 0");
             m.type = "MOVE";
             sendIgtl(r.c, m, 1.0);
         },
         true},
        {"not a command name",
         [](RawController& r) { sendIgtl(r.c, makeString("MOVE_NOW", "MOVE_STAGE 5 0 0"), 1.0); },
         true},
        {"bad command text",
         [](RawController& r) {
             r.command("MOVE_STAGE 5 nan 0");
             EXPECT_EQ(r.resultOfLast().outcome, Outcome::BadCommand);
         },
         false},
    };
    const Scenario sc = loadScenario("default");
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        SimulatedWorld world(sc, 1);
        world.connectAndEnable();
        IgtlRobotServerConfig scfg;
        scfg.port = 0;
        scfg.messageTimeoutS = 0.3;
        IgtlRobotServer server(world.robot(), scfg);
        std::vector<std::string> log;
        std::mutex logMu;
        server.log = [&](const std::string& l) {
            std::lock_guard<std::mutex> lk(logMu);
            log.push_back(l);
        };
        server.start();
        const JointValues before = world.joints();
        RawController ctl(server.port());
        ctl.command("HELLO test");
        ASSERT_EQ(ctl.resultOfLast().outcome, Outcome::Completed);
        ctl.command("ENABLE");
        ASSERT_EQ(ctl.resultOfLast().outcome, Outcome::Completed);
        c.send(ctl);
        if (c.sessionEnds) {
            EXPECT_TRUE(ctl.closedByServer(3.0));
            for (int i = 0; i < 100 && world.robot().state() == DeviceState::Enabled; ++i) {
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
            }
            EXPECT_EQ(world.robot().state(), DeviceState::Connected);
        }
        EXPECT_TRUE(sameJoints(before, world.joints()));
        EXPECT_EQ(server.motionsExecuted(), 0u);
        server.stop();
        if (c.sessionEnds) {
            std::lock_guard<std::mutex> lk(logMu);
            ASSERT_FALSE(log.empty());
            EXPECT_NE(log.back().find("disconnected"), std::string::npos) << log.back();
        }
    }
}

// The default scenario's simulated robot, connected, served on a free port.
struct ServedDefaultRobot {
    SimulatedWorld world{loadScenario("default"), 1};
    IgtlRobotServer server;
    ServedDefaultRobot() : server(connected(world), anyPort()) { server.start(); }
    static Robot& connected(SimulatedWorld& w) {
        (void)w.robot().request(DeviceRequest::Connect);
        return w.robot();
    }
    static IgtlRobotServerConfig anyPort() {
        IgtlRobotServerConfig c;
        c.port = 0;
        return c;
    }
};

TEST(IgtlRobotServer, OneControllerAtATime) {
    ServedDefaultRobot served;
    IgtlRobotServer& server = served.server;
    IgtlRobotClient first(clientFor(server.port()));
    ASSERT_TRUE(first.request(DeviceRequest::Connect).ok()) << first.fault().message();
    IgtlRobotClient second(clientFor(server.port()));
    const Status a = second.request(DeviceRequest::Connect);
    EXPECT_FALSE(a.ok());
    EXPECT_NE(a.message().find("another controller is connected"), std::string::npos) << a.message();
    EXPECT_TRUE(first.request(DeviceRequest::Enable).ok());
    (void)first.request(DeviceRequest::Disconnect);
    server.stop();
}

// A controller that disconnects and connects again at once (a station's reconnect) is served:
// the server sees the hang-up before the session's reader does, lets that session halt and
// disable the robot, then takes the newcomer instead of refusing it as "another controller".
TEST(IgtlRobotServer, AControllerThatHungUpMakesRoomForTheNextAtOnce) {
    ServedDefaultRobot served;
    IgtlRobotServer& server = served.server;
    for (int i = 0; i < 20; ++i) {
        IgtlRobotClient c(clientFor(server.port()));
        const Status a = c.request(DeviceRequest::Connect);
        ASSERT_TRUE(a.ok()) << "connection " << i << ": " << a.message();
        ASSERT_TRUE(c.request(DeviceRequest::Enable).ok()) << "connection " << i;
        (void)c.request(DeviceRequest::Disconnect);
    }
    EXPECT_EQ(server.sessions(), 20u);
    server.stop();
}

// A session starts disabled whatever the device was left in (issue 12, defect 7: a fresh
// vrcm-sim-server's robot is enabled by its world, and the STATE after HELLO said `enabled`
// where docs/robot-protocol.md shows `connected`).
TEST(IgtlRobotServer, TheStateAfterHelloIsConnectedEvenForAnEnabledDevice) {
    SimulatedWorld world(loadScenario("default"), 1);
    world.connectAndEnable();
    ASSERT_EQ(world.robot().state(), DeviceState::Enabled);
    IgtlRobotServerConfig scfg;
    scfg.port = 0;
    IgtlRobotServer server(world.robot(), scfg);
    server.start();
    RawController raw(server.port());
    raw.command("HELLO test");
    std::optional<StateReport> state;
    for (int i = 0; i < 10 && !state; ++i) {
        IgtlMessage m;
        ASSERT_EQ(readIgtl(raw.c, 2.0, 1.0, 1u << 20, m), IgtlRead::Message);
        if (m.type == "STATUS" && m.deviceName == kStateDevice) state = decodeState(statusOf(m));
    }
    ASSERT_TRUE(state);
    EXPECT_EQ(state->state, DeviceState::Connected);
    raw.command("MOVE_STAGE 1 0 0");
    EXPECT_EQ(raw.resultOfLast().outcome, Outcome::NotEnabled);  // nothing moves before ENABLE
    raw.command("ENABLE");
    EXPECT_EQ(raw.resultOfLast().outcome, Outcome::Completed);
    server.stop();
}
