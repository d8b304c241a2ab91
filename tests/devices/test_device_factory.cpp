// The device factory: "sim" made from the context (no caller branches on the simulator), what
// each device set offers, transports registered at run time, pairs of transports.
#include <gtest/gtest.h>

#include "devices/DeviceFactory.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"
#include "tests/devices/plain_transport.h"

using namespace vrcm;
using vrcm::test::PlainTransport;
using vrcm::test::registerPlainTransports;

namespace {

DeviceContext contextFor(const char* scenario, std::optional<unsigned long long> seed = std::nullopt) {
    DeviceContext c;
    c.scenario = loadScenario(scenario);
    c.seed = seed;
    return c;
}

}  // namespace

TEST(DeviceFactory, SimIsMadeFromTheContext) {
    Result<std::unique_ptr<Tracker>> t = makeTracker("sim", contextFor("default", 4));
    ASSERT_TRUE(t) << t.message();
    ASSERT_TRUE((*t)->request(DeviceRequest::Connect).ok());
    const std::optional<TrackerSample> s = (*t)->nextSample(1.0);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->status, ToolStatus::Ok);
    // The sample is the one a world of that scenario and seed gives first.
    SimulatedWorld twin(loadScenario("default"), 4);
    twin.connectAndEnable();
    const std::optional<TrackerSample> u = twin.tracker().nextSample(1.0);
    ASSERT_TRUE(u);
    EXPECT_TRUE(s->sensorToTracker.isApprox(u->sensorToTracker, 0.0));

    Result<std::unique_ptr<Robot>> r = makeRobot("sim://", contextFor("default"));
    ASSERT_TRUE(r) << r.message();
    EXPECT_EQ((*r)->state(), DeviceState::Disconnected);
    EXPECT_FALSE((*r)->rotate(1, 0).ok());  // a device like any other: refused until enabled

    const Result<std::unique_ptr<Tracker>> none = makeTracker("sim");
    ASSERT_FALSE(none);
    EXPECT_EQ(none.error().kind, ErrorKind::BadInput);
    EXPECT_NE(none.message().find("needs a scenario"), std::string::npos) << none.message();
}

TEST(DeviceFactory, ASimulatedSetIsOneWorldAndOffersWhatASimulatorHas) {
    Result<std::unique_ptr<DeviceSet>> made = makeDevices("sim", "sim", contextFor("table1-set1", 2));
    ASSERT_TRUE(made) << made.message();
    DeviceSet& d = **made;
    ASSERT_NE(d.truth(), nullptr);
    ASSERT_NE(d.clock(), nullptr);
    ASSERT_NE(d.handHeld(), nullptr);
    ASSERT_NE(d.simulator(), nullptr);
    ASSERT_NE(d.trackerModel(), nullptr);
    EXPECT_EQ(d.trackerModel()->preset, loadScenario("table1-set1").tracker.preset);
    EXPECT_EQ(d.simulator()->info().scenario, "table1-set1");
    EXPECT_EQ(d.simulator()->info().seed, 2u);
    EXPECT_EQ(d.simulator()->info().scenarioHash, scenarioHash(scenarioToJson(loadScenario("table1-set1"))));
    EXPECT_NE(d.description().find("simulated (table1-set1"), std::string::npos) << d.description();
    EXPECT_TRUE(d.connectsWithoutWaiting());

    ASSERT_TRUE(d.enableRobot()) << "enable connects first";
    EXPECT_EQ(d.robot().state(), DeviceState::Enabled);
    ASSERT_TRUE(d.connectTracker());
    ASSERT_TRUE(d.connectTracker());  // again: a no-op
    // The robot's motion is what the tracker and the truth see: one world.
    const Vector3d tip0 = d.truth()->tipInTracker();
    ASSERT_TRUE(d.robot().moveStage(Vector3d(5, 0, 0)).ok());
    EXPECT_GT((d.truth()->tipInTracker() - tip0).norm(), 4.0);
    EXPECT_GT(d.clock()->nowS(), 0.0);
    d.disconnect();
    EXPECT_EQ(d.robot().state(), DeviceState::Disconnected);
    EXPECT_EQ(d.tracker().state(), DeviceState::Disconnected);
}

