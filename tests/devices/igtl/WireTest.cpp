// The OpenIGTLink framing layer: what the library encodes we decode (both header versions),
// and every malformed input is refused with a message naming the problem.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "devices/igtl/IgtlWire.h"

#include "control/core/Text.h"

using namespace vrcm;

namespace {

Pose samplePose() {
    return makePose(rotationFromAxisAngleDeg(Vector3d(1, 2, 3), 37.0), Vector3d(12.5, -40.25, 7));
}

// Splits encoded bytes back into header info and body, as the reader does.
IgtlMessage roundTrip(const IgtlMessage& m, std::uint64_t maxBody = kIgtlDefaultMaxBody) {
    const std::vector<std::uint8_t> bytes = encodeIgtl(m);
    const IgtlHeaderInfo h = decodeIgtlHeader(bytes.data(), maxBody);
    EXPECT_EQ(h.bodySize, bytes.size() - kIgtlHeaderSize);
    return decodeIgtlBody(h, std::vector<std::uint8_t>(bytes.begin() + kIgtlHeaderSize, bytes.end()));
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Failure& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Protocol) << e.what();
        return e.what();
    }
    return "";
}

}  // namespace

TEST(IgtlWire, TransformRoundTripVersion1) {
    IgtlMessage m = makeTransform("NeedleToTracker", samplePose());
    m.setTimestampS(1234.5);
    const IgtlMessage r = roundTrip(m);
    EXPECT_EQ(r.type, "TRANSFORM");
    EXPECT_EQ(r.deviceName, "NeedleToTracker");
    EXPECT_EQ(r.headerVersion, 1);
    EXPECT_EQ(r.content.size(), 48u);
    EXPECT_DOUBLE_EQ(r.timestampS(), 1234.5);
    const Pose p = transformOf(r);
    // float32 on the wire: relative 2^-24 on each element.
    EXPECT_LT((p.translation() - samplePose().translation()).cwiseAbs().maxCoeff(), 41.0 * 6e-8 * 2);
    EXPECT_LT((p.linear() - samplePose().linear()).cwiseAbs().maxCoeff(), 1e-6);
    // The decoded rotation is a rotation to double precision (float rounding projected away).
    EXPECT_LT((p.linear().transpose() * p.linear() - Matrix3d::Identity()).cwiseAbs().maxCoeff(),
              1e-14);
}

TEST(IgtlWire, Version2CarriesMetadataAndTheSameContent) {
    IgtlMessage m = makeTransform("NeedleToTracker", samplePose());
    m.headerVersion = 2;
    m.messageId = 77;
    m.metadata["TransformStatus"] = "OUT_OF_VIEW";
    m.metadata["TransformValid"] = "false";
    m.metadata[""] = "";  // an empty key and value are legal
    const IgtlMessage r = roundTrip(m);
    EXPECT_EQ(r.headerVersion, 2);
    EXPECT_EQ(r.messageId, 77u);
    EXPECT_EQ(r.content, makeTransform("NeedleToTracker", samplePose()).content);
    EXPECT_EQ(r.metadata, m.metadata);
}

TEST(IgtlWire, TimestampKeepsSubMicrosecondResolution) {
    IgtlMessage m;
    for (double t : {0.0, 0.04, 1.0 / 3.0, 86400.123456789, 4294967295.5}) {
        m.setTimestampS(t);
        EXPECT_NEAR(m.timestampS(), t, 2.5e-10) << t;
    }
}

