// The Slicer link as a client sees it (our reader here; the upstream ReceiveClient in
// tests/devices/igtl/peers): latest values for late joiners, status metadata with header version 2,
// clients that stop reading or send garbage are dropped alone.
#include <gtest/gtest.h>

#include <map>
#include <thread>

#include "devices/igtl/IgtlWire.h"
#include "devices/slicer/SlicerLink.h"

using namespace vrcm;

namespace {

// Reads messages until `want` returns true for the collected map (type/device -> last message).
std::map<std::string, IgtlMessage> readUntil(
    TcpConnection& c, const std::function<bool(const std::map<std::string, IgtlMessage>&)>& want,
    double timeoutS = 5.0) {
    std::map<std::string, IgtlMessage> got;
    const Deadline d = deadlineIn(timeoutS);
    while (!want(got) && secondsUntil(d) > 0) {
        IgtlMessage m;
        if (readIgtl(c, secondsUntil(d), 1.0, 1u << 20, m) != IgtlRead::Message) break;
        got[m.type + "/" + m.deviceName] = m;
    }
    return got;
}

bool has(const std::map<std::string, IgtlMessage>& m, const std::string& k) {
    return m.count(k) > 0;
}

SlicerLinkConfig anyPort(std::uint16_t headerVersion = 1) {
    SlicerLinkConfig c;
    c.port = 0;
    c.headerVersion = headerVersion;
    c.sendTimeoutS = 0.2;
    return c;
}

}  // namespace

TEST(SlicerLink, LateClientGetsTheLatestOfEveryItem) {
    SlicerLink link(anyPort());
    link.start();
    link.publishPlan(Vector3d(1, 2, 3), Vector3d(4, 5, 6));
    link.publishStatus("aligning", "step 1");
    for (int i = 0; i < 50; ++i) {
        link.publishNeedle(makePose(Matrix3d::Identity(), Vector3d(i, 0, 0)), ToolStatus::Ok, i);
    }
    link.publishStatus("inserting", "depth 10 mm");
    TcpConnection c = TcpConnection::connect("127.0.0.1", link.port(), 2.0);
    auto got = readUntil(c, [](const auto& m) {
        return has(m, "TRANSFORM/NeedleToTracker") && has(m, "POINT/Entry") &&
               has(m, "POINT/Target") && has(m, "STRING/RunStatus") && has(m, "STATUS/RunStatus");
    });
    ASSERT_TRUE(has(got, "TRANSFORM/NeedleToTracker"));
    const IgtlMessage& needle = got["TRANSFORM/NeedleToTracker"];
    EXPECT_EQ(needle.headerVersion, 1);
    EXPECT_EQ(transformOf(needle).translation(), Vector3d(49, 0, 0));  // the latest only
    EXPECT_DOUBLE_EQ(needle.timestampS(), 49.0);
    const auto entry = pointsOf(got["POINT/Entry"]);
    ASSERT_EQ(entry.size(), 1u);
    EXPECT_EQ(entry[0].positionMm, Vector3d(1, 2, 3));
    EXPECT_EQ(entry[0].rgba[1], 255);  // green
    const auto target = pointsOf(got["POINT/Target"]);
    ASSERT_EQ(target.size(), 1u);
    EXPECT_EQ(target[0].positionMm, Vector3d(4, 5, 6));
    EXPECT_EQ(target[0].rgba[0], 255);  // red
    EXPECT_EQ(stringOf(got["STRING/RunStatus"]), "inserting: depth 10 mm");
    const IgtlStatus st = statusOf(got["STATUS/RunStatus"]);
    EXPECT_EQ(st.errorName, "inserting");
    EXPECT_EQ(st.text, "depth 10 mm");
    EXPECT_EQ(st.code, 1);
    // Every message stamped (issue 12, defect 7: POINT, STRING and STATUS carried 0): with the
    // wall clock, seconds since 1970 as OpenIGTLink counts them.
    const double now = SlicerLink::wallClockS();
    for (const char* k : {"POINT/Entry", "POINT/Target", "STRING/RunStatus", "STATUS/RunStatus"}) {
        EXPECT_GT(got[k].timestampS(), now - 60.0) << k;
        EXPECT_LE(got[k].timestampS(), now + 1.0) << k;
    }
    EXPECT_EQ(link.clientCount(), 1u);
    link.stop();
}

