#pragma once
// The device factory: every tracker, robot and device set is made here from a URL, by the
// transport registered for the URL's scheme (after PLUS's device factory and ros2_control's
// hardware plugins: swapping simulated for real devices is configuration, never an
// `if (simulated)` in a caller).
//
//   DeviceContext ctx;  ctx.scenario = loadScenario("default");  ctx.seed = 3;
//   Result<std::unique_ptr<DeviceSet>> set = makeDevices("sim", "sim", ctx);
//   Result<std::unique_ptr<Tracker>> t = makeTracker("igtl://127.0.0.1/NeedleToTracker");
//   if (!set) report(set.error());             // BadInput naming the URL and the problem
//
// Transports built in: "sim" (devices/sim/SimTransport.h: the in-process simulator; needs
// ctx.scenario) and "igtl" (devices/igtl/IgtlTransport.h: OpenIGTLink trackers such as
// PlusServer, robots speaking docs/robot-protocol.md, and vrcm-sim-server). A transport is one
// folder holding a Transport implementation plus one line in builtinTransports()
// (DeviceFactory.cpp); docs/devices.md, "Adding a transport", walks through one.
//
// A device set is made by one transport when both URLs have its scheme (the pair then shares
// what the transport can offer together: one simulated world, a served simulator's link).
// URLs of two different transports make a set of two independent devices, unless either
// transport refuses to be combined (a simulated device belongs to its own world).
// Threads: every function here may be called from any thread.
#include <memory>
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "devices/DeviceSet.h"
#include "devices/DeviceUrl.h"
#include "devices/Robot.h"
#include "devices/Tracker.h"

namespace vrcm {

class Transport {
public:
    virtual ~Transport() = default;
    // The URL scheme it serves ("sim", "igtl").
    virtual std::string scheme() const = 0;
    // The URL's shape for refusals and help: "'sim'", "igtl://HOST[:PORT]...".
    virtual std::string urlForm() const = 0;
    // Help lines: what each role's URL selects and its options.
    virtual std::string help() const = 0;
    // Checks a URL of this scheme (host, path, options and their values) for a role; nothing
    // is made or connected, so a command can refuse a bad URL before it does any work.
    virtual Status check(const DeviceUrl& url, DeviceRole role) const = 0;
    // Devices, not yet connected. The context carries what the transport may need.
    virtual Result<std::unique_ptr<Tracker>> makeTracker(const DeviceUrl& url,
                                                         const DeviceContext& context) const = 0;
    virtual Result<std::unique_ptr<Robot>> makeRobot(const DeviceUrl& url,
                                                     const DeviceContext& context) const = 0;
    // Both devices from this transport, as one set with what the pair offers together.
    virtual Result<std::unique_ptr<DeviceSet>> makeDeviceSet(const DeviceUrl& tracker,
                                                             const DeviceUrl& robot,
                                                             const DeviceContext& context) const = 0;
    // False when its devices cannot be paired with another transport's (the simulator's
    // tracker and robot are two faces of one world).
    virtual bool combinesWithOthers() const { return true; }
};

// Adds a transport (e.g. from a test or a plug-in). BadInput when its scheme is taken.
Status registerTransport(std::unique_ptr<Transport> transport);
// The transport for a scheme; null when none is registered.
const Transport* findTransport(const std::string& scheme);
// Registered schemes, in registration order.
std::vector<std::string> transportSchemes();

// A URL split (devices/DeviceUrl.h) and checked by its transport. An unknown scheme is
// refused with the shapes every transport accepts: "expected 'sim' or igtl://HOST[:PORT]...".
Result<DeviceUrl> parseDeviceUrl(const std::string& text, DeviceRole role);

Result<std::unique_ptr<Tracker>> makeTracker(const std::string& url, const DeviceContext& context = {});
Result<std::unique_ptr<Robot>> makeRobot(const std::string& url, const DeviceContext& context = {});
Result<std::unique_ptr<DeviceSet>> makeDevices(const std::string& trackerUrl,
                                               const std::string& robotUrl,
                                               const DeviceContext& context = {});

// What the URL fields accept: every transport's help, in registration order.
std::string deviceUrlHelp();

}  // namespace vrcm
