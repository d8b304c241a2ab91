#include "devices/igtl/server/ServedSimulation.h"

#include <cerrno>
#include <cstdlib>

#include "devices/files/ScenarioFile.h"
#include "devices/igtl/IgtlSimulator.h"
#include "devices/session/Station.h"
#include "devices/sim/CalibrationSimulated.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm {

using robotproto::Command;
using robotproto::Outcome;
using robotproto::Reply;
using robotproto::Verb;

namespace {
// Connected and enabled, whatever the state was (a fault is cleared).
template <class Device>
void ready(Device& d) {
    if (d.state() == DeviceState::Fault) (void)d.request(DeviceRequest::Reset);
    if (d.state() == DeviceState::Disconnected) (void)d.request(DeviceRequest::Connect);
    if (d.state() == DeviceState::Connected) (void)d.request(DeviceRequest::Enable);
}
}  // namespace

ServedSimulation::ServedSimulation(Scenario scenario, unsigned long long seed)
    : sim_(std::move(scenario), seed), hash_(scenarioHash(scenarioToJson(sim_.scenario()))) {
    ready(sim_.tracker());
    ready(sim_.robot());
}

void ServedSimulation::reset(unsigned long long seed) {
    (void)sim_.reset(seed);  // in process: cannot fail
    ready(sim_.tracker());
    ready(sim_.robot());
}

std::string ServedSimulation::helloDetails(const std::string& pace) const {
    std::string name = scenario().name.empty() ? "unnamed" : scenario().name;
    for (char& c : name)
        if (c == ' ' || c == '\t' || c == '=') c = '_';
    return "scenario=" + name + " scenario_hash=" + hash_ + " seed=" + std::to_string(seed()) + " pace=" + pace;
}

Reply ServedSimulation::handle(const Command& c, DevicePacer* pacer) {
    if (c.verb == Verb::SimReset) {
        unsigned long long seed = this->seed();
        if (!c.text.empty()) {
            errno = 0;
            char* end = nullptr;
            seed = std::strtoull(c.text.c_str(), &end, 10);
            if (errno == ERANGE || !end || *end != '\0') {
                return Reply{Outcome::BadCommand, std::nullopt, "SIM_RESET: seed '" + c.text + "' is out of range"};
            }
        }
        reset(seed);
        const double now = sim_.nowS();
        if (pacer) pacer->reanchor(now);
        return Reply{Outcome::Completed, now, "seed=" + std::to_string(seed)};
    }
    const std::shared_ptr<SimulatedWorld> w = world();
    if (c.verb == Verb::SimTruth) {
        IgtlSimulatorLink::Snapshot s;
        s.sensorToTracker = w->sensorToTracker();
        s.rcmToTracker = w->rcmToTracker();
        s.tip = w->tipInTracker();
        s.base = w->baseInTracker();
        s.axis = w->axisInTracker();
        s.joints = w->joints();
        s.stage = w->stageMatrix();
        s.tool = w->trueTool();
        return Reply{Outcome::Completed, w->clock().nowS(), IgtlSimulatorLink::formatSnapshot(s)};
    }
    if (c.verb != Verb::SimCalibrate) {
        return Reply{Outcome::BadCommand, std::nullopt,
                     std::string(robotproto::verbName(c.verb)) + " is not a simulator command"};
    }
    const double t0 = w->clock().nowS();
    WorldCalibration cal;
    if (c.text == "simulate") {
        const CalibrationRun rep = runSimulatedCalibrations(*w);
        // The calibrations took simulated time at once; played in real time, the world
        // continues from their end now (they happened "before", as at a real station).
        if (pacer) pacer->reanchor(w->clock().nowS());
        if (!rep.ok()) return Reply{Outcome::Refused, w->clock().nowS(), rep.status.message()};
        cal.tool = rep.calibration.tool;
        cal.stage = rep.calibration.stage;
        cal.precision = precisionOf(rep);
    } else {
        const CalibrationSet ideal = idealCalibrations(*w);
        cal.tool = ideal.tool;
        cal.stage = ideal.stage;
    }
    cal.simTimeS = w->clock().nowS() - t0;
    return Reply{Outcome::Completed, w->clock().nowS(), IgtlSimulatorLink::formatCalibration(cal)};
}

}  // namespace vrcm
