// Device URLs: what they select through the igtl transport, and every malformed one refused
// with a message naming the URL.
#include <gtest/gtest.h>

#include "devices/DeviceFactory.h"
#include "devices/igtl/IgtlTransport.h"

using namespace vrcm;

TEST(DeviceUrl, DefaultsAndOptions) {
    const Result<DeviceUrl> sim = parseDeviceUrl("sim", DeviceRole::Tracker);
    ASSERT_TRUE(sim) << sim.message();
    EXPECT_EQ(sim->scheme, "sim");
    EXPECT_EQ(parseDeviceUrl("sim://", DeviceRole::Robot)->scheme, "sim");

    const DeviceUrl t = parseDeviceUrl("igtl://127.0.0.1", DeviceRole::Tracker).value();
    EXPECT_EQ(t.scheme, "igtl");
    const IgtlTrackerConfig tc = igtlTrackerConfig(t).value();
    EXPECT_EQ(tc.port, 18944);
    EXPECT_EQ(tc.mode, IgtlTrackerConfig::Mode::Stream);
    EXPECT_EQ(tc.toolName, "NeedleToTracker");

    const DeviceUrl t2 = parseDeviceUrl(
        "igtl://localhost:19000/StylusToTracker?mode=poll&rate=40&tdata=1&validity=5", DeviceRole::Tracker).value();
    const IgtlTrackerConfig c2 = igtlTrackerConfig(t2).value();
    EXPECT_EQ(c2.host, "localhost");
    EXPECT_EQ(c2.port, 19000);
    EXPECT_EQ(c2.toolName, "StylusToTracker");
    EXPECT_EQ(c2.mode, IgtlTrackerConfig::Mode::Poll);
    EXPECT_EQ(c2.nominalRateHz, 40.0);
    EXPECT_TRUE(c2.startTdataStream);
    EXPECT_EQ(c2.validityFactor, 5.0);
    EXPECT_EQ(parseDeviceUrl(igtlTrackerUrl(c2), DeviceRole::Tracker)->options.at("mode"), "poll");

    const DeviceUrl r = parseDeviceUrl("igtl://127.0.0.1?ack_timeout=0.5&result_timeout=30", DeviceRole::Robot).value();
    const IgtlRobotConfig rc = igtlRobotConfig(r).value();
    EXPECT_EQ(rc.port, 18946);
    EXPECT_EQ(rc.ackTimeoutS, 0.5);
    EXPECT_EQ(rc.resultTimeoutS, 30.0);
    EXPECT_EQ(igtlRobotUrl(rc), "igtl://127.0.0.1:18946");

    // The factory makes the transport's devices (not connected).
    Result<std::unique_ptr<Robot>> robot = makeRobot(r.text);
    ASSERT_TRUE(robot) << robot.message();
    EXPECT_NE(dynamic_cast<IgtlRobotClient*>(robot->get()), nullptr);
    EXPECT_EQ((*robot)->state(), DeviceState::Disconnected);
    Result<std::unique_ptr<Tracker>> tracker = makeTracker(t.text);
    ASSERT_TRUE(tracker) << tracker.message();
    EXPECT_NE(dynamic_cast<IgtlTrackerClient*>(tracker->get()), nullptr);
}

TEST(DeviceUrl, MalformedUrlsAreRefusedWithTheReason) {
    struct Case {
        std::string url;
        bool robot;
        std::string expect;
    };
    const std::vector<Case> cases = {
        {"simulator", false, "expected 'sim' or igtl://"},
        {"http://127.0.0.1", false, "expected 'sim' or igtl://"},
        {"igtl://", false, "no host"},
        {"igtl://:18944", false, "no host"},
        {"igtl://127.0.0.1:0", false, "port '0' is not in 1..65535"},
        {"igtl://127.0.0.1:65536", false, "port '65536' is not in 1..65535"},
        {"igtl://127.0.0.1:12ab", false, "port '12ab'"},
        {"igtl://bad host", false, "not allowed"},
        {"igtl://127.0.0.1/ThisToolNameIsFarTooLong", false, "longer than 20"},
        {"igtl://127.0.0.1?mode=fast", false, "mode='fast' is not stream or poll"},
        {"igtl://127.0.0.1?rate=-3", false, "rate='-3' is not a positive number"},
        {"igtl://127.0.0.1?rate=abc", false, "rate='abc'"},
        {"igtl://127.0.0.1?tdata=yes", false, "tdata='yes' is not 0 or 1"},
        {"igtl://127.0.0.1?speed=2", false, "unknown option 'speed'"},
        {"igtl://127.0.0.1?mode", false, "option 'mode' has no value"},
        {"igtl://127.0.0.1/Tool", true, "a robot URL has no path"},
        {"igtl://127.0.0.1?ack_timeout=0", true, "ack_timeout='0' is not a positive number"},
        {"igtl://127.0.0.1?mode=poll", true, "unknown option 'mode'"},
        {"sim://127.0.0.1", false, "the simulator takes no host"},
        {"sim?x=1", false, "expected 'sim' or igtl://"},
    };
    for (const Case& c : cases) {
        const DeviceRole role = c.robot ? DeviceRole::Robot : DeviceRole::Tracker;
        const Result<DeviceUrl> u = parseDeviceUrl(c.url, role);
        ASSERT_FALSE(u) << c.url;
        EXPECT_EQ(u.error().kind, ErrorKind::BadInput) << c.url;
        const std::string& e = u.message();
        EXPECT_NE(e.find(c.expect), std::string::npos) << c.url << " -> '" << e << "'";
        EXPECT_NE(e.find("'" + c.url + "'"), std::string::npos) << e;  // names the URL
        EXPECT_EQ(e.rfind(toString(role), 0), 0u) << e;                 // and the role
        // The factory refuses the same URL with the same message.
        if (c.robot) {
            EXPECT_EQ(makeRobot(c.url).message(), e);
        } else {
            EXPECT_EQ(makeTracker(c.url).message(), e);
        }
    }
}
