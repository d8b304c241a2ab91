// A BRP navigation peer, written from the protocol page (NA-MIC "ProstateBRP OpenIGTLink
// Communication June 2013", Quality Assurance Protocol, and the ProstateBRP QA programs), running
// the published test sequences over a real socket against vrcm's endpoint (BrpServer) on a
// simulated station (the built-in "default" scenario, sim devices, as fast as they go): ACK
// within 100 ms and STATUS within 10 s, the registration and target echoed, an out-of-range
// target refused, MOVE_TO_TARGET converging while CURRENT_POSITION streams, EMERGENCY during
// the motion stopping it for good. Under the sanitizers the ACK bound is 1 s (slower code, not
// a slower protocol); the measured latencies are printed either way.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

#include "app/planner/PlanGeometry.h"
#include "devices/DeviceFactory.h"
#include "devices/brp/BrpServer.h"
#include "devices/brp/BrpStation.h"
#include "devices/files/ScenarioFile.h"
#include "devices/slicer/SlicerLink.h"
#include "tests/devices/brp/BrpNavigationPeer.h"

using namespace vrcm;
using namespace vrcm::brptest;

namespace {

// The endpoint as `vrcm serve-brp --scenario default --port 0` assembles it.
struct Endpoint {
    Scenario scenario = loadScenario("default");
    std::unique_ptr<DeviceSet> devices;
    std::unique_ptr<BrpStation> station;
    std::unique_ptr<BrpProtocol> protocol;
    std::unique_ptr<BrpServer> server;
    std::vector<std::string> log;
    std::mutex logMu;

    explicit Endpoint(CalibrationSource calibration = CalibrationSource::simulate()) {
        DeviceContext ctx;
        ctx.scenario = scenario;
        devices = makeDevices("sim", "sim", ctx).value();
        BrpStationSetup setup;
        setup.calibration = calibration;
        setup.scenarioName = scenario.name;
        setup.reachProblem = [](const RobotSpec& r, const Plan& p) {
            return planReachProblem(r, p);
        };
        station = std::make_unique<BrpStation>(*devices, setup);
        BrpConfig cfg;
        cfg.depthMm = Plan{scenario.plan.entryMm, scenario.plan.targetMm}.depthMm();
        protocol = std::make_unique<BrpProtocol>(*station, cfg);
        BrpServerConfig scfg;
        scfg.port = 0;
        server = std::make_unique<BrpServer>(*protocol, scfg);
        server->log = [this](const std::string& l) {
            std::lock_guard<std::mutex> lk(logMu);
            log.push_back(l);
        };
        server->start();
    }
    ~Endpoint() { server->stop(); }
};

// The server closed the connection: end of stream, or a reset when it closed with our bytes
// unread (both are a close).
bool closedByPeer(TcpConnection& c) {
    IgtlMessage m;
    try {
        return readIgtl(c, 2.0, 1.0, 1u << 20, m) == IgtlRead::Closed;
    } catch (const Failure&) {
        return true;
    }
}

}  // namespace