TEST(IgtlWire, StringStatusPointsAndTrackingDataRoundTrip) {
    EXPECT_EQ(stringOf(roundTrip(makeString("CMD_1", "MOVE_STAGE 1 -2 3.5"))),
              "MOVE_STAGE 1 -2 3.5");
    IgtlStatus st{8, -5, "limit", "alpha would reach 95 deg (range [-90, 90])"};
    const IgtlStatus s2 = statusOf(roundTrip(makeStatus("RES_1", st)));
    EXPECT_EQ(s2.code, 8);
    EXPECT_EQ(s2.subCode, -5);
    EXPECT_EQ(s2.errorName, "limit");
    EXPECT_EQ(s2.text, st.text);

    IgtlPoint e;
    e.name = "Entry";
    e.group = "Plan";
    e.positionMm = Vector3d(1.5, -2.25, 300);
    e.radiusMm = 2;
    const std::vector<IgtlPoint> pts = pointsOf(roundTrip(makePoints("Entry", {e})));
    ASSERT_EQ(pts.size(), 1u);
    EXPECT_EQ(pts[0].name, "Entry");
    EXPECT_EQ(pts[0].group, "Plan");
    EXPECT_EQ(pts[0].positionMm, e.positionMm);  // exactly representable in float
    EXPECT_EQ(pts[0].radiusMm, 2.0);

    IgtlTrackingElement a{"NeedleToTracker", 2, samplePose(), {}};
    IgtlTrackingElement b{"Other", 2, Pose::Identity(), {}};
    const auto els = trackingDataOf(roundTrip(makeTrackingData("Tracker", {a, b})));
    ASSERT_EQ(els.size(), 2u);
    EXPECT_EQ(els[0].name, "NeedleToTracker");
    EXPECT_TRUE(els[0].problem.empty());
    EXPECT_LT((els[0].pose.translation() - a.pose.translation()).norm(), 1e-4);
    EXPECT_EQ(els[1].name, "Other");
}

TEST(IgtlWire, CorruptBodyFailsTheCrc) {
    std::vector<std::uint8_t> bytes = encodeIgtl(makeTransform("T", samplePose()));
    bytes[kIgtlHeaderSize + 5] ^= 0x40;
    const IgtlHeaderInfo h = decodeIgtlHeader(bytes.data(), kIgtlDefaultMaxBody);
    const std::string e = errorOf([&] {
        decodeIgtlBody(h, std::vector<std::uint8_t>(bytes.begin() + kIgtlHeaderSize, bytes.end()));
    });
    EXPECT_NE(e.find("CRC mismatch"), std::string::npos) << e;
}

TEST(IgtlWire, HeaderChecks) {
    const std::vector<std::uint8_t> good = encodeIgtl(makeString("X", "hello"));
    auto mutate = [&](std::size_t at, std::uint8_t v) {
        std::vector<std::uint8_t> b = good;
        b[at] = v;
        return errorOf([&] { decodeIgtlHeader(b.data(), kIgtlDefaultMaxBody); });
    };
    EXPECT_NE(mutate(1, 7).find("unsupported header version 7"), std::string::npos);
    std::vector<std::uint8_t> noType = good;
    std::fill(noType.begin() + 2, noType.begin() + 14, 0);
    EXPECT_NE(errorOf([&] { decodeIgtlHeader(noType.data(), kIgtlDefaultMaxBody); })
                  .find("empty message type"),
              std::string::npos);
    EXPECT_NE(mutate(3, 0x01).find("non-printable"), std::string::npos);
    EXPECT_NE(mutate(2 + 8, 'Z').find("after its terminating NUL"),
              std::string::npos);  // type "STRING"
    // The device name is an opaque label: any bytes up to its NUL, the rest ignored.
    std::vector<std::uint8_t> named = good;
    named[14] = 0xc3;  // "\xc3\xa4" (UTF-8) instead of "X"
    named[15] = 0xa4;
    named[14 + 8] = 'Z';  // after the NUL
    EXPECT_EQ(decodeIgtlHeader(named.data(), kIgtlDefaultMaxBody).deviceName, "\xc3\xa4");
    // Body size 2^40: refused before any allocation, with both numbers in the message.
    std::vector<std::uint8_t> huge = good;
    for (int i = 0; i < 8; ++i) huge[42 + i] = 0;
    huge[42 + 2] = 1;
    const std::string e = errorOf([&] { decodeIgtlHeader(huge.data(), kIgtlDefaultMaxBody); });
    EXPECT_NE(e.find("body size 1099511627776 bytes exceeds the limit"), std::string::npos) << e;
}

