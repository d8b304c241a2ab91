#include "devices/DeviceFactory.h"

#include <mutex>

#include "devices/igtl/IgtlTransport.h"
#include "devices/sim/SimTransport.h"

namespace vrcm {

namespace {

// The built-in transports, in the order refusals and help list them. A new transport is one
// folder under devices/ and one line here.
std::vector<std::unique_ptr<Transport>> builtinTransports() {
    std::vector<std::unique_ptr<Transport>> t;
    t.push_back(makeSimTransport());
    t.push_back(makeIgtlTransport());
    return t;
}

struct Registry {
    std::mutex mu;
    std::vector<std::unique_ptr<Transport>> transports = builtinTransports();
};

Registry& registry() {
    static Registry r;
    return r;
}

// Two devices of different transports: independent, nothing offered beyond them.
class PairedDeviceSet : public DeviceSet {
public:
    PairedDeviceSet(std::string trackerUrl, std::string robotUrl, std::unique_ptr<Tracker> t,
                    std::unique_ptr<Robot> r)
        : DeviceSet(std::move(trackerUrl), std::move(robotUrl)), tracker_(std::move(t)), robot_(std::move(r)) {}
    Tracker& tracker() override { return *tracker_; }
    Robot& robot() override { return *robot_; }
    std::string description() const override { return "tracker " + trackerUrl() + ", robot " + robotUrl(); }

private:
    std::unique_ptr<Tracker> tracker_;
    std::unique_ptr<Robot> robot_;
};

// The URL split and its transport (BadInput for an unknown scheme or what the transport refuses).
Result<std::pair<DeviceUrl, const Transport*>> resolve(const std::string& text, DeviceRole role) {
    Result<DeviceUrl> u = splitDeviceUrl(text, role);
    if (!u) return u.error();
    const Transport* t = findTransport(u->scheme);
    if (!t) {
        std::string forms;
        Registry& r = registry();
        {
            std::lock_guard<std::mutex> lk(r.mu);
            for (std::size_t i = 0; i < r.transports.size(); ++i) {
                forms += (i == 0 ? "" : i + 1 == r.transports.size() ? " or " : ", ") + r.transports[i]->urlForm();
            }
        }
        return deviceUrlError(role, text, "expected " + forms);
    }
    if (Status s = t->check(*u, role); !s) return s;
    return std::make_pair(*u, t);
}

}  // namespace

Status registerTransport(std::unique_ptr<Transport> transport) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lk(r.mu);
    for (const auto& t : r.transports) {
        if (t->scheme() == transport->scheme()) {
            return Status::badInput("a transport for '" + transport->scheme() + "' is registered already");
        }
    }
    r.transports.push_back(std::move(transport));
    return {};
}

const Transport* findTransport(const std::string& scheme) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lk(r.mu);
    for (const auto& t : r.transports)
        if (t->scheme() == scheme) return t.get();
    return nullptr;
}

std::vector<std::string> transportSchemes() {
    Registry& r = registry();
    std::lock_guard<std::mutex> lk(r.mu);
    std::vector<std::string> out;
    for (const auto& t : r.transports) out.push_back(t->scheme());
    return out;
}

std::string deviceUrlHelp() {
    Registry& r = registry();
    std::lock_guard<std::mutex> lk(r.mu);
    std::string out;
    for (const auto& t : r.transports) out += (out.empty() ? "" : "\n") + t->help();
    return out;
}

Result<DeviceUrl> parseDeviceUrl(const std::string& text, DeviceRole role) {
    auto r = resolve(text, role);
    if (!r) return r.error();
    return r->first;
}

Result<std::unique_ptr<Tracker>> makeTracker(const std::string& url, const DeviceContext& context) {
    auto r = resolve(url, DeviceRole::Tracker);
    if (!r) return r.error();
    return r->second->makeTracker(r->first, context);
}

Result<std::unique_ptr<Robot>> makeRobot(const std::string& url, const DeviceContext& context) {
    auto r = resolve(url, DeviceRole::Robot);
    if (!r) return r.error();
    return r->second->makeRobot(r->first, context);
}

Result<std::unique_ptr<DeviceSet>> makeDevices(const std::string& trackerUrl, const std::string& robotUrl,
                                               const DeviceContext& context) {
    auto t = resolve(trackerUrl, DeviceRole::Tracker);
    if (!t) return t.error();
    auto r = resolve(robotUrl, DeviceRole::Robot);
    if (!r) return r.error();
    const Transport* tt = t->second;
    const Transport* rt = r->second;
    if (tt == rt) return tt->makeDeviceSet(t->first, r->first, context);
    if (!tt->combinesWithOthers() || !rt->combinesWithOthers()) {
        const Transport* lone = tt->combinesWithOthers() ? rt : tt;
        return Error{ErrorKind::BadInput, "tracker '" + trackerUrl + "' and robot '" + robotUrl + "': use " +
                                              lone->urlForm() + " for both or for neither (its tracker and "
                                              "robot are one world)"};
    }
    Result<std::unique_ptr<Tracker>> tracker = tt->makeTracker(t->first, context);
    if (!tracker) return tracker.error();
    Result<std::unique_ptr<Robot>> robot = rt->makeRobot(r->first, context);
    if (!robot) return robot.error();
    return std::unique_ptr<DeviceSet>(std::make_unique<PairedDeviceSet>(
        trackerUrl, robotUrl, std::move(tracker).value(), std::move(robot).value()));
}

// ---- transitional calls (devices/DeviceUrl.h) ----------------------------------------------

DeviceUrl parseTrackerUrl(const std::string& url) { return parseDeviceUrl(url, DeviceRole::Tracker).value(); }
DeviceUrl parseRobotUrl(const std::string& url) { return parseDeviceUrl(url, DeviceRole::Robot).value(); }

std::unique_ptr<Tracker> makeTracker(const DeviceUrl& u) {
    if (u.scheme != "igtl") throw Failure(deviceUrlError(DeviceRole::Tracker, u.text, "not an igtl:// URL"));
    return makeTracker(u.text).value();
}

std::unique_ptr<Robot> makeRobot(const DeviceUrl& u) {
    if (u.scheme != "igtl") throw Failure(deviceUrlError(DeviceRole::Robot, u.text, "not an igtl:// URL"));
    return makeRobot(u.text).value();
}

}  // namespace vrcm