TEST(SlicerLink, InvalidPoseOnlyAsStatusMetadata) {
    SlicerLink v1(anyPort(1));
    v1.start();
    TcpConnection c1 = TcpConnection::connect("127.0.0.1", v1.port(), 2.0);
    v1.publishNeedle(Pose::Identity(), ToolStatus::OutOfView, 1.0);  // not sent at all
    v1.publishStatus("aligning", "");
    auto g1 = readUntil(c1, [](const auto& m) { return has(m, "STATUS/RunStatus"); });
    EXPECT_TRUE(has(g1, "STATUS/RunStatus"));
    EXPECT_FALSE(has(g1, "TRANSFORM/NeedleToTracker"));
    v1.stop();

    SlicerLink v2(anyPort(2));
    v2.start();
    TcpConnection c2 = TcpConnection::connect("127.0.0.1", v2.port(), 2.0);
    v2.publishNeedle(Pose::Identity(), ToolStatus::OutOfView, 1.0);
    auto g2 = readUntil(c2, [](const auto& m) { return has(m, "TRANSFORM/NeedleToTracker"); });
    ASSERT_TRUE(has(g2, "TRANSFORM/NeedleToTracker"));
    const IgtlMessage& m = g2["TRANSFORM/NeedleToTracker"];
    EXPECT_EQ(m.headerVersion, 2);
    EXPECT_EQ(m.metadata.at("TransformStatus"), "OUT_OF_VIEW");
    EXPECT_EQ(m.metadata.at("TransformValid"), "false");
    v2.stop();
}

TEST(SlicerLink, PublishStepSendsNeedleFrameAndStatus) {
    SlicerLink link(anyPort());
    link.start();
    TcpConnection c = TcpConnection::connect("127.0.0.1", link.port(), 2.0);
    StepEvent e;
    e.index = 7;
    e.phase = "fine";
    e.action = "rotate";
    e.steps.rotation = 5;
    e.steps.translation = 2;
    e.heuristicValue = 0.0125;
    e.haveMeasurement = true;
    e.measuredTipMm = Vector3d(10, -20, 30);
    e.measuredDirection = Vector3d(0, 1, 1).normalized();
    e.simTimeS = 3.5;
    link.publishStep(e);
    auto got = readUntil(c, [](const auto& m) {
        return has(m, "TRANSFORM/NeedleToTracker") && has(m, "STATUS/RunStatus") &&
               has(m, "STRING/RunStatus");
    });
    ASSERT_TRUE(has(got, "TRANSFORM/NeedleToTracker"));
    const Pose p = transformOf(got["TRANSFORM/NeedleToTracker"]);
    EXPECT_LT((p.translation() - e.measuredTipMm).norm(), 1e-5);
    EXPECT_LT((p.linear().col(2) - e.measuredDirection).norm(), 1e-6);  // +z along the needle
    ASSERT_TRUE(has(got, "STRING/RunStatus"));
    EXPECT_EQ(statusOf(got["STATUS/RunStatus"]).errorName, "fine");
    EXPECT_EQ(stringOf(got["STRING/RunStatus"]),
              "fine: step 7 (rotate): rotation 5, translation 2, heuristic 0.0125");
    // After an insertion the tip is the inserted depth along the needle from the measured
    // (depth 0) tip: at the target, not at the entry.
    e.depthCommandedMm = 80.0;
    e.phase = "insert";
    link.publishStep(e);
    got = readUntil(c, [&](const auto& m) {
        return has(m, "TRANSFORM/NeedleToTracker") &&
               (transformOf(m.at("TRANSFORM/NeedleToTracker")).translation() - e.measuredTipMm)
                       .norm() > 1.0;
    });
    ASSERT_TRUE(has(got, "TRANSFORM/NeedleToTracker"));
    EXPECT_LT((transformOf(got["TRANSFORM/NeedleToTracker"]).translation() -
               (e.measuredTipMm + 80.0 * e.measuredDirection))
                  .norm(),
              1e-5);
    e.finished = true;
    e.status = RunStatus::TrackerLost;
    e.message = "no OK sample for 0.5 s";
    link.publishStep(e);
    got = readUntil(c, [](const auto& m) {
        return has(m, "STATUS/RunStatus") && statusOf(m.at("STATUS/RunStatus")).errorName == "done";
    });
    const IgtlStatus st = statusOf(got["STATUS/RunStatus"]);
    EXPECT_EQ(st.code, 2);  // not OK
    EXPECT_EQ(st.text,
              "tracker-lost after 5 rotation, 2 translation, 0 insertion steps: no OK sample for 0.5 s");
    link.stop();

    // The default header (version 2): a run that lost the tracker shows the needle MISSING, not
    // frozen at its last pose.
    SlicerLinkConfig v2 = anyPort();
    v2.headerVersion = SlicerLinkConfig{}.headerVersion;
    ASSERT_EQ(v2.headerVersion, 2);
    SlicerLink link2(v2);
    link2.start();
    TcpConnection c2 = TcpConnection::connect("127.0.0.1", link2.port(), 2.0);
    link2.publishStep(e);
    got = readUntil(c2, [](const auto& m) { return has(m, "TRANSFORM/NeedleToTracker"); });
    ASSERT_TRUE(has(got, "TRANSFORM/NeedleToTracker"));
    EXPECT_EQ(got["TRANSFORM/NeedleToTracker"].metadata.at("TransformStatus"), "MISSING");
    EXPECT_EQ(got["TRANSFORM/NeedleToTracker"].metadata.at("TransformValid"), "false");
    link2.stop();
}

