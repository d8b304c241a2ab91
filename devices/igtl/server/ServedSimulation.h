#pragma once
// The server side of vrcm-sim-server's simulator extension (docs/robot-protocol.md,
// "Simulator extension"): a scenario's Simulation (devices/sim/Simulation.h, a world SIM_RESET
// replaces behind faces that stay, so the servers keep one Tracker and one Robot), and the
// handler of the SIM_* verbs. A new world's devices are connected and enabled at once (a
// fault is cleared), as the served robot always is between controllers. Every call but
// Robot::stop() must be made with the servers' world mutex held (IgtlTrackerServer /
// IgtlRobotServer do so); stop() is safe from any thread.
#include <memory>
#include <string>

#include "devices/files/Scenario.h"
#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/server/IgtlPacer.h"
#include "devices/sim/Simulation.h"

namespace vrcm {

class SimulatedWorld;

class ServedSimulation {
public:
    ServedSimulation(Scenario scenario, unsigned long long seed);
    Tracker& tracker() { return sim_.tracker(); }
    Robot& robot() { return sim_.robot(); }
    std::shared_ptr<SimulatedWorld> world() const { return sim_.world(); }
    const Scenario& scenario() const { return sim_.scenario(); }
    unsigned long long seed() const { return sim_.seed(); }
    // "scenario=... scenario_hash=... seed=... pace=..." for the HELLO answer.
    std::string helloDetails(const std::string& pace) const;
    // SIM_RESET, SIM_TRUTH, SIM_CALIBRATE. With a pacer, a reset or a calibration re-anchors it.
    robotproto::Reply handle(const robotproto::Command& c, DevicePacer* pacer = nullptr);

private:
    void reset(unsigned long long seed);
    Simulation sim_;
    std::string hash_;
};

}  // namespace vrcm
