// Device URLs: what they select, and every malformed one refused with a message.
#include <gtest/gtest.h>

#include "devices/DeviceUrl.h"

using namespace vrcm;

namespace {
std::string refusal(const std::function<void()>& f) {
    try {
        f();
    } catch (const DeviceUrlError& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(DeviceUrl, DefaultsAndOptions) {
    const DeviceUrl sim = parseTrackerUrl("sim");
    EXPECT_EQ(sim.kind, DeviceUrl::Kind::Simulator);
    EXPECT_EQ(parseRobotUrl("sim://").kind, DeviceUrl::Kind::Simulator);

    const DeviceUrl t = parseTrackerUrl("igtl://127.0.0.1");
    EXPECT_EQ(t.kind, DeviceUrl::Kind::Igtl);
    EXPECT_EQ(t.port, 18944);
    EXPECT_EQ(t.name, "NeedleToTracker");
    const IgtlTrackerConfig tc = trackerConfigFor(t);
    EXPECT_EQ(tc.mode, IgtlTrackerConfig::Mode::Stream);
    EXPECT_EQ(tc.toolName, "NeedleToTracker");

    const DeviceUrl t2 =
        parseTrackerUrl("igtl://localhost:19000/StylusToTracker?mode=poll&rate=40&tdata=1&validity=5");
    const IgtlTrackerConfig c2 = trackerConfigFor(t2);
    EXPECT_EQ(c2.host, "localhost");
    EXPECT_EQ(c2.port, 19000);
    EXPECT_EQ(c2.toolName, "StylusToTracker");
    EXPECT_EQ(c2.mode, IgtlTrackerConfig::Mode::Poll);
    EXPECT_EQ(c2.nominalRateHz, 40.0);
    EXPECT_TRUE(c2.startTdataStream);
    EXPECT_EQ(c2.validityFactor, 5.0);
    EXPECT_EQ(parseTrackerUrl(trackerUrlFor(c2)).options.at("mode"), "poll");

    const DeviceUrl r = parseRobotUrl("igtl://127.0.0.1?ack_timeout=0.5&result_timeout=30");
    const IgtlRobotConfig rc = robotConfigFor(r);
    EXPECT_EQ(rc.port, 18946);
    EXPECT_EQ(rc.ackTimeoutS, 0.5);
    EXPECT_EQ(rc.resultTimeoutS, 30.0);
    EXPECT_EQ(robotUrlFor(rc), "igtl://127.0.0.1:18946");
    EXPECT_NE(dynamic_cast<IgtlRobotClient*>(makeRobot(r).get()), nullptr);
    EXPECT_NE(dynamic_cast<IgtlTrackerClient*>(makeTracker(t).get()), nullptr);
    EXPECT_THROW(makeRobot(parseRobotUrl("sim")), DeviceUrlError);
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
    };
    for (const Case& c : cases) {
        const std::string e = refusal([&] {
            if (c.robot) {
                parseRobotUrl(c.url);
            } else {
                parseTrackerUrl(c.url);
            }
        });
        EXPECT_NE(e.find(c.expect), std::string::npos) << c.url << " -> '" << e << "'";
        EXPECT_NE(e.find("'" + c.url + "'"), std::string::npos) << e;  // names the URL
    }
}
