// IgtlTrackerClient against a scripted server (raw bytes on 127.0.0.1, so malformed input can
// be sent), and against IgtlTrackerServer serving the simulator (sample-for-sample equality
// with the in-process tracker).
#include <gtest/gtest.h>

#include <thread>

#include "devices/igtl/IgtlTracker.h"
#include "control/core/Text.h"
#include "devices/igtl/server/IgtlTrackerServer.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

Pose poseA() {
    return makePose(rotationFromAxisAngleDeg(Vector3d(0.2, -1, 0.5), 63.0), Vector3d(10, 20, -300));
}

// A scripted tracker server: one listener, the current connection.
struct ScriptedServer {
    TcpListener listener = TcpListener::bind("127.0.0.1", 0);
    std::optional<TcpConnection> conn;

    bool accept(double timeoutS = 3.0) {
        conn = listener.accept(timeoutS);
        return conn.has_value();
    }
    void send(const IgtlMessage& m) { sendIgtl(*conn, m, 2.0); }
    void sendBytes(const std::vector<std::uint8_t>& b, std::size_t n) {
        conn->sendAll(b.data(), n, deadlineIn(2.0));
    }
    // True when the client closed its end within timeoutS (reads and discards anything else).
    bool clientClosed(double timeoutS) {
        const Deadline d = deadlineIn(timeoutS);
        std::uint8_t buf[256];
        while (secondsUntil(d) > 0) {
            std::size_t got = 0;
            const ReadStatus r = conn->readExact(buf, sizeof buf, d, got);
            if (r == ReadStatus::Closed) return true;
            if (r == ReadStatus::Timeout) return false;
        }
        return false;
    }
};

IgtlTrackerConfig configFor(const ScriptedServer& s) {
    IgtlTrackerConfig c;
    c.port = s.listener.port();
    c.reconnectMinS = 0.02;
    c.reconnectMaxS = 0.1;
    c.messageTimeoutS = 0.3;
    return c;
}

IgtlMessage transformAt(const Pose& p, double t, const std::string& name = "NeedleToTracker") {
    IgtlMessage m = makeTransform(name, p);
    m.setTimestampS(t);
    return m;
}

Scenario scenarioWith(double dropout) {
    Scenario s = loadScenario("default");
    s.tracker.dropoutProbability = dropout;
    return s;
}

}  // namespace

TEST(IgtlTrackerClient, ReadsPosesTimestampsAndPlusStatus) {
    ScriptedServer srv;
    IgtlTrackerClient t(configFor(srv));
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok()) << t.lastProblem().message();
    ASSERT_TRUE(srv.accept());
    EXPECT_EQ(t.state(), DeviceState::Connected);

    srv.send(transformAt(poseA(), 100.5));
    IgtlMessage other = transformAt(Pose::Identity(), 100.6, "ReferenceToTracker");
    srv.send(other);                                                 // another tool: ignored
    srv.send(makeStatus("NeedleToTracker", IgtlStatus{1, 0, "", "hi"}));  // not a pose: ignored
    IgtlMessage oov = transformAt(poseA(), 100.7);
    oov.headerVersion = 2;
    oov.metadata["TransformStatus"] = "OUT_OF_VIEW";
    srv.send(oov);
    IgtlMessage invalid = transformAt(poseA(), 100.8);
    invalid.headerVersion = 2;
    invalid.metadata["TransformValid"] = "false";
    srv.send(invalid);
    IgtlMessage exact = transformAt(poseA(), 100.9);
    exact.headerVersion = 2;
    exact.metadata["TransformStatus"] = "OK";
    exact.metadata[kMetaVrcmPose] = shortest(poseNumbers(poseA()));
    exact.metadata[kMetaVrcmTime] = shortest(100.9);
    srv.send(exact);
    srv.send(makeTrackingData("Tracker", {IgtlTrackingElement{"Stylus", 2, Pose::Identity(), {}},
                                          IgtlTrackingElement{"NeedleToTracker", 2, poseA(), {}}}));

    auto s1 = t.nextSample(2.0);
    ASSERT_TRUE(s1);
    EXPECT_EQ(s1->status, ToolStatus::Ok);
    EXPECT_DOUBLE_EQ(s1->acquiredAtS, 100.5);
    EXPECT_LT((s1->sensorToTracker.translation() - poseA().translation()).norm(), 1e-4);
    EXPECT_FALSE(s1->sensorToTracker.isApprox(poseA(), 0.0));  // float32 on the wire

    auto s2 = t.nextSample(2.0);
    ASSERT_TRUE(s2);
    EXPECT_EQ(s2->status, ToolStatus::OutOfView);
    EXPECT_TRUE(s2->sensorToTracker.isApprox(Pose::Identity(), 0.0));  // no pose with it
    EXPECT_NEAR(s2->acquiredAtS, 100.7, 1e-9);

    auto s3 = t.nextSample(2.0);
    ASSERT_TRUE(s3);
    EXPECT_EQ(s3->status, ToolStatus::Invalid);

    auto s4 = t.nextSample(2.0);
    ASSERT_TRUE(s4);
    EXPECT_EQ(s4->status, ToolStatus::Ok);
    EXPECT_TRUE(s4->sensorToTracker.isApprox(poseA(), 0.0));  // the exact extension, bit for bit
    EXPECT_EQ(s4->acquiredAtS, 100.9);

    auto s5 = t.nextSample(2.0);  // TDATA element of our tool; no timestamp: reception time
    ASSERT_TRUE(s5);
    EXPECT_EQ(s5->status, ToolStatus::Ok);
    EXPECT_LT((s5->sensorToTracker.translation() - poseA().translation()).norm(), 1e-4);
    EXPECT_GT(s5->acquiredAtS, 1.0e9);  // wall-clock seconds since 1970
    EXPECT_EQ(t.samplesReceived(), 5u);
    EXPECT_TRUE(t.request(DeviceRequest::Disconnect).ok());
    EXPECT_TRUE(srv.clientClosed(2.0));
}