TEST(IgtlWire, MalformedVersion2Framing) {
    IgtlMessage m = makeTransform("T", samplePose());
    m.headerVersion = 2;
    m.metadata["k"] = "v";
    const std::vector<std::uint8_t> good = encodeIgtl(m);
    auto decodeWith = [&](const std::function<void(std::vector<std::uint8_t>&)>& edit) {
        std::vector<std::uint8_t> body(good.begin() + kIgtlHeaderSize, good.end());
        edit(body);
        IgtlHeaderInfo h = decodeIgtlHeader(good.data(), kIgtlDefaultMaxBody);
        h.bodySize = body.size();
        h.crc = 0;  // recomputed below so that only the framing is wrong
        std::vector<std::uint8_t> tmp = body;
        IgtlMessage probe;
        probe.type = "TRANSFORM";
        probe.deviceName = "T";
        probe.content = tmp;
        const std::vector<std::uint8_t> re = encodeIgtl(probe);  // v1: CRC of exactly `body`
        h.crc = decodeIgtlHeader(re.data(), kIgtlDefaultMaxBody).crc;
        return errorOf([&] { decodeIgtlBody(h, body); });
    };
    EXPECT_NE(decodeWith([](auto& b) { b[1] = 4; }).find("extended header size 4"),
              std::string::npos);
    EXPECT_NE(decodeWith([](auto& b) { b[4] = 0x7f; }).find("metadata sizes exceed the body"),
              std::string::npos);
    EXPECT_NE(decodeWith([](auto& b) { b.resize(8); }).find("too short"), std::string::npos);
    // Index count 2 but a header sized for one entry.
    EXPECT_NE(decodeWith([](auto& b) { b[12 + 48 + 1] = 2; }).find("index count 2"),
              std::string::npos);
}

TEST(IgtlWire, TypedContentSizeChecks) {
    IgtlMessage t = makeTransform("T", samplePose());
    t.content.resize(47);
    EXPECT_NE(errorOf([&] { transformOf(t); }).find("a TRANSFORM has 48"), std::string::npos);
    IgtlMessage s = makeString("S", "abc");
    s.content[3] = 200;  // length 200 > content
    EXPECT_NE(errorOf([&] { stringOf(s); }).find("exceeds the content"), std::string::npos);
    IgtlMessage st = makeStatus("S", IgtlStatus{});
    st.content.back() = 'x';
    EXPECT_NE(errorOf([&] { statusOf(st); }).find("not NUL-terminated"), std::string::npos);
    st.content.resize(30);
    EXPECT_NE(errorOf([&] { statusOf(st); }).find("too short"), std::string::npos);
    IgtlMessage td = makeTrackingData("T", {IgtlTrackingElement{"a", 2, samplePose(), {}}});
    td.content.pop_back();
    EXPECT_NE(errorOf([&] { trackingDataOf(td); }).find("70-byte"), std::string::npos);
    EXPECT_NE(errorOf([&] { stringOf(makeStatus("x", IgtlStatus{})); }).find("expected a STRING"),
              std::string::npos);
}

TEST(IgtlWire, NonRigidMatrixIsRefusedNonFiniteToo) {
    IgtlMessage t = makeTransform("T", samplePose());
    // Scale the first rotation column by 1.1 (bytes 0..11 are R11 R21 R31 as big-endian floats).
    for (int i = 0; i < 3; ++i) {
        std::uint8_t* p = t.content.data() + 4 * i;
        std::uint32_t u = (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) |
                          (std::uint32_t(p[2]) << 8) | p[3];
        float f;
        std::memcpy(&f, &u, 4);
        f *= 1.1f;
        std::memcpy(&u, &f, 4);
        p[0] = u >> 24;
        p[1] = (u >> 16) & 0xff;
        p[2] = (u >> 8) & 0xff;
        p[3] = u & 0xff;
    }
    EXPECT_NE(errorOf([&] { transformOf(t); }).find("not a rotation matrix"), std::string::npos);
    IgtlMessage n = makeTransform("T", samplePose());
    n.content[36] = 0x7f;  // TX exponent all ones: NaN or infinity
    n.content[37] = 0xc0;
    EXPECT_NE(errorOf([&] { transformOf(n); }).find("non-finite"), std::string::npos);
}

