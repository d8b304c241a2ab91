#include "devices/igtl/IgtlTransport.h"

#include "control/core/Text.h"
#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/IgtlSimulator.h"
#include "devices/igtl/SharedSecret.h"

namespace vrcm {

namespace {

constexpr int kTrackerPort = 18944;

Status checkIgtl(const DeviceUrl& u, DeviceRole role) {
    auto fail = [&](const std::string& why) { return Status::failure(deviceUrlError(role, u.text, why)); };
    if (!u.hasAuthority || u.host.empty()) return fail("no host");
    if (role == DeviceRole::Robot) {
        if (!u.path.empty()) return fail("a robot URL has no path");
        return checkOptions(u, role, {"ack_timeout", "result_timeout", "timeout", "secret_file"});
    }
    if (u.path.size() > 20) return fail("tool name longer than 20 characters");
    for (char ch : u.path) {
        if (ch < 0x20 || ch > 0x7e || ch == '/') return fail("tool name '" + u.path + "' is not printable ASCII");
    }
    return checkOptions(u, role, {"mode", "rate", "validity", "tdata", "timeout"});
}

class IgtlDeviceSet : public DeviceSet {
public:
    IgtlDeviceSet(std::string trackerUrl, std::string robotUrl, IgtlTrackerConfig t, IgtlRobotConfig r)
        : DeviceSet(std::move(trackerUrl), std::move(robotUrl)), tracker_(std::move(t)), robot_(std::move(r)) {}
    Tracker& tracker() override { return tracker_; }
    Robot& robot() override { return robot_; }
    std::string description() const override {
        std::string d = "OpenIGTLink: tracker " + trackerUrl() + ", robot " + robotUrl();
        if (link_) d += " (vrcm-sim-server, scenario " + link_->hello().scenario + ")";
        return d;
    }
    const GroundTruth* truth() const override { return link_.get(); }
    const Clock* clock() const override { return link_.get(); }
    SimulatorControl* simulator() override { return link_.get(); }

protected:
    Status robotConnected() override {
        link_.reset();
        if (!parseSimulatorHello(robot_.robotHello())) return {};  // a robot, not a simulator
        link_ = std::make_unique<IgtlSimulatorLink>(robot_);
        if (link_->hello().pace == "lockstep" && tracker_.config().mode != IgtlTrackerConfig::Mode::Poll) {
            link_.reset();
            return Status::badInput("tracker " + trackerUrl() +
                                    ": the simulator runs in lockstep, which sends a sample only when "
                                    "asked: add ?mode=poll");
        }
        return {};
    }

private:
    IgtlTrackerClient tracker_;
    IgtlRobotClient robot_;
    std::unique_ptr<IgtlSimulatorLink> link_;  // declared last: destroyed before the robot
};

class IgtlTransport : public Transport {
public:
    std::string scheme() const override { return "igtl"; }
    std::string urlForm() const override { return "igtl://HOST[:PORT]..."; }
    std::string help() const override {
        return "igtl://HOST[:PORT][/TOOL][?mode=stream|poll&rate=HZ&validity=N&tdata=0|1&timeout=S]: an "
               "OpenIGTLink tracker (port 18944, tool NeedleToTracker by default)\n"
               "igtl://HOST[:PORT][?ack_timeout=S&result_timeout=S&timeout=S&secret_file=FILE]: a robot speaking the vrcm "
               "robot protocol (port 18946 by default); vrcm-sim-server's robot also gives its world's "
               "ground truth";
    }
    Status check(const DeviceUrl& u, DeviceRole role) const override {
        if (role == DeviceRole::Tracker) return igtlTrackerConfig(u).status();
        return igtlRobotConfig(u).status();
    }
    Result<std::unique_ptr<Tracker>> makeTracker(const DeviceUrl& u, const DeviceContext&) const override {
        Result<IgtlTrackerConfig> c = igtlTrackerConfig(u);
        if (!c) return c.error();
        return std::unique_ptr<Tracker>(std::make_unique<IgtlTrackerClient>(*c));
    }
    Result<std::unique_ptr<Robot>> makeRobot(const DeviceUrl& u, const DeviceContext&) const override {
        Result<IgtlRobotConfig> c = igtlRobotConfig(u);
        if (!c) return c.error();
        return std::unique_ptr<Robot>(std::make_unique<IgtlRobotClient>(*c));
    }
    Result<std::unique_ptr<DeviceSet>> makeDeviceSet(const DeviceUrl& t, const DeviceUrl& r,
                                                     const DeviceContext&) const override {
        Result<IgtlTrackerConfig> tc = igtlTrackerConfig(t);
        if (!tc) return tc.error();
        Result<IgtlRobotConfig> rc = igtlRobotConfig(r);
        if (!rc) return rc.error();
        return std::unique_ptr<DeviceSet>(std::make_unique<IgtlDeviceSet>(t.text, r.text, *tc, *rc));
    }
};

}  // namespace

std::unique_ptr<Transport> makeIgtlTransport() { return std::make_unique<IgtlTransport>(); }

Result<IgtlTrackerConfig> igtlTrackerConfig(const DeviceUrl& u) {
    const DeviceRole role = DeviceRole::Tracker;
    if (Status s = checkIgtl(u, role); !s) return s;
    IgtlTrackerConfig c;
    c.host = u.host;
    c.port = u.port.value_or(kTrackerPort);
    c.toolName = u.path.empty() ? "NeedleToTracker" : u.path;
    if (auto it = u.options.find("mode"); it != u.options.end()) {
        if (it->second == "stream") {
            c.mode = IgtlTrackerConfig::Mode::Stream;
        } else if (it->second == "poll") {
            c.mode = IgtlTrackerConfig::Mode::Poll;
        } else {
            return deviceUrlError(role, u.text, "option mode='" + it->second + "' is not stream or poll");
        }
    }
    if (auto it = u.options.find("tdata"); it != u.options.end()) {
        if (it->second != "0" && it->second != "1") {
            return deviceUrlError(role, u.text, "option tdata='" + it->second + "' is not 0 or 1");
        }
        c.startTdataStream = it->second == "1";
    }
    for (auto [key, target] : {std::pair<const char*, double*>{"rate", &c.nominalRateHz},
                               {"validity", &c.validityFactor},
                               {"timeout", &c.connectTimeoutS}}) {
        Result<double> v = positiveOption(u, role, key, *target);
        if (!v) return v.error();
        *target = *v;
    }
    return c;
}

Result<IgtlRobotConfig> igtlRobotConfig(const DeviceUrl& u) {
    const DeviceRole role = DeviceRole::Robot;
    if (Status s = checkIgtl(u, role); !s) return s;
    IgtlRobotConfig c;
    c.host = u.host;
    c.port = u.port.value_or(robotproto::kDefaultPort);
    for (auto [key, target] : {std::pair<const char*, double*>{"ack_timeout", &c.ackTimeoutS},
                               {"result_timeout", &c.resultTimeoutS},
                               {"timeout", &c.connectTimeoutS}}) {
        Result<double> v = positiveOption(u, role, key, *target);
        if (!v) return v.error();
        *target = *v;
    }
    // The shared secret a robot beyond loopback asks for (docs/robot-protocol.md, Security),
    // from a file only: a secret in the URL would show in process lists and logs.
    if (const auto it = u.options.find("secret_file"); it != u.options.end()) {
        Result<std::string> secret = readSecretFile(it->second);
        if (!secret) return Error{secret.error().kind, deviceUrlError(role, u.text, secret.message()).message};
        c.secret = *secret;
    }
    return c;
}

std::string igtlTrackerUrl(const IgtlTrackerConfig& c) {
    std::string s = "igtl://" + c.host + ":" + std::to_string(c.port) + "/" + c.toolName;
    std::string q;
    auto add = [&](const std::string& kv) { q += (q.empty() ? "?" : "&") + kv; };
    if (c.mode == IgtlTrackerConfig::Mode::Poll) add("mode=poll");
    if (c.nominalRateHz > 0) add("rate=" + shortest(c.nominalRateHz));
    if (c.startTdataStream) add("tdata=1");
    return s + q;
}

std::string igtlRobotUrl(const IgtlRobotConfig& c) {
    return "igtl://" + c.host + ":" + std::to_string(c.port);
}

}  // namespace vrcm
