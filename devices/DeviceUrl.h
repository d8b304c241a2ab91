#pragma once
// Choosing devices by URL, for `vrcm run --tracker URL --robot URL` and the planner's Devices
// panel:
//   sim (or sim://)                      the in-process simulator (the scenario's own world)
//   igtl://HOST[:PORT][/TOOL][?OPTIONS]  an OpenIGTLink tracker (PlusServer, vrcm-sim-server):
//                                        port 18944 and tool NeedleToTracker by default
//   igtl://HOST[:PORT][?OPTIONS]         a robot speaking the vrcm robot protocol
//                                        (docs/robot-protocol.md): port 18946 by default
// Tracker options: mode=stream|poll, rate=HZ (nominal update rate; measured when absent),
//   validity=N (out of view after N missed updates), tdata=0|1 (send STT_TDATA on connecting),
//   timeout=S (connect timeout).
// Robot options: ack_timeout=S, result_timeout=S, timeout=S (connect timeout).
// Unknown options, malformed values, ports outside 1..65535 and empty hosts are refused with a
// DeviceUrlError naming the URL and the problem.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "control/workflow/RunTypes.h"
#include "devices/igtl/IgtlRobot.h"
#include "devices/igtl/IgtlTracker.h"
#include "devices/Robot.h"
#include "devices/files/Scenario.h"
#include "devices/studies/Study.h"
#include "devices/Tracker.h"

namespace vrcm {

class DeviceUrlError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct DeviceUrl {
    enum class Kind { Simulator, Igtl };
    Kind kind = Kind::Simulator;
    std::string host;
    int port = 0;
    std::string name;                           // tracker tool (TRANSFORM device name)
    std::map<std::string, std::string> options;
    std::string text;                           // as given
};

DeviceUrl parseTrackerUrl(const std::string& url);
DeviceUrl parseRobotUrl(const std::string& url);
// The URL of a configuration (round trip with the parsers).
std::string trackerUrlFor(const IgtlTrackerConfig& c);
std::string robotUrlFor(const IgtlRobotConfig& c);

IgtlTrackerConfig trackerConfigFor(const DeviceUrl& u);  // throws DeviceUrlError unless Igtl
IgtlRobotConfig robotConfigFor(const DeviceUrl& u);

// OpenIGTLink devices (not yet connected). "sim" cannot be made here (it needs the scenario's
// SimulatedWorld, which the caller owns): DeviceUrlError.
std::unique_ptr<Tracker> makeTracker(const DeviceUrl& u);
std::unique_ptr<Robot> makeRobot(const DeviceUrl& u);

// `vrcm run` on devices chosen by URL. Both "sim": exactly runSimulated(). Both igtl: the
// devices must be a vrcm-sim-server serving the same scenario (its ground truth gives the
// metrics, its world runs the calibrations); the world is reset with the seed (the scenario's
// when absent), so the run is the in-process run when the server's pace is lockstep and the
// tracker URL has mode=poll. Throws DeviceUrlError for bad URLs and devices that cannot be
// used (unreachable, not a simulator, another scenario); std::invalid_argument for unusable
// parameters, as runSimulated does.
SimulatedRun runOnDeviceUrls(const Scenario& scenario, const RunParameters& params,
                             CalibrationMode calibration, std::optional<unsigned long long> seed,
                             const std::string& trackerUrl, const std::string& robotUrl,
                             const std::function<void(const StepEvent&)>& onEvent = {});

}  // namespace vrcm