TEST(DeviceFactory, ASimulatedDeviceDoesNotPairWithAnotherTransport) {
    const Result<std::unique_ptr<DeviceSet>> mixed =
        makeDevices("sim", "igtl://127.0.0.1:18946", contextFor("default"));
    ASSERT_FALSE(mixed);
    EXPECT_EQ(mixed.error().kind, ErrorKind::BadInput);
    EXPECT_NE(mixed.message().find("use 'sim' for both"), std::string::npos) << mixed.message();
    // Network devices may keep a caller waiting up to their timeouts (nothing is connected here).
    const Result<std::unique_ptr<DeviceSet>> net = makeDevices("igtl://127.0.0.1:1", "igtl://127.0.0.1:1");
    ASSERT_TRUE(net) << net.message();
    EXPECT_FALSE((*net)->connectsWithoutWaiting());
    // Bad URLs are refused before anything is made, naming the role.
    const Result<std::unique_ptr<DeviceSet>> bad = makeDevices("sim", "igtl://127.0.0.1:0", contextFor("default"));
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.message().rfind("robot URL 'igtl://127.0.0.1:0'", 0), 0u) << bad.message();
}

TEST(DeviceFactory, ARegisteredTransportIsUsedByEveryCaller) {
    registerPlainTransports();
    const std::vector<std::string> schemes = transportSchemes();
    ASSERT_GE(schemes.size(), 4u);
    EXPECT_EQ(schemes[0], "sim");
    EXPECT_EQ(schemes[1], "igtl");
    EXPECT_NE(findTransport("plain"), nullptr);
    EXPECT_NE(deviceUrlHelp().find("plain://: plain test devices"), std::string::npos);
    // The same scheme twice is refused.
    const Status again = registerTransport(std::make_unique<PlainTransport>("plain"));
    ASSERT_FALSE(again);
    EXPECT_EQ(again.kind(), ErrorKind::BadInput);
    // Its URLs are checked by it, refusals list every registered form.
    EXPECT_TRUE(parseDeviceUrl("plain://x?colour=red", DeviceRole::Tracker));
    EXPECT_NE(parseDeviceUrl("plain://x?size=2", DeviceRole::Tracker).message().find("unknown option 'size'"),
              std::string::npos);
    EXPECT_NE(parseDeviceUrl("nope://x", DeviceRole::Robot).message().find("expected 'sim', igtl://HOST[:PORT]..., plain:// or other://"),
              std::string::npos)
        << parseDeviceUrl("nope://x", DeviceRole::Robot).message();

    // One transport: its own set. Offers nothing it does not have.
    Result<std::unique_ptr<DeviceSet>> one = makeDevices("plain://a", "plain://b", contextFor("default"));
    ASSERT_TRUE(one) << one.message();
    EXPECT_EQ((*one)->description(), "plain devices");
    EXPECT_EQ((*one)->truth(), nullptr);
    EXPECT_EQ((*one)->clock(), nullptr);
    EXPECT_EQ((*one)->simulator(), nullptr);
    EXPECT_EQ((*one)->handHeld(), nullptr);
    // Two transports that combine: two independent devices.
    Result<std::unique_ptr<DeviceSet>> two = makeDevices("plain://a", "other://b", contextFor("default"));
    ASSERT_TRUE(two) << two.message();
    EXPECT_EQ((*two)->description(), "tracker plain://a, robot other://b");
    EXPECT_EQ((*two)->truth(), nullptr);
    ASSERT_TRUE((*two)->enableRobot());
    EXPECT_TRUE((*two)->robot().rotate(1.0, 0.0).ok());
    EXPECT_EQ((*two)->trackerUrl(), "plain://a");
    EXPECT_EQ((*two)->robotUrl(), "other://b");
}
