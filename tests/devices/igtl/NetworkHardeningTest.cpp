// Hostile and careless network peers (issue 11, "Network"), every socket on 127.0.0.1:
// a silent connection to the robot port must not hold the one-controller lock; a robot port
// beyond loopback needs the shared secret, which the handshake proves; tracker clients that do
// not read never stall another; idle clients never exhaust the client limit; in lockstep a
// second client cannot change a deterministic run.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

#include "devices/files/ScenarioFile.h"
#include "devices/igtl/IgtlRobot.h"
#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/IgtlTracker.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/igtl/SharedSecret.h"
#include "devices/igtl/server/IgtlRobotServer.h"
#include "devices/igtl/server/IgtlTrackerServer.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;
using namespace vrcm::robotproto;

namespace {

IgtlRobotConfig clientFor(int port) {
    IgtlRobotConfig c;
    c.port = port;
    c.ackTimeoutS = 1.0;
    c.resultTimeoutS = 3.0;
    c.messageTimeoutS = 1.0;
    return c;
}

// Waits (bounded) until `done` holds.
template <class F>
bool eventually(F done, double seconds = 20.0) {
    const Deadline d = deadlineIn(seconds);
    while (!done()) {
        if (secondsUntil(d) < 0) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
}

struct RawController {
    TcpConnection c;
    std::uint32_t id = 1;
    explicit RawController(int port) : c(TcpConnection::connect("127.0.0.1", port, 2.0)) {}
    Reply call(const std::string& text) {
        sendIgtl(c, makeString(deviceFor("CMD_", id++), text), 1.0);
        const std::uint32_t want = id - 1;
        for (;;) {
            IgtlMessage m;
            if (readIgtl(c, 3.0, 1.0, 1u << 20, m) != IgtlRead::Message) throw std::runtime_error("no reply");
            if (m.type == "STATUS" && m.deviceName == deviceFor("RES_", want)) return decodeReply(statusOf(m));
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

std::string secretFile(const std::string& name, const std::string& secret, mode_t mode = 0600) {
    const std::string path = std::string(VRCM_BINARY_DIR) + "/" + name;
    std::ofstream(path) << secret << "\n";
    ::chmod(path.c_str(), mode);
    return path;
}

}  // namespace

// One silent TCP connection used to hold the one-controller lock for ever: now it has
// handshakeTimeoutS to say HELLO, and a controller connects after it.
TEST(NetworkHardening, ASilentConnectionLosesTheRobotWithinTheHandshakeTimeout) {
    SimulatedWorld world(loadScenario("default"), 1);
    (void)world.robot().request(DeviceRequest::Connect);
    IgtlRobotServerConfig scfg;
    scfg.port = 0;
    scfg.handshakeTimeoutS = 0.5;
    IgtlRobotServer server(world.robot(), scfg);
    server.start();
    TcpConnection silent = TcpConnection::connect("127.0.0.1", server.port(), 2.0);
    ASSERT_TRUE(eventually([&] { return server.controllerConnected(); }));
    EXPECT_TRUE(eventually([&] { return !server.controllerConnected(); }));
    IgtlRobotClient ctl(clientFor(server.port()));
    const Status ctlUp = ctl.request(DeviceRequest::Connect);
    EXPECT_EQ(ctl.state(), DeviceState::Connected) << ctlUp.message();
    (void)ctl.request(DeviceRequest::Disconnect);
    server.stop();
}

// Before HELLO nothing is executed, and a connection that talks but never says HELLO is closed
// at the deadline too.
TEST(NetworkHardening, NothingRunsBeforeTheHandshake) {
    SimulatedWorld world(loadScenario("default"), 1);
    world.connectAndEnable();
    IgtlRobotServerConfig scfg;
    scfg.port = 0;
    scfg.handshakeTimeoutS = 1.0;
    IgtlRobotServer server(world.robot(), scfg);
    server.start();
    RawController raw(server.port());
    const Reply r = raw.call("MOVE_STAGE 5 0 0");
    EXPECT_EQ(r.outcome, Outcome::Refused);
    EXPECT_EQ(r.reason, "HELLO first");
    EXPECT_EQ(server.motionsExecuted(), 0u);
    EXPECT_TRUE(raw.closedByServer(10.0));
    server.stop();
}

// Beyond loopback the server refuses to start without a secret (checked before it binds).
TEST(NetworkHardening, ARobotServerBeyondLoopbackNeedsASecret) {
    SimulatedWorld world(loadScenario("default"), 1);
    IgtlRobotServerConfig scfg;
    scfg.host = "0.0.0.0";
    scfg.port = 0;
    IgtlRobotServer server(world.robot(), scfg);
    try {
        server.start();
        FAIL() << "started on 0.0.0.0 without a secret";
    } catch (const Failure& f) {
        EXPECT_EQ(f.kind(), ErrorKind::BadInput);
        EXPECT_NE(std::string(f.what()).find("is not a loopback address"), std::string::npos) << f.what();
    }
}

// With a secret the robot answers HELLO with a nonce and nothing else; only the proof (never the
// secret itself) unlocks it, and a wrong proof ends the session.
TEST(NetworkHardening, TheSharedSecretIsProvedNeverSent) {
    SimulatedWorld world(loadScenario("default"), 1);
    world.connectAndEnable();
    IgtlRobotServerConfig scfg;
    scfg.port = 0;
    scfg.secret = "correct horse battery staple";
    IgtlRobotServer server(world.robot(), scfg);
    server.helloDetails = [] { return std::string("scenario=default"); };
    server.start();

    RawController raw(server.port());
    const Reply hello = raw.call("HELLO raw");
    ASSERT_EQ(hello.outcome, Outcome::Completed);
    EXPECT_EQ(hello.reason.find("scenario="), std::string::npos) << "details before the proof: " << hello.reason;
    const std::size_t at = hello.reason.find("auth=hmac-sha256 nonce=");
    ASSERT_NE(at, std::string::npos) << hello.reason;
    const std::string nonce = hello.reason.substr(at + 23);
    EXPECT_EQ(nonce.size(), 32u);
    const Reply early = raw.call("ENABLE");
    EXPECT_EQ(early.outcome, Outcome::Refused);
    EXPECT_NE(early.reason.find("AUTH first"), std::string::npos);
    const Reply ok = raw.call("AUTH " + authProof(scfg.secret, nonce));
    ASSERT_EQ(ok.outcome, Outcome::Completed) << ok.reason;
    EXPECT_NE(ok.reason.find("scenario=default"), std::string::npos) << ok.reason;
    EXPECT_EQ(raw.call("ENABLE").outcome, Outcome::Completed);
    raw.c.close();
    ASSERT_TRUE(eventually([&] { return !server.controllerConnected(); }));

    // A proof for another nonce (a replayed one) is refused and ends the session.
    RawController replay(server.port());
    ASSERT_EQ(replay.call("HELLO replay").outcome, Outcome::Completed);
    EXPECT_EQ(replay.call("AUTH " + authProof(scfg.secret, nonce)).outcome, Outcome::Refused);
    EXPECT_TRUE(replay.closedByServer(5.0));
    ASSERT_TRUE(eventually([&] { return !server.controllerConnected(); }));

    // The client: no secret, a wrong secret, the secret from a file.
    IgtlRobotClient none(clientFor(server.port()));
    const Status noneUp = none.request(DeviceRequest::Connect);
    EXPECT_EQ(none.state(), DeviceState::Disconnected);
    EXPECT_NE(noneUp.message().find("requires the shared secret"), std::string::npos) << noneUp.message();
    ASSERT_TRUE(eventually([&] { return !server.controllerConnected(); }));
    IgtlRobotConfig wrongCfg = clientFor(server.port());
    wrongCfg.secret = "not the right secret at all";
    IgtlRobotClient wrong(wrongCfg);
    const Status wrongUp = wrong.request(DeviceRequest::Connect);
    EXPECT_EQ(wrong.state(), DeviceState::Disconnected);
    EXPECT_NE(wrongUp.message().find("refused the shared secret"), std::string::npos) << wrongUp.message();
    ASSERT_TRUE(eventually([&] { return !server.controllerConnected(); }));
    IgtlRobotConfig rightCfg = clientFor(server.port());
    rightCfg.secret = readSecretFile(secretFile("secret-ok", scfg.secret)).value();
    IgtlRobotClient right(rightCfg);
    const Status rightUp = right.request(DeviceRequest::Connect);
    ASSERT_EQ(right.state(), DeviceState::Connected) << rightUp.message();
    EXPECT_NE(right.robotHello().find("scenario=default"), std::string::npos) << right.robotHello();
    (void)right.request(DeviceRequest::Enable);
    EXPECT_TRUE(right.moveStage(Vector3d(1, 0, 0)).ok());
    (void)right.request(DeviceRequest::Disconnect);
    server.stop();
}

TEST(NetworkHardening, SecretFilesMustBePrivateAndLongEnough) {
    EXPECT_TRUE(readSecretFile(secretFile("secret-a", "sixteen chars ok")));
    const Result<std::string> open = readSecretFile(secretFile("secret-b", "sixteen chars ok", 0644));
    ASSERT_FALSE(open);
    EXPECT_NE(open.message().find("can be read by others"), std::string::npos) << open.message();
    const Result<std::string> shortOne = readSecretFile(secretFile("secret-c", "short"));
    ASSERT_FALSE(shortOne);
    EXPECT_NE(shortOne.message().find("at least 16 characters"), std::string::npos) << shortOne.message();
    EXPECT_FALSE(readSecretFile(std::string(VRCM_BINARY_DIR) + "/no-such-secret"));
}

TEST(NetworkHardening, Sha256AndHmacMatchTheirPublishedVectors) {
    EXPECT_EQ(toHex(sha256("")), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(toHex(sha256("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(toHex(sha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    EXPECT_EQ(toHex(sha256(std::string(1000000, 'a'))),
              "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    // RFC 4231 test cases 1, 2 and 6.
    EXPECT_EQ(toHex(hmacSha256(std::string(20, '\x0b'), "Hi There")),
              "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
    EXPECT_EQ(toHex(hmacSha256("Jefe", "what do ya want for nothing?")),
              "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
    EXPECT_EQ(toHex(hmacSha256(std::string(131, '\xaa'), "Test Using Larger Than Block-Size Key - Hash Key First")),
              "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
    EXPECT_NE(newNonce(), newNonce());
    EXPECT_TRUE(sameProof("abc", "abc"));
    EXPECT_FALSE(sameProof("abc", "abd"));
    EXPECT_FALSE(sameProof("abc", "ab"));
}

// Six clients that never read used to stall the stream for everyone (the broadcast sent to
// each in turn and waited for each). Each client now has its own queue and writer: the reading
// client gets its samples, in order, while the six hold full buffers, and the non-readers lose
// only their own oldest messages.
TEST(NetworkHardening, ClientsThatDoNotReadNeverStallAReadingClient) {
    Scenario sc = loadScenario("default");
    sc.tracker.dropoutProbability = 0.0;
    SimulatedWorld world(sc, 3);
    world.connectAndEnable();
    std::mutex worldMu;
    IgtlTrackerServerConfig scfg;
    scfg.port = 0;
    scfg.messageTimeoutS = 60.0;  // the old broadcast waited this long on each stuck client
    scfg.stallTimeoutS = 60.0;    // the non-readers stay connected for the whole test
    IgtlTrackerServer server(world.tracker(), scfg, &worldMu);  // no pacer: as fast as it goes
    server.start();
    std::vector<TcpConnection> stuck;
    for (int i = 0; i < 6; ++i) stuck.push_back(TcpConnection::connect("127.0.0.1", server.port(), 2.0));
    ASSERT_TRUE(eventually([&] { return server.clientCount() == 6; }));
    // Let the non-readers' buffers fill up first.
    ASSERT_TRUE(eventually([&] {
        std::uint64_t dropped = 0;
        for (const auto& c : server.clientStats()) dropped += c.dropped;
        return dropped > 0;
    }));
    TcpConnection reader = TcpConnection::connect("127.0.0.1", server.port(), 2.0);
    double last = -1.0;
    int received = 0;
    const Deadline d = deadlineIn(60.0);
    while (received < 3000 && secondsUntil(d) > 0) {
        IgtlMessage m;
        if (readIgtl(reader, 1.0, 5.0, 1u << 20, m) != IgtlRead::Message) continue;
        ASSERT_EQ(m.type, "TRANSFORM");
        ASSERT_GT(m.timestampS(), last);  // in order; a slow reader may lose its own oldest
        last = m.timestampS();
        ++received;
    }
    EXPECT_EQ(received, 3000);
    EXPECT_EQ(server.clientCount(), 7u);
    server.stop();
}

// A client that takes nothing from its socket for stallTimeoutS is dropped; the others stay.
TEST(NetworkHardening, AClientThatStopsReadingIsDroppedAlone) {
    SimulatedWorld world(loadScenario("default"), 3);
    world.connectAndEnable();
    std::mutex worldMu;
    IgtlTrackerServerConfig scfg;
    scfg.port = 0;
    scfg.stallTimeoutS = 2.0;
    DevicePacer pacer(2.0);  // 200 messages a second
    IgtlTrackerServer server(world.tracker(), scfg, &worldMu, &pacer);
    server.start();
    TcpConnection stuck = TcpConnection::connect("127.0.0.1", server.port(), 2.0);
    TcpConnection reader = TcpConnection::connect("127.0.0.1", server.port(), 2.0);
    std::atomic<bool> quit{false};
    std::atomic<int> got{0};
    std::thread t([&] {
        while (!quit.load()) {
            IgtlMessage m;
            try {
                if (readIgtl(reader, 0.1, 5.0, 1u << 20, m) == IgtlRead::Message) ++got;
            } catch (const Failure&) {
                return;
            }
        }
    });
    EXPECT_TRUE(eventually([&] { return server.clientCount() == 1; }, 60.0));
    const int before = got.load();
    EXPECT_TRUE(eventually([&] { return got.load() > before + 100; }, 60.0));
    quit = true;
    t.join();
    server.stop();
}

// Eight clients that connect and say nothing (lockstep: nothing is sent unasked) used to fill
// the client limit for good. With every slot taken, a newcomer evicts the one idle longest.
TEST(NetworkHardening, IdleClientsDoNotExhaustTheClientLimit) {
    Scenario sc = loadScenario("default");
    SimulatedWorld world(sc, 3);
    world.connectAndEnable();
    std::mutex worldMu;
    IgtlTrackerServerConfig scfg;
    scfg.port = 0;
    scfg.pace = IgtlTrackerServerConfig::Pace::Lockstep;
    scfg.idleEvictS = 0.5;
    IgtlTrackerServer server(world.tracker(), scfg, &worldMu);
    server.start();
    std::vector<TcpConnection> idle;
    for (int i = 0; i < 8; ++i) idle.push_back(TcpConnection::connect("127.0.0.1", server.port(), 2.0));
    ASSERT_TRUE(eventually([&] { return server.clientCount() == 8; }));
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    IgtlTrackerConfig cfg;
    cfg.port = server.port();
    cfg.mode = IgtlTrackerConfig::Mode::Poll;
    IgtlTrackerClient t(cfg);
    (void)t.request(DeviceRequest::Connect);
    ASSERT_EQ(t.state(), DeviceState::Connected) << t.lastProblem().message();
    std::optional<TrackerSample> s;
    for (int i = 0; i < 5 && !(s = t.nextSample(0.5)); ++i) {
    }
    ASSERT_TRUE(s) << t.lastProblem().message();
    EXPECT_GE(server.clientsEvicted(), 1u);
    EXPECT_EQ(server.clientCount(), 8u);
    (void)t.request(DeviceRequest::Disconnect);
    server.stop();
}

// Lockstep: the first vrcm poll client drives the world; a second client, polling as hard as it
// can meanwhile, gets its own copies of those samples and cannot change the first one's run.
TEST(NetworkHardening, InLockstepASecondClientCannotChangeTheRun) {
    Scenario sc = loadScenario("default");
    sc.tracker.dropoutProbability = 0.1;
    SimulatedWorld local(sc, 11);
    SimulatedWorld served(sc, 11);
    local.connectAndEnable();
    served.connectAndEnable();
    std::mutex worldMu;
    IgtlTrackerServerConfig scfg;
    scfg.port = 0;
    scfg.pace = IgtlTrackerServerConfig::Pace::Lockstep;
    IgtlTrackerServer server(served.tracker(), scfg, &worldMu);
    server.start();
    IgtlTrackerConfig cfg;
    cfg.port = server.port();
    cfg.mode = IgtlTrackerConfig::Mode::Poll;
    IgtlTrackerClient first(cfg);
    (void)first.request(DeviceRequest::Connect);
    ASSERT_EQ(first.state(), DeviceState::Connected) << first.lastProblem().message();
    ASSERT_TRUE(first.nextSample(0.5).has_value());  // claims the world
    ASSERT_TRUE(local.tracker().nextSample(0.5).has_value());

    IgtlTrackerClient second(cfg);
    (void)second.request(DeviceRequest::Connect);
    ASSERT_EQ(second.state(), DeviceState::Connected) << second.lastProblem().message();
    std::atomic<bool> quit{false};
    std::atomic<int> copies{0};
    std::vector<double> copyTimes;
    std::thread greedy([&] {
        while (!quit.load()) {
            const auto s = second.nextSample(0.05);
            if (s) {
                copyTimes.push_back(s->acquiredAtS);
                ++copies;
            }
        }
    });
    std::vector<double> times;
    for (int i = 0; i < 200; ++i) {
        const double timeout = (i % 40 == 39) ? 0.001 : 0.5;
        const auto a = local.tracker().nextSample(timeout);
        const auto b = first.nextSample(timeout);
        ASSERT_EQ(a.has_value(), b.has_value()) << i << " " << first.lastProblem().message();
        if (!a) continue;
        ASSERT_EQ(a->status, b->status) << i;
        ASSERT_EQ(a->acquiredAtS, b->acquiredAtS) << i;
        ASSERT_TRUE(a->sensorToTracker.isApprox(b->sensorToTracker, 0.0)) << i;
        times.push_back(a->acquiredAtS);
        if (i % 20 == 0) {
            // Robot motions in between, as a run has them.
            ASSERT_EQ(local.robot().moveStage(Vector3d(0.5, 0, 0)).outcome,
                      served.robot().moveStage(Vector3d(0.5, 0, 0)).outcome);
        }
    }
    EXPECT_TRUE(eventually([&] { return copies.load() > 20; }));
    quit = true;
    greedy.join();
    EXPECT_EQ(local.clock().nowS(), served.clock().nowS());
    // Every copy is one of the driver's samples, in order.
    double prev = -1;
    for (double t : copyTimes) {
        EXPECT_GT(t, prev);
        prev = t;
        EXPECT_NE(std::find(times.begin(), times.end(), t), times.end()) << t;
    }
    (void)second.request(DeviceRequest::Disconnect);
    (void)first.request(DeviceRequest::Disconnect);
    server.stop();
}