// PlusServer writes a TDATA tool's status under "<tool>Status", one key per element, and no
// "TransformStatus" (vtkPlusIgtlMessageCommon::PackTrackingDataMessage): a MISSING tool's
// matrix must never become a pose.
TEST(IgtlTrackerClient, PlusPerToolStatusInTrackingData) {
    ScriptedServer srv;
    IgtlTrackerClient t(configFor(srv));
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok()) << t.lastProblem().message();
    ASSERT_TRUE(srv.accept());
    auto tdata = [](const char* ours, const char* other, double at) {
        IgtlMessage m = makeTrackingData(
            "TrackedFrame", {IgtlTrackingElement{"StylusToTracker", 2, Pose::Identity(), {}},
                             IgtlTrackingElement{"NeedleToTracker", 2, poseA(), {}}});
        m.headerVersion = 2;
        m.setTimestampS(at);
        if (ours) m.metadata["NeedleToTrackerStatus"] = ours;
        if (other) m.metadata["StylusToTrackerStatus"] = other;
        return m;
    };
    srv.send(tdata("MISSING", "OK", 10.0));           // ours missing, the other tool seen
    srv.send(tdata("OK", "MISSING", 10.1));           // the other tool's status is not ours
    srv.send(tdata("TOOL_OUT_OF_VIEW", "OK", 10.2));  // older PLUS spelling
    srv.send(tdata("out_of_volume", nullptr, 10.3));  // PLUS compares without case
    srv.send(tdata("REQ_TIMEOUT", nullptr, 10.4));    // any other state: not a pose
    IgtlMessage both = tdata("MISSING", nullptr, 10.5);
    both.metadata["TransformStatus"] = "OK";  // the per-tool key is more specific
    srv.send(both);
    const std::vector<ToolStatus> expected = {ToolStatus::Missing,   ToolStatus::Ok,
                                              ToolStatus::OutOfView, ToolStatus::OutOfVolume,
                                              ToolStatus::Invalid,   ToolStatus::Missing};
    for (std::size_t i = 0; i < expected.size(); ++i) {
        SCOPED_TRACE(i);
        const auto s = t.nextSample(2.0);
        ASSERT_TRUE(s);
        EXPECT_EQ(s->status, expected[i]);
        EXPECT_NEAR(s->acquiredAtS, 10.0 + 0.1 * static_cast<double>(i), 1e-6);
        if (expected[i] == ToolStatus::Ok)
            EXPECT_LT((s->sensorToTracker.translation() - poseA().translation()).norm(), 1e-4);
        else
            EXPECT_TRUE(
                s->sensorToTracker.isApprox(Pose::Identity(), 0.0));  // its matrix is not used
    }
    EXPECT_EQ(t.reconnects(), 0u);
}

