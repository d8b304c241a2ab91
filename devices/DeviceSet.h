#pragma once
// The devices a station works with, as one set: a tracker and a robot, plus whatever else the
// devices can offer. Made by the device factory (devices/DeviceFactory.h) from URLs; used by
// the station builder (devices/session/Station.h), the planner and the command line alike.
// A simulator is one device set among others: it offers more (ground truth, a clock, a
// simulated person for the tool calibrations, reset), and callers use what is offered
// (`if (const GroundTruth* t = devices.truth())`), never "is this the simulator?".
//
//   offered by                  in-process "sim"   vrcm-sim-server (igtl://)   real igtl:// devices
//   truth(), clock()            yes                yes, once the robot is connected   no
//   handHeld()                  yes                no                          no
//   simulator()                 yes                yes, once the robot is connected   no
//   trackerModel(), robotModel() yes               no                          no
//   connectsWithoutWaiting()    yes                no                          no
//
// Lifecycle: a set is made with its devices Disconnected. connectRobot() connects the robot
// and then learns what it offers (vrcm-sim-server announces its simulator in its HELLO
// answer), connectTracker() connects the tracker, enableRobot() enables the robot; each is a
// no-op when already done, and each failure names the device's URL. Threads: as the devices
// themselves (one controlling thread; Robot::stop() and state reads from any thread).
#include <memory>
#include <optional>
#include <string>

#include "control/calibration/Calibration.h"
#include "control/core/Error.h"
#include "devices/Clock.h"
#include "devices/GroundTruth.h"
#include "devices/HandHeldMotion.h"
#include "devices/Robot.h"
#include "devices/Tracker.h"
#include "devices/files/Scenario.h"

namespace vrcm {

// What a transport needs to build its devices beyond the URL. The simulator transport builds
// its world from the scenario (required for "sim") and the seed (the scenario's when absent);
// network transports ignore both.
struct DeviceContext {
    std::optional<Scenario> scenario;
    std::optional<unsigned long long> seed;
};

// What a simulator says about the world it runs.
struct SimulatorInfo {
    std::string scenario;      // the scenario's name
    std::string scenarioHash;  // scenarioHash(scenarioToJson(scenario)), devices/files/ScenarioFile.h
    unsigned long long seed = 0;  // the present world's seed
};

// Calibrations a simulator ran in its own world (tool pivoted and spun by its simulated
// person, stage pattern driven by its robot, seen through its noisy tracker).
// What simulated calibrations measured of their own precision: what the station resolves the
// run's "from the calibrations" parameters from (resolveRunParameters), in process or over the
// network alike.
struct CalibrationPrecision {
    double tipStandardErrorMm = 0.0;      // the pivot fit's (3-D)
    double spinErrorDeg = 0.0;            // the spin fit's axis error
    // The per-move stage fit's StageAxisCalibrationResult::moveErrorFraction and moveErrorBound;
    // negative: not known.
    double stageMoveErrorFraction = -1.0;
    double stageMoveErrorBound = -1.0;
};

struct WorldCalibration {
    ToolCalibration tool;
    StageCalibration stage;
    double simTimeS = 0.0;  // simulated time the three calibrations took
    std::optional<CalibrationPrecision> precision;  // simulated calibrations only
};

// Control of a simulated world beyond what devices do. Every call but setPlaybackSpeed is
// made on the controlling thread.
class SimulatorControl {
public:
    virtual ~SimulatorControl() = default;
    virtual SimulatorInfo info() const = 0;
    // A fresh world from the scenario with this seed (the scenario's own when absent), at the
    // scenario's start; the devices keep their lifecycle states (a connected robot stays
    // connected). Network/Fault errors when the simulator cannot be reached.
    virtual Status reset(std::optional<unsigned long long> seed) = 0;
    // True when the simulator runs the simulated calibrations in its own world itself
    // (vrcm-sim-server, in its own process); false when it lends its simulated person instead
    // (DeviceSet::handHeld()) and the station runs the procedures through its tracker.
    virtual bool calibratesInWorld() const { return false; }
    // Pivot, spin and stage calibration in the world (calibratesInWorld() only). Refused with
    // the first calibration's refusal; Fault/Network when the link fails.
    virtual Result<WorldCalibration> calibrateInWorld() {
        return Error{ErrorKind::Refused, "this simulator does not calibrate in its world"};
    }
    // Real-time pacing of the simulated clock: simulated time follows wall time `factor` times
    // faster; 0 runs as fast as possible (the default). Refused where the pace is not ours to
    // set (vrcm-sim-server is paced by its own --pace and --speed). Any thread.
    virtual Status setPlaybackSpeed(double factor) = 0;
    // After a pause: pacing restarts from now, so the wall time the pause took is not played
    // back at full speed (issue 16, defect 1). No-op where the pace is not ours. Any thread.
    virtual void restartPacing() {}
};

class DeviceSet {
public:
    virtual ~DeviceSet() = default;
    DeviceSet(const DeviceSet&) = delete;
    DeviceSet& operator=(const DeviceSet&) = delete;

    virtual Tracker& tracker() = 0;
    virtual Robot& robot() = 0;
    // One line for the Devices panel and logs, e.g. "simulated (default, tracker fob-2004)".
    virtual std::string description() const = 0;
    // The URLs the set was made from (as given).
    const std::string& trackerUrl() const { return trackerUrl_; }
    const std::string& robotUrl() const { return robotUrl_; }

    // What else the devices offer (null when they do not; see the table above). Pointers stay
    // valid while the set lives (a network simulator's until its robot reconnects).
    // Ground truth of the world (simulators only): metrics, reviews, "ideal" calibrations.
    virtual const GroundTruth* truth() const { return nullptr; }
    // The device clock sessions time themselves on (simulated time); null: device timestamps.
    virtual const Clock* clock() const { return nullptr; }
    // The simulated person for the pivot and spin calibrations.
    virtual HandHeldMotion* handHeld() { return nullptr; }
    virtual SimulatorControl* simulator() { return nullptr; }
    // The tracker's nominal accuracy when it is known (a simulated tracker's model): the pivot
    // acceptance threshold is derived from it (devices/session/CalibrationProcedures.h).
    virtual const TrackerSpec* trackerModel() const { return nullptr; }
    // The robot's specification when it is known (a simulated robot's: ranges, execution
    // error): the safety supervisor's motion model is derived from it (Station.h).
    virtual const RobotSpec* robotModel() const { return nullptr; }
    // True when connecting, enabling and disconnecting never wait on anything outside this
    // process (no network, no hardware), so a GUI may do them on its own thread; false (the
    // default) when they may take up to the devices' timeouts.
    virtual bool connectsWithoutWaiting() const { return false; }

    // Lifecycle, each a no-op when already done; errors name the device and its URL.
    Status connectRobot();   // Disconnected -> Connected, then learns what the robot offers
    Status connectTracker(); // Disconnected -> Connected
    Status enableRobot();    // Connected -> Enabled (connecting first when needed)
    // Stops and disables the robot, disconnects both. Never fails.
    void disconnect();

protected:
    DeviceSet(std::string trackerUrl, std::string robotUrl)
        : trackerUrl_(std::move(trackerUrl)), robotUrl_(std::move(robotUrl)) {}
    // Called once the robot is connected: learn what it offers beyond motion. A failure
    // (e.g. a simulator whose pace the tracker URL cannot follow) disconnects the robot again.
    virtual Status robotConnected() { return {}; }

private:
    std::string trackerUrl_, robotUrl_;
};

}  // namespace vrcm