TEST(SlicerLink, AClientThatSendsGarbageOrStopsReadingIsDroppedAlone) {
    SlicerLinkConfig cfg = anyPort();
    cfg.sendTimeoutS = 1.0;  // the reading client must never stall this long, even on a busy CI
    SlicerLink link(cfg);
    link.start();
    TcpConnection good = TcpConnection::connect("127.0.0.1", link.port(), 2.0);
    TcpConnection garbage = TcpConnection::connect("127.0.0.1", link.port(), 2.0);
    TcpConnection deaf = TcpConnection::connect("127.0.0.1", link.port(), 2.0);
    for (int i = 0; i < 100 && link.clientCount() < 3; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_EQ(link.clientCount(), 3u);
    std::vector<std::uint8_t> junk(58, 0xff);  // header version 65535
    garbage.sendAll(junk.data(), junk.size(), deadlineIn(1.0));
    for (int i = 0; i < 200 && link.clientCount() > 2; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_EQ(link.clientCount(), 2u);
    // The deaf client never reads: once its socket buffers are full, sends to it time out and
    // it is dropped; the good client keeps reading the stream throughout, to the end.
    std::atomic<bool> sawFinal{false};
    std::thread reader([&] {
        const Deadline d = deadlineIn(60.0);
        while (!sawFinal.load() && secondsUntil(d) > 0) {
            IgtlMessage m;
            try {
                const IgtlRead r = readIgtl(good, 0.05, 1.0, 1u << 20, m);
                if (r == IgtlRead::Closed) break;
                if (r == IgtlRead::Message && m.type == "STRING" && stringOf(m) == "done: final") {
                    sawFinal = true;
                }
            } catch (const Failure&) {
                break;
            }
        }
    });
    const Deadline limit = deadlineIn(20.0);
    int i = 0;
    while (link.clientCount() > 1 && secondsUntil(limit) > 0) {
        link.publishNeedle(makePose(Matrix3d::Identity(), Vector3d(i, 0, 0)), ToolStatus::Ok, i);
        link.publishStatus("aligning", std::string(2000, 'x') + std::to_string(i));
        ++i;
        if (i % 64 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    EXPECT_EQ(link.clientCount(), 1u);
    link.publishStatus("done", "final");
    reader.join();
    EXPECT_TRUE(sawFinal.load());  // the good client was never dropped and got the last word
    EXPECT_EQ(link.clientCount(), 1u);
    link.stop();
}

TEST(SlicerLink, ConfigurationAndPortErrors) {
    EXPECT_EQ(slicerLinkConfig("18945").port, 18945);
    EXPECT_EQ(slicerLinkConfig("18945").host, "127.0.0.1");
    EXPECT_EQ(slicerLinkConfig("18945").headerVersion, 2);  // as PlusServer sends
    EXPECT_EQ(slicerLinkConfig("18945/v1").headerVersion, 1);
    EXPECT_EQ(slicerLinkConfig("10.0.0.2:18945/v1").port, 18945);
    EXPECT_EQ(slicerLinkConfig("10.0.0.2:18945/v1").host, "10.0.0.2");
    EXPECT_THROW(slicerLinkConfig("18945/v3"), Failure);
    EXPECT_EQ(slicerLinkConfig("0.0.0.0:0").host, "0.0.0.0");
    EXPECT_THROW(slicerLinkConfig("70000"), Failure);
    EXPECT_THROW(slicerLinkConfig(":5"), Failure);
    EXPECT_THROW(slicerLinkConfig("abc"), Failure);
    SlicerLink a(anyPort());
    a.start();
    SlicerLinkConfig same = anyPort();
    same.port = a.port();
    SlicerLink b(same);
    EXPECT_THROW(b.start(), Failure);  // port in use: Network
    SlicerLinkConfig badName = anyPort();
    badName.needleName = "ANeedleNameLongerThan20";
    SlicerLink c(badName);
    try {
        c.start();
        FAIL() << "a device name longer than 20 characters was accepted";
    } catch (const Failure& f) {
        EXPECT_EQ(f.kind(), ErrorKind::BadInput);
    }
}