TEST(IgtlWire, NumbersRoundTripExactlyAndRejectJunk) {
    const std::vector<double> v = {0.1, -1e-300, 1.0 / 3.0, 123456789.123456789,
                                   std::numeric_limits<double>::denorm_min()};
    std::vector<double> back;
    ASSERT_TRUE(parseNumbers(shortest(v), back));
    EXPECT_EQ(back, v);
    double x = 0;
    EXPECT_TRUE(parseNumber("+2.5", x));
    EXPECT_EQ(x, 2.5);
    for (const char* bad : {"", "1,5", "nan", "inf", "1e999", "2.5x", "--1"}) {
        EXPECT_FALSE(parseNumber(bad, x)) << bad;
    }
    Pose p;
    EXPECT_TRUE(poseFromNumbers(poseNumbers(samplePose()), p));
    EXPECT_TRUE(p.isApprox(samplePose(), 0.0));
    std::vector<double> skew = poseNumbers(samplePose());
    skew[0] += 1e-6;
    EXPECT_FALSE(poseFromNumbers(skew, p));
}

TEST(IgtlWire, ReadFromASocketHandlesTruncationAndClose) {
    TcpListener l = TcpListener::bind("127.0.0.1", 0);
    TcpConnection client = TcpConnection::connect("127.0.0.1", l.port(), 2.0);
    std::optional<TcpConnection> server = l.accept(2.0);
    ASSERT_TRUE(server);
    IgtlMessage out;
    EXPECT_EQ(readIgtl(client, 0.05, 1.0, kIgtlDefaultMaxBody, out), IgtlRead::Idle);
    sendIgtl(*server, makeString("A", "one"), 1.0);
    ASSERT_EQ(readIgtl(client, 1.0, 1.0, kIgtlDefaultMaxBody, out), IgtlRead::Message);
    EXPECT_EQ(stringOf(out), "one");
    // 30 bytes of a header, then the peer closes.
    const std::vector<std::uint8_t> b = encodeIgtl(makeString("A", "two"));
    server->sendAll(b.data(), 30, deadlineIn(1.0));
    server->close();
    const std::string e = errorOf([&] { readIgtl(client, 1.0, 1.0, kIgtlDefaultMaxBody, out); });
    EXPECT_NE(e.find("truncated OpenIGTLink header"), std::string::npos) << e;
    EXPECT_NE(e.find("30 of 58 bytes"), std::string::npos) << e;
    EXPECT_EQ(readIgtl(client, 1.0, 1.0, kIgtlDefaultMaxBody, out), IgtlRead::Closed);
}

TEST(IgtlWire, ListenerBindsLoopbackOnlyAndRefusesBadHosts) {
    TcpListener l = TcpListener::bind("127.0.0.1", 0);
    EXPECT_EQ(l.host(), "127.0.0.1");
    EXPECT_GT(l.port(), 0);
    EXPECT_THROW(TcpListener::bind("127.0.0.1", 70000), Failure);
    EXPECT_THROW(TcpListener::bind("127.0.0.1", l.port()), Failure);  // in use
    try {
        TcpConnection::connect("127.0.0.1", 1, 1.0);  // nothing listens on port 1 here
        FAIL() << "connected to port 1";
    } catch (const Failure& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Network);
        EXPECT_NE(std::string(e.what()).find("cannot connect to 127.0.0.1:1"), std::string::npos);
    }
}