TEST(BrpQa, NormalOperation) {
    Endpoint ep;
    Navigation nav(ep.server->port());
    upToTarget(nav, ep.scenario);

    // Out of range: +5000 mm along S-I, as the QA program's out-of-range test sends it.
    Pose far = targetInImage(ep.scenario);
    far.translation().z() += 5000.0;
    nav.transform("TGT_0007", far);
    const IgtlStatus refused =
        nav.expectStatus(nav.next(kStatusLimitS), "TARGET", 10, "unreachable");
    EXPECT_EQ(refused.subCode, 3);
    EXPECT_FALSE(refused.text.empty());
    // The reachable target again (a refused target leaves none accepted).
    nav.transform("TGT_0008", targetInImage(ep.scenario));
    nav.expectStatus(nav.next(kStatusLimitS), "TARGET", 1);
    EXPECT_EQ(nav.next(kStatusLimitS).deviceName, "REACHABLE_TARGET");

    nav.command("0009", "MOVE_TO_TARGET");
    int positions = 0;
    IgtlMessage m;
    for (;;) {  // CURRENT_POSITION during the motion, then STATUS
        m = nav.next(60.0);
        if (m.type != "TRANSFORM") break;
        EXPECT_EQ(m.deviceName, "CURRENT_POSITION");
        ++positions;
    }
    const IgtlStatus done = nav.expectStatus(m, "MOVE_TO_TARGET", 1);
    std::printf("MOVE_TO_TARGET: %d CURRENT_POSITION messages; %s\n", positions, done.text.c_str());
    EXPECT_GT(positions, 3);
    const IgtlMessage last = nav.next(kStatusLimitS);
    ASSERT_EQ(last.deviceName, "CURRENT_POSITION");
    // The needle on the target line (the plan's path) as reported, back in the tracker frame:
    // tip at the entry (aligned, not inserted) and pointing along the path.
    const Plan plan{ep.scenario.plan.entryMm, ep.scenario.plan.targetMm};
    const Pose needle = registration().inverse() * transformOf(last);
    const Vector3d tip = needle.translation(), dir = needle.linear().col(2);
    const Vector3d u = plan.direction();
    const double offLineMm = ((tip - plan.entryMm) - (tip - plan.entryMm).dot(u) * u).norm();
    EXPECT_LT(offLineMm, 1.0);
    EXPECT_LT((tip - plan.entryMm).norm(), 1.0);
    EXPECT_LT(angleBetweenDeg(dir, u), RunParameters{}.acceptAngleDeg);
    // The simulator's truth agrees.
    const GroundTruth* truth = ep.devices->truth();
    ASSERT_TRUE(truth);
    EXPECT_LT(angleBetweenDeg(truth->axisInTracker(), u), RunParameters{}.acceptAngleDeg);
    EXPECT_LT((truth->tipInTracker() - plan.entryMm).norm(), 2.0);

    nav.command("0010", "MANUAL");
    nav.expectStatus(nav.next(kStatusLimitS), "MANUAL", 1);
    nav.send(makeGetTransform("CURRENT_POSITION"));
    const IgtlMessage asked = nav.next(kStatusLimitS);
    EXPECT_EQ(asked.type, "TRANSFORM");
    EXPECT_EQ(asked.deviceName, "CURRENT_POSITION");
    EXPECT_EQ(asked.content, last.content);
    nav.command("0011", "STOP");
    nav.expectStatus(nav.next(kStatusLimitS), "STOP", 1);
    nav.command("0012", "EMERGENCY");
    nav.expectStatus(nav.next(kStatusLimitS), "EMERGENCY", 1);
    std::printf("ACK latencies: %zu, max %.2f ms\n", nav.ackLatenciesS.size(),
                nav.maxAckS() * 1000);
}

TEST(BrpQa, EmergencyDuringMotionStopsIt) {
    Endpoint ep(CalibrationSource::ideal());
    Navigation nav(ep.server->port());
    upToTarget(nav, ep.scenario);
    // Real-time pace from here: the motion lasts seconds, long enough to be interrupted.
    ASSERT_TRUE(ep.devices->simulator()->setPlaybackSpeed(1.0).ok());
    nav.command("0007", "MOVE_TO_TARGET");
    int positions = 0;
    while (positions < 3) {
        const IgtlMessage m = nav.next(kStatusLimitS);
        ASSERT_EQ(m.deviceName, "CURRENT_POSITION") << "the motion ended before EMERGENCY";
        ++positions;
    }
    // EMERGENCY while the robot moves: the ACK must not wait behind the motion.
    const auto t0 = std::chrono::steady_clock::now();
    nav.send(makeString("CMD_0008", "EMERGENCY"));
    double ackS = -1;
    bool currentStatus = false;
    for (;;) {
        const IgtlMessage m = nav.next(kStatusLimitS);
        if (m.type == "TRANSFORM") continue;  // positions already under way
        if (m.type == "STRING") {
            ackS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            EXPECT_EQ(m.deviceName, "ACK_0008");
            continue;
        }
        if (m.deviceName == "CURRENT_STATUS") {
            EXPECT_GE(ackS, 0.0) << "STATUS before the ACK";
            nav.expectStatus(m, "CURRENT_STATUS", 1, "EMERGENCY");
            currentStatus = true;
            continue;
        }
        EXPECT_TRUE(currentStatus);
        nav.expectStatus(m, "EMERGENCY", 1);
        break;
    }
    std::printf("EMERGENCY during motion: ACK after %.2f ms\n", ackS * 1000);
    EXPECT_GE(ackS, 0.0);
    EXPECT_LE(ackS, kAckLimitS);
    // No robot motion afterwards: the joints stand still, and a new MOVE_TO_TARGET is refused.
    const GroundTruth* truth = ep.devices->truth();
    ASSERT_TRUE(truth);
    const JointValues before = truth->joints();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    nav.command("0009", "MOVE_TO_TARGET");
    nav.expectStatus(nav.next(kStatusLimitS), "MOVE_TO_TARGET", 13);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const JointValues after = truth->joints();
    EXPECT_EQ(before.stageMm, after.stageMm);
    EXPECT_EQ(before.alphaDeg, after.alphaDeg);
    EXPECT_EQ(before.betaDeg, after.betaDeg);
    EXPECT_EQ(before.depthMm, after.depthMm);
    EXPECT_FALSE(ep.protocol->moving());
}

