#pragma once
// Device URLs, the way a station names its tracker and robot (`vrcm run --tracker URL --robot
// URL`, the planner's Devices panel):
//   SCHEME                              e.g. "sim" (also "sim://")
//   SCHEME://HOST[:PORT][/PATH][?K=V&...]  e.g. igtl://127.0.0.1:18944/NeedleToTracker?mode=poll
// This header splits a URL into those parts and checks what every scheme shares (a port in
// 1..65535, a host of letters, digits, '.', '-', '_', options with values); what a scheme
// accepts beyond that (its options, whether it needs a host) is its transport's business
// (devices/DeviceFactory.h). Every refusal is a BadInput Error naming the role and the URL:
// "tracker URL 'igtl://x:0': port '0' is not in 1..65535".
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/core/Error.h"

namespace vrcm {

enum class DeviceRole { Tracker, Robot };
const char* toString(DeviceRole r);  // "tracker", "robot"

struct DeviceUrl {
    std::string text;                           // as given
    std::string scheme;                         // "sim", "igtl", ...
    bool hasAuthority = false;                  // "SCHEME://..." rather than "SCHEME"
    std::string host;                           // empty when none
    std::optional<int> port;                    // when given
    std::string path;                           // after the first '/' of the authority
    std::map<std::string, std::string> options; // ?K=V&...
};

// The syntax every scheme shares (see above); no transport is consulted.
Result<DeviceUrl> splitDeviceUrl(const std::string& text, DeviceRole role);

// For transports: the refusal of a URL, "ROLE URL 'TEXT': WHY".
Error deviceUrlError(DeviceRole role, const std::string& url, const std::string& why);
// The options not in `known`: a BadInput naming the first unknown one and listing the known.
Status checkOptions(const DeviceUrl& u, DeviceRole role, const std::vector<std::string>& known);
// Option `key` as a positive number, `fallback` when absent.
Result<double> positiveOption(const DeviceUrl& u, DeviceRole role, const std::string& key,
                              double fallback);

// ---- Transitional (issue 9): the planner's and `vrcm run`'s present calls, kept until they
// use devices/DeviceFactory.h (parseDeviceUrl, makeTracker(url, context), makeDevices) and
// devices/session/Station.h. Each throws the Failure the Result-returning call would carry.
class Tracker;
class Robot;
DeviceUrl parseTrackerUrl(const std::string& url);
DeviceUrl parseRobotUrl(const std::string& url);
std::unique_ptr<Tracker> makeTracker(const DeviceUrl& u);
std::unique_ptr<Robot> makeRobot(const DeviceUrl& u);

}  // namespace vrcm
