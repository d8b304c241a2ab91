#pragma once
// The "igtl" transport: OpenIGTLink devices.
//   igtl://HOST[:PORT][/TOOL][?OPTIONS]  a tracker (PlusServer, a tracker's own server,
//                                        vrcm-sim-server): port 18944, tool NeedleToTracker
//   igtl://HOST[:PORT][?OPTIONS]         a robot speaking the vrcm robot protocol
//                                        (docs/robot-protocol.md): port 18946
// Tracker options: mode=stream|poll, rate=HZ (nominal update rate; measured when absent),
//   validity=N (out of view after N missed updates), tdata=0|1 (send STT_TDATA on connecting),
//   timeout=S (connect timeout).
// Robot options: ack_timeout=S, result_timeout=S, timeout=S (connect timeout),
// secret_file=FILE (the shared secret a robot beyond loopback requires; SharedSecret.h).
// A device set of two igtl:// URLs is an IgtlTrackerClient and an IgtlRobotClient; when the
// robot turns out to be a vrcm-sim-server (its HELLO answer says so), the set also offers the
// served world's ground truth, clock and SimulatorControl through an IgtlSimulatorLink. A
// lockstep server sends a sample only when asked, so connecting its robot is refused unless
// the tracker URL has mode=poll.
#include <memory>
#include <string>

#include "devices/DeviceFactory.h"
#include "devices/igtl/IgtlRobot.h"
#include "devices/igtl/IgtlTracker.h"

namespace vrcm {

std::unique_ptr<Transport> makeIgtlTransport();

// The client configurations an igtl:// URL selects (BadInput naming the URL otherwise), and
// the URL of a configuration (a round trip with them).
Result<IgtlTrackerConfig> igtlTrackerConfig(const DeviceUrl& u);
Result<IgtlRobotConfig> igtlRobotConfig(const DeviceUrl& u);
std::string igtlTrackerUrl(const IgtlTrackerConfig& c);
std::string igtlRobotUrl(const IgtlRobotConfig& c);

}  // namespace vrcm