TEST(BrpQa, TargetingWithoutCalibrationAndMoveWithoutTarget) {
    Endpoint ep(CalibrationSource::ideal());
    Navigation nav(ep.server->port());
    nav.command("0001", "START_UP");
    nav.expectStatus(nav.next(kStatusLimitS), "START_UP", 1);
    nav.command("0005", "TARGETING");
    nav.expectStatus(nav.next(kStatusLimitS), "TARGETING", 13);  // STATUS_NOT_READY
    nav.command("0007", "MOVE_TO_TARGET");
    nav.expectStatus(nav.next(kStatusLimitS), "MOVE_TO_TARGET", 13);
    nav.send(makeString("CMD_0008", "FLY"));  // not a phase: acknowledged, refused, nothing else
    const IgtlMessage ack = nav.next(kStatusLimitS);
    EXPECT_EQ(ack.deviceName, "ACK_0008");
    nav.expectStatus(nav.next(kStatusLimitS), "CURRENT_STATUS", 12, "MOVE_TO_TARGET");
    EXPECT_EQ(ep.protocol->phase(), BrpPhase::MoveToTarget);
}

TEST(BrpQa, OneNavigationClientAtATimeAndGarbageDropsOnlyTheSender) {
    Endpoint ep(CalibrationSource::ideal());
    Navigation first(ep.server->port());
    first.command("1", "PLANNING");
    {
        TcpConnection second = TcpConnection::connect("127.0.0.1", ep.server->port(), 2.0);
        EXPECT_TRUE(closedByPeer(second));  // refused
    }
    EXPECT_EQ(ep.server->clientsRefused(), 1u);
    first.command("2", "CALIBRATION");  // the first one is unaffected
    const char garbage[] = "this is not an OpenIGTLink header at all, not even close to one!!";
    first.conn.sendAll(garbage, sizeof garbage, deadlineIn(1.0));
    EXPECT_TRUE(closedByPeer(first.conn));  // dropped
    for (int i = 0; i < 100 && ep.server->clientConnected(); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    Navigation again(ep.server->port());  // the server goes on
    again.command("3", "PLANNING");
}

// A navigation program that closes and reconnects at once is served, not refused as a second
// client: the server sees the hang-up before its reader does. Each connection's last command is
// answered before it closes.
TEST(BrpQa, AClientThatHungUpMakesRoomForTheNextAtOnce) {
    Endpoint ep(CalibrationSource::ideal());
    for (int i = 0; i < 30; ++i) {
        Navigation nav(ep.server->port());
        nav.command(std::to_string(100 + i), i % 2 ? "PLANNING" : "CALIBRATION");
    }
    EXPECT_EQ(ep.server->clientsRefused(), 0u);
    // A client that is still connected is still refused.
    Navigation first(ep.server->port());
    first.command("1", "PLANNING");
    TcpConnection second = TcpConnection::connect("127.0.0.1", ep.server->port(), 2.0);
    EXPECT_TRUE(closedByPeer(second));
    EXPECT_EQ(ep.server->clientsRefused(), 1u);
}
