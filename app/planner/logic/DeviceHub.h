#pragma once
// The devices the station is connected to, as the GUI uses them: a tracker and a robot
// (simulated from the loaded scenario, or others by URL), each seen through a thin wrapper
// that lets the GUI watch them without touching the controlling thread:
//   - MonitoredTracker remembers the last sample (status, pose) and counts samples;
//   - GuardedRobot counts motions, and asks for the operator's confirmation before the first
//     insertion motion of a run (the confirmation may be declined; a stop also declines it).
// Everything the wrappers record can be read from any thread.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "devices/Clock.h"
#include "devices/GroundTruth.h"
#include "devices/Robot.h"
#include "devices/files/Scenario.h"
#include "devices/Tracker.h"

namespace vrcm {

class SimulatedWorld;

class MonitoredTracker : public Tracker {
public:
    explicit MonitoredTracker(Tracker& inner) : inner_(inner) {}
    DeviceState state() const override { return inner_.state(); }
    DeviceAnswer request(DeviceRequest r) override { return inner_.request(r); }
    std::string toolName() const override { return inner_.toolName(); }
    std::optional<TrackerSample> nextSample(double timeoutS) override;

    std::optional<TrackerSample> lastSample() const;
    long long samples() const { return samples_.load(); }
    long long okSamples() const { return okSamples_.load(); }

private:
    Tracker& inner_;
    mutable std::mutex mutex_;
    std::optional<TrackerSample> last_;
    std::atomic<long long> samples_{0}, okSamples_{0};
};

class GuardedRobot : public Robot {
public:
    explicit GuardedRobot(Robot& inner) : inner_(inner) {}
    DeviceState state() const override { return inner_.state(); }
    DeviceAnswer request(DeviceRequest r) override { return inner_.request(r); }
    MotionResult moveStage(const Vector3d& dqMm) override;
    MotionResult rotate(double dAlphaDeg, double dBetaDeg) override;
    MotionResult insert(double dDepthMm) override;
    // Also answers a pending insertion confirmation with "no".
    void stop() override;

    // Called on the controlling thread before the first insertion of a run; returns whether
    // to insert. Unset: insert without asking.
    void setInsertionGate(std::function<bool()> askOperator);
    // Starts a new run: the next insertion asks again.
    void newRun();
    // Any thread: the operator's answer to the pending question.
    void answerInsertion(bool insert);
    bool waitingForInsertion() const { return waiting_.load(); }
    // Blocks the controlling thread until answerInsertion() or stop(); `ask` (which should
    // only post the question to the operator) is called once the robot is waiting.
    bool waitForAnswer(const std::function<void()>& ask);

    long long motionsStarted() const { return started_.load(); }
    long long motionsCompleted() const { return completed_.load(); }

private:
    MotionResult count(MotionResult r);
    Robot& inner_;
    std::function<bool()> gate_;
    bool confirmedThisRun_ = false;
    std::atomic<long long> started_{0}, completed_{0};
    std::mutex mutex_;
    std::condition_variable cv_;
    std::optional<bool> answer_;
    std::atomic<bool> waiting_{false};
};

// Network devices opened (connected, robot enabled) but not yet in use: made on a worker
// thread by openNetworkDevices(), then handed to DeviceHub::adopt() on the GUI thread.
struct NetworkDevices {
    std::unique_ptr<Tracker> tracker;
    std::unique_ptr<Robot> robot;
    std::string description;
};

// The connected devices, chosen by URL (devices/DeviceUrl.h): "sim" (also "sim://") is the
// scenario's simulated world, igtl://... an OpenIGTLink tracker and robot (e.g. PlusServer
// and a robot speaking docs/robot-protocol.md, or vrcm-sim-server).
class DeviceHub {
public:
    DeviceHub();
    ~DeviceHub();
    static bool isSimulatorUrl(const std::string& url);
    // Simulation: builds the world, connects both devices and enables the robot ("" or an
    // error). Network URLs are refused here: use openNetworkDevices() and adopt().
    std::string connect(const std::string& trackerUrl, const std::string& robotUrl, const Scenario& scenario);
    // Any thread: parses the URLs, connects the tracker and the robot and enables the robot.
    // Throws std::runtime_error naming the URL and the problem; nothing stays open then.
    static NetworkDevices openNetworkDevices(const std::string& trackerUrl, const std::string& robotUrl);
    // GUI thread: uses opened network devices (replacing whatever was connected).
    void adopt(NetworkDevices devices);
    void disconnect();
    bool connected() const;
    // Rebuilds the simulated world at the scenario's start (seed included); no-op otherwise.
    std::string restartSimulation(const Scenario& scenario);

    MonitoredTracker* tracker() const;
    GuardedRobot* robot() const;
    // Simulation only (null otherwise).
    SimulatedWorld* world() const;
    const GroundTruth* truth() const;
    const Clock* clock() const;
    bool simulated() const;
    std::string description() const;
    void setPlaybackSpeed(double factor);  // 0 = as fast as possible
    // The robot's insertion gate (see GuardedRobot), kept across reconnections.
    void setInsertionGate(std::function<bool()> askOperator);

    // What the URL fields accept.
    static std::string urlHelp();

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