// Peers skip what they do not use: well-framed messages of unknown types (a PLUS TRACKEDFRAME,
// a vendor's FOOBAR) and messages of other devices whose names are not ASCII keep the link
// open; the samples around them are read as usual.
TEST(IgtlTrackerClient, SkipsWellFramedMessagesItDoesNotNeed) {
    ScriptedServer srv;
    IgtlTrackerClient t(configFor(srv));
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok()) << t.lastProblem().message();
    ASSERT_TRUE(srv.accept());
    srv.send(transformAt(poseA(), 1.0));
    IgtlMessage frame = makeString("TrackedFrame", std::string(5000, 'x'));
    frame.type = "TRACKEDFRAME";
    srv.send(frame);
    IgtlMessage foobar = makeString("NeedleToTracker", "x");
    foobar.type = "FOOBAR";
    foobar.headerVersion = 2;
    foobar.metadata["Vendor"] = "value";
    srv.send(foobar);
    srv.send(
        transformAt(Pose::Identity(), 1.5, "Nadel\xc3\xa4ToTracker"));  // UTF-8 name: another tool
    IgtlMessage image = makeString("Image_Reference", "pixels");
    image.type = "IMAGE";
    srv.send(image);
    srv.send(transformAt(poseA(), 2.0));
    const auto a = t.nextSample(2.0);
    const auto b = t.nextSample(2.0);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->status, ToolStatus::Ok);
    EXPECT_DOUBLE_EQ(a->acquiredAtS, 1.0);
    EXPECT_EQ(b->status, ToolStatus::Ok);
    EXPECT_DOUBLE_EQ(b->acquiredAtS, 2.0);
    EXPECT_EQ(t.reconnects(), 0u);
    EXPECT_EQ(t.samplesReceived(), 2u);
    EXPECT_EQ(t.messagesSkipped(), 2u);  // TRACKEDFRAME and FOOBAR (IMAGE is known, not ours)
    EXPECT_EQ(t.lastSkippedType(), "FOOBAR");
    EXPECT_TRUE(t.lastProblem().ok()) << t.lastProblem().message();
    EXPECT_FALSE(srv.clientClosed(0.2));
}

TEST(IgtlTrackerClient, StaleToolIsOutOfViewNeverAStalePose) {
    ScriptedServer srv;
    IgtlTrackerConfig cfg = configFor(srv);
    cfg.nominalRateHz = 50;  // validity 3 / 50 s
    IgtlTrackerClient t(cfg);
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok());
    ASSERT_TRUE(srv.accept());
    EXPECT_NEAR(t.validityPeriodS(), 0.06, 1e-12);
    srv.send(transformAt(poseA(), 5.0));
    auto s = t.nextSample(2.0);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->status, ToolStatus::Ok);
    // No more updates: the next samples report the tool out of view (link up), with times
    // after the last update, never the old pose again.
    for (int i = 0; i < 3; ++i) {
        auto stale = t.nextSample(5.0);
        ASSERT_TRUE(stale);
        EXPECT_EQ(stale->status, ToolStatus::OutOfView);
        EXPECT_GT(stale->acquiredAtS, 5.0);
        EXPECT_TRUE(stale->sensorToTracker.isApprox(Pose::Identity(), 0.0));
    }
    // The server goes away: the tool is MISSING while the client reconnects.
    srv.conn.reset();
    srv.listener.close();
    bool sawMissing = false;
    for (int i = 0; i < 50 && !sawMissing; ++i) {
        auto m = t.nextSample(5.0);
        ASSERT_TRUE(m);
        sawMissing = m->status == ToolStatus::Missing;
    }
    EXPECT_TRUE(sawMissing);
    EXPECT_FALSE(t.linkUp());
    // The last error is the drop or, later, a failed reconnection attempt.
    EXPECT_TRUE(t.lastProblem().message().find("closed the connection") != std::string::npos ||
                t.lastProblem().message().find("reconnecting: cannot connect") != std::string::npos)
        << t.lastProblem().message();
}

TEST(IgtlTrackerClient, ReconnectsWithBackoffAfterTheServerDrops) {
    ScriptedServer srv;
    IgtlTrackerClient t(configFor(srv));
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok());
    ASSERT_TRUE(srv.accept());
    srv.send(transformAt(poseA(), 1.0));
    ASSERT_TRUE(t.nextSample(2.0));
    srv.conn.reset();  // server closes; the client comes back on its own
    ASSERT_TRUE(srv.accept(3.0));
    srv.send(transformAt(poseA(), 2.0));
    std::optional<TrackerSample> s;
    for (int i = 0; i < 100; ++i) {
        s = t.nextSample(2.0);
        if (s && s->status == ToolStatus::Ok) break;
    }
    ASSERT_TRUE(s);
    EXPECT_EQ(s->status, ToolStatus::Ok);
    EXPECT_DOUBLE_EQ(s->acquiredAtS, 2.0);
    EXPECT_EQ(t.reconnects(), 1u);
}

