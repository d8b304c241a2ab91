#pragma once
// The client side of vrcm-sim-server's simulator extension (docs/robot-protocol.md,
// "Simulator extension"), over an IgtlRobotClient connected to it: the served world's ground
// truth and simulated clock (the same GroundTruth and Clock interfaces the in-process
// simulator offers, so RunSession computes the contract's metrics from the served world),
// world reset with a seed, and the simulated or ideal calibrations run in the served world.
// Truth is fetched in one SIM_TRUTH round trip and cached until the next command that may
// change the world; the clock is fetched on every nowS(). GroundTruth has no error channel:
// once the link fails (the robot client then is in fault and the run stops), the last truth is
// kept and the clock runs on in wall-clock time from the last simulated time, so a session's
// timeouts still expire; health() tells. Failing before any truth was read throws the Failure
// (GroundTruth has no other way); reset() and calibrate() return their failure.
#include <cstdint>
#include <optional>
#include <string>

#include <memory>
#include <mutex>

#include "control/calibration/Calibration.h"
#include "devices/Clock.h"
#include "devices/DeviceSet.h"
#include "devices/GroundTruth.h"
#include "devices/igtl/IgtlRobot.h"
#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/IgtlSocket.h"
#include "devices/files/Scenario.h"
#include "devices/files/ScenarioFile.h"
#include "devices/Tracker.h"

namespace vrcm {

// What a vrcm-sim-server says about itself in its HELLO answer:
// "vrcm-robot/1 vrcm-sim scenario=NAME scenario_hash=HEX seed=N pace=lockstep|realtime".
struct SimulatorHello {
    std::string robotName;
    std::string scenario;
    std::string scenarioHash;
    unsigned long long seed = 0;
    std::string pace;
};
// nullopt unless the text is a simulator's HELLO answer.
std::optional<SimulatorHello> parseSimulatorHello(const std::string& helloText);

class IgtlSimulatorLink : public GroundTruth, public Clock, public SimulatorControl {
public:
    // `robot` must be connected and outlive the link. Throws a BadInput Failure when the
    // robot is not a vrcm-sim-server.
    explicit IgtlSimulatorLink(IgtlRobotClient& robot);

    const SimulatorHello& hello() const { return hello_; }
    // SimulatorControl. reset: SIM_RESET, a fresh world from the server's scenario with this
    // seed (its own when absent); the server's devices stay connected and enabled.
    SimulatorInfo info() const override;
    Status reset(std::optional<unsigned long long> seed) override;
    // The served world calibrates itself (SIM_CALIBRATE simulate).
    bool calibratesInWorld() const override { return true; }
    Result<WorldCalibration> calibrateInWorld() override { return calibrate("simulate"); }
    // The pace is the server's (vrcm-sim-server --pace, --speed): refused.
    Status setPlaybackSpeed(double factor) override;
    // SIM_CALIBRATE "simulate" or "ideal": Refused with the reason when a calibration refused
    // its data; Fault when the link failed or the reply is malformed.
    Result<WorldCalibration> calibrate(const std::string& mode);

    // GroundTruth
    Pose sensorToTracker() const override { return snap().sensorToTracker; }
    Pose rcmToTracker() const override { return snap().rcmToTracker; }
    Vector3d tipInTracker() const override { return snap().tip; }
    Vector3d baseInTracker() const override { return snap().base; }
    Vector3d axisInTracker() const override { return snap().axis; }
    JointValues joints() const override { return snap().joints; }
    Matrix3d stageMatrix() const override { return snap().stage; }
    ToolCalibration trueTool() const override { return snap().tool; }
    // Clock: the served world's simulated time.
    double nowS() const override;
    // Ok while the link answers; the failure since which the truth is frozen otherwise.
    Status health() const;

    struct Snapshot {
        double timeS = 0.0;
        Pose sensorToTracker = Pose::Identity();
        Pose rcmToTracker = Pose::Identity();
        Vector3d tip = Vector3d::Zero();
        Vector3d base = Vector3d::Zero();
        Vector3d axis = Vector3d::UnitZ();
        JointValues joints;
        Matrix3d stage = Matrix3d::Identity();
        ToolCalibration tool;
    };
    // Text forms used on the wire (server and client share them): SIM_TRUTH's snapshot and
    // SIM_CALIBRATE's "tool 6 stage 9 simtime 1".
    static std::string formatSnapshot(const Snapshot& s);
    // Protocol errors name the group that is wrong ("'sensor' needs 12 numbers", "trailing words").
    static Result<Snapshot> parseSnapshot(const std::string& text);
    static std::string formatCalibration(const WorldCalibration& c);
    static Result<WorldCalibration> parseCalibration(const std::string& text);

private:
    const Snapshot& snap() const;
    robotproto::Reply callOrThrow(const robotproto::Command& c) const;

    IgtlRobotClient& robot_;
    SimulatorHello hello_;
    mutable std::optional<Snapshot> cache_;
    mutable std::uint64_t cacheChange_ = 0;
    mutable std::optional<Error> lost_;
    mutable SteadyClock::time_point lostAt_{};
};

}  // namespace vrcm
