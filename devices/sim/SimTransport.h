#pragma once
// The "sim" transport: the in-process simulator (devices/sim/Simulation.h) as devices.
//   sim   (also sim://)   the scenario's simulated world; no host, no options
// The world is built from DeviceContext::scenario (required) with DeviceContext::seed (the
// scenario's own when absent). A device set of "sim" and "sim" is one world: its tracker and
// robot, its ground truth and clock, its simulated person (handHeld()) and its
// SimulatorControl (reset, playback speed); a tracker or robot made alone owns a world of its
// own, and neither combines with another transport's device.
#include <memory>

#include "devices/DeviceFactory.h"

namespace vrcm {

std::unique_ptr<Transport> makeSimTransport();

}  // namespace vrcm