// Every kind of malformed input closes the connection with a message saying what was wrong;
// no sample comes from it; the client reconnects and reads the next good message.
TEST(IgtlTrackerClient, MalformedInputClosesTheConnectionWithAClearMessage) {
    struct Case {
        const char* name;
        std::function<void(ScriptedServer&)> send;
        const char* expect;
    };
    const std::vector<Case> cases = {
        {"bad CRC",
         [](ScriptedServer& s) {
             std::vector<std::uint8_t> b = encodeIgtl(transformAt(poseA(), 1.0));
             b[kIgtlHeaderSize + 3] ^= 0xff;
             s.sendBytes(b, b.size());
         },
         "CRC mismatch"},
        {"truncated header",
         [](ScriptedServer& s) {
             std::vector<std::uint8_t> b = encodeIgtl(transformAt(poseA(), 1.0));
             s.sendBytes(b, 20);
         },
         "truncated OpenIGTLink header"},
        {"truncated body",
         [](ScriptedServer& s) {
             std::vector<std::uint8_t> b = encodeIgtl(transformAt(poseA(), 1.0));
             s.sendBytes(b, kIgtlHeaderSize + 10);
         },
         "truncated TRANSFORM 'NeedleToTracker'"},
        {"absurd body size",
         [](ScriptedServer& s) {
             std::vector<std::uint8_t> b = encodeIgtl(transformAt(poseA(), 1.0));
             b[42] = 0x7f;  // body size ~ 9e18
             s.sendBytes(b, b.size());
         },
         "exceeds the limit"},
        {"wrong TRANSFORM size",
         [](ScriptedServer& s) {
             IgtlMessage m = transformAt(poseA(), 1.0);
             m.content.resize(40);
             s.send(m);
         },
         "a TRANSFORM has 48"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        ScriptedServer srv;
        IgtlTrackerClient t(configFor(srv));
        ASSERT_TRUE(t.request(DeviceRequest::Connect).ok());
        ASSERT_TRUE(srv.accept());
        c.send(srv);
        EXPECT_TRUE(srv.clientClosed(3.0));
        // The client comes back; a good message after the bad one is read normally.
        ASSERT_TRUE(srv.accept(3.0));
        srv.send(transformAt(poseA(), 7.0));
        std::optional<TrackerSample> s;
        for (int i = 0; i < 100; ++i) {
            s = t.nextSample(2.0);
            if (s && s->status == ToolStatus::Ok) break;
        }
        ASSERT_TRUE(s);
        EXPECT_EQ(s->status, ToolStatus::Ok);
        EXPECT_DOUBLE_EQ(s->acquiredAtS, 7.0);  // nothing came from the malformed message
        EXPECT_EQ(t.samplesReceived(), 1u);
        EXPECT_NE(t.lastProblem().message().find(c.expect), std::string::npos) << t.lastProblem().message();
        (void)t.request(DeviceRequest::Disconnect);
    }
}

TEST(IgtlTrackerClient, NonRigidMatrixIsAnInvalidSampleOnAnOpenLink) {
    ScriptedServer srv;
    IgtlTrackerClient t(configFor(srv));
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok());
    ASSERT_TRUE(srv.accept());
    Pose sheared = poseA();
    sheared.linear()(0, 1) += 0.2;  // no longer a rotation
    srv.send(transformAt(sheared, 1.0));
    srv.send(transformAt(poseA(), 2.0));
    auto bad = t.nextSample(2.0);
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->status, ToolStatus::Invalid);
    EXPECT_NE(t.lastProblem().message().find("not a rotation matrix"), std::string::npos) << t.lastProblem().message();
    auto good = t.nextSample(2.0);
    ASSERT_TRUE(good);
    EXPECT_EQ(good->status, ToolStatus::Ok);
    EXPECT_EQ(t.reconnects(), 0u);
}

