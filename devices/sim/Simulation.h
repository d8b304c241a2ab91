#pragma once
// A scenario's simulated world behind device faces that outlive it: reset() replaces the world
// by a fresh one (the scenario's start, a seed) while the Tracker and Robot handed out, the
// ground truth and the clock stay the same objects, so a session, the planner's monitors and
// vrcm-sim-server's servers keep their references across resets. What every simulator offers
// a station (devices/DeviceSet.h) is here: GroundTruth, Clock, the simulated person
// (HandHeldMotion) and SimulatorControl, each forwarding to the present world
// (devices/sim/SimulatedWorld.h, whose header gives the kinematics, timing and randomness).
//
// Lifecycle: the faces are the world's own devices; after a reset the fresh world's devices
// are brought to the states the old ones were in (a connected robot stays connected). Real-time
// pacing set with setPlaybackSpeed() carries over to every later world.
// Threads: as SimulatedWorld (one controlling thread; stop(), lifecycle requests, state, clock
// and truth reads from any thread). reset() on the controlling thread; a thread holding the
// old world (a stop() under way) keeps it alive until it is done.
#include <memory>
#include <mutex>
#include <optional>

#include "devices/DeviceSet.h"
#include "devices/files/Scenario.h"

namespace vrcm {

class SimulatedWorld;

class Simulation : public GroundTruth, public Clock, public HandHeldMotion, public SimulatorControl {
public:
    // seed: the scenario's own when absent.
    explicit Simulation(Scenario scenario, std::optional<unsigned long long> seed = std::nullopt);
    ~Simulation() override;
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;

    Tracker& tracker();
    Robot& robot();
    const Scenario& scenario() const { return scenario_; }
    // The present world's seed.
    unsigned long long seed() const;
    // The present world (for tests and tools that need the simulator's own calls, e.g. the
    // divot point of a pivot motion).
    std::shared_ptr<SimulatedWorld> world() const;

    // SimulatorControl
    SimulatorInfo info() const override;
    Status reset(std::optional<unsigned long long> seed) override;
    Status setPlaybackSpeed(double factor) override;
    void restartPacing() override;

    // GroundTruth (the present world's)
    Pose sensorToTracker() const override;
    Pose sensorAsRead() const override;
    Pose rcmToTracker() const override;
    Vector3d tipInTracker() const override;
    Vector3d baseInTracker() const override;
    Vector3d axisInTracker() const override;
    JointValues joints() const override;
    Matrix3d stageMatrix() const override;
    ToolCalibration trueTool() const override;
    std::optional<Vector3d> worldPointReadAs(const Vector3d& readingMm) const override;
    // Clock (the present world's simulated time)
    double nowS() const override;
    // HandHeldMotion (the present world's simulated person)
    void beginHandHeldPivot(const HandHeldPivotMotion& m) override;
    void beginHandHeldSpin(const HandHeldSpinMotion& m) override;
    void beginHandHeldTouch(const HandHeldTouchMotion& m) override;
    void endHandHeld() override;

private:
    class Faces;
    Scenario scenario_;
    mutable std::mutex mu_;  // guards world_ (the pointer) and speed_
    std::shared_ptr<SimulatedWorld> world_;
    unsigned long long seed_ = 0;
    double speed_ = 0.0;
    std::unique_ptr<Faces> faces_;
};

}  // namespace vrcm