TEST(IgtlTrackerClient, LifecycleRequestsFollowTheTable) {
    ScriptedServer srv;
    IgtlTrackerClient t(configFor(srv));
    EXPECT_FALSE(t.nextSample(0.01));  // not connected: nothing
    EXPECT_FALSE(t.request(DeviceRequest::Enable).ok());
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok());
    EXPECT_FALSE(t.request(DeviceRequest::Connect).ok());
    EXPECT_TRUE(t.request(DeviceRequest::Enable).ok());
    EXPECT_TRUE(t.request(DeviceRequest::Fault).ok());
    EXPECT_EQ(t.state(), DeviceState::Fault);
    EXPECT_FALSE(t.nextSample(0.01));
    EXPECT_FALSE(t.request(DeviceRequest::Connect).ok());
    EXPECT_TRUE(t.request(DeviceRequest::Reset).ok());
    EXPECT_EQ(t.state(), DeviceState::Disconnected);
    srv.listener.close();
    const Status a = t.request(DeviceRequest::Connect);
    EXPECT_FALSE(a.ok());
    EXPECT_NE(a.message().find("cannot connect to 127.0.0.1:"), std::string::npos) << a.message();
    EXPECT_EQ(t.state(), DeviceState::Disconnected);
}

// Poll mode against the lockstep server: the served simulator yields exactly the samples the
// same simulator yields in process (status, time and pose bit for bit, dropouts included).
TEST(IgtlTrackerClient, PollModeReproducesTheInProcessTrackerExactly) {
    const Scenario sc = scenarioWith(0.2);
    SimulatedWorld local(sc, 42);
    SimulatedWorld served(sc, 42);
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
    IgtlTrackerClient t(cfg);
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok()) << t.lastProblem().message();
    int dropouts = 0;
    for (int i = 0; i < 300; ++i) {
        // Timeouts shorter than a sample period are part of the protocol too.
        const double timeout = (i % 50 == 49) ? 0.001 : 0.5;
        const auto a = local.tracker().nextSample(timeout);
        const auto b = t.nextSample(timeout);
        ASSERT_EQ(a.has_value(), b.has_value()) << i << " " << t.lastProblem().message();
        if (!a) continue;
        ASSERT_EQ(a->status, b->status) << i;
        ASSERT_EQ(a->acquiredAtS, b->acquiredAtS) << i;
        ASSERT_TRUE(a->sensorToTracker.isApprox(b->sensorToTracker, 0.0)) << i;
        if (a->status == ToolStatus::OutOfView) ++dropouts;
    }
    EXPECT_GT(dropouts, 20);  // the dropout path was exercised (p = 0.2 over 300 samples)
    EXPECT_EQ(local.clock().nowS(), served.clock().nowS());
    (void)t.request(DeviceRequest::Disconnect);
    server.stop();
}

// Stream mode against the streaming server (played 20x faster than real time): the stream is
// the in-process sample sequence, statuses from the metadata.
TEST(IgtlTrackerClient, StreamModeCarriesTheSimulatedSequence) {
    const Scenario sc = scenarioWith(0.3);
    SimulatedWorld local(sc, 7);
    SimulatedWorld served(sc, 7);
    local.connectAndEnable();
    served.connectAndEnable();
    std::vector<TrackerSample> expected;
    for (int i = 0; i < 400; ++i) expected.push_back(*local.tracker().nextSample(1.0));

    std::mutex worldMu;
    DevicePacer pacer(20.0);
    IgtlTrackerServerConfig scfg;
    scfg.port = 0;
    IgtlTrackerServer server(served.tracker(), scfg, &worldMu, &pacer);
    server.start();
    IgtlTrackerConfig cfg;
    cfg.port = server.port();
    // The content is checked here, not the timing: on a loaded machine a wall-clock pause of a
    // few ms (at 20x, 3 update intervals are 1.5 ms) would make the client report a gap as
    // out of view; the validity logic has its own tests.
    cfg.validityFactor = 1000.0;
    IgtlTrackerClient t(cfg);
    ASSERT_TRUE(t.request(DeviceRequest::Connect).ok()) << t.lastProblem().message();
    std::vector<TrackerSample> got;
    while (got.size() < 60) {
        auto s = t.nextSample(3.0);
        ASSERT_TRUE(s) << t.lastProblem().message();
        got.push_back(*s);
    }
    (void)t.request(DeviceRequest::Disconnect);
    server.stop();
    // Samples broadcast before the client connected were not seen; from the first one seen,
    // the sequence is the in-process one.
    std::size_t k = 0;
    while (k < expected.size() && expected[k].acquiredAtS != got[0].acquiredAtS) ++k;
    ASSERT_LT(k + got.size(), expected.size());
    int outOfView = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i].acquiredAtS, expected[k + i].acquiredAtS) << i;
        ASSERT_EQ(got[i].status, expected[k + i].status) << i;
        ASSERT_TRUE(got[i].sensorToTracker.isApprox(expected[k + i].sensorToTracker, 0.0)) << i;
        if (got[i].status == ToolStatus::OutOfView) ++outOfView;
    }
    EXPECT_GT(outOfView, 3);
}
