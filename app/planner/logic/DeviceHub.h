#pragma once
// The devices the station is connected to, as the GUI uses them: a device set (a tracker and
// a robot and what they offer), the tracker and the robot each seen through a thin wrapper
// that lets the GUI watch them without touching the controlling thread:
//   - MonitoredTracker remembers the last sample (status, pose) and counts samples;
//   - GuardedRobot counts motions, and asks for the operator's confirmation before the first
//     insertion motion of a run (the confirmation may be declined; a stop also declines it);
//   - both refresh the truth snapshot after each sample and motion (TruthSnapshot below).
// Everything the wrappers record can be read from any thread.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "control/core/Error.h"
#include "devices/Clock.h"
#include "devices/DeviceSet.h"
#include "devices/ForwardingDevices.h"
#include "devices/GroundTruth.h"
#include "devices/Robot.h"
#include "devices/Tracker.h"

namespace vrcm {

class DeviceHub;

class MonitoredTracker : public TrackerWrapper {
  public:
    MonitoredTracker(Tracker& inner, DeviceHub& hub) : TrackerWrapper(inner), hub_(hub) {}
    std::optional<TrackerSample> nextSample(double timeoutS) override;

    std::optional<TrackerSample> lastSample() const;
    long long samples() const { return samples_.load(); }
    long long okSamples() const { return okSamples_.load(); }

  private:
    DeviceHub& hub_;
    mutable std::mutex mutex_;
    std::optional<TrackerSample> last_;
    std::atomic<long long> samples_{0}, okSamples_{0};
};

class GuardedRobot : public RobotWrapper {
  public:
    GuardedRobot(Robot& inner, DeviceHub& hub) : RobotWrapper(inner), hub_(hub) {}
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

    // Motion calls: begun, ended (any outcome), carried out by the robot (completed, or
    // stopped part way: it moved), and completed. Any thread.
    long long motionsStarted() const { return started_.load(); }
    long long motionsEnded() const { return ended_.load(); }
    long long motionsCarriedOut() const { return carriedOut_.load(); }
    long long motionsCompleted() const { return completed_.load(); }
    // When the first stop() of the present run (since newRun()) had stopped the robot (for a
    // networked robot: had sent it STOP), on the steady clock; nullopt before any. Any thread.
    std::optional<std::chrono::steady_clock::time_point> firstStopTime() const;

private:
  MotionResult count(MotionResult r);
  DeviceHub& hub_;
  std::function<bool()> gate_;
  bool confirmedThisRun_ = false;
  std::atomic<long long> started_{0}, ended_{0}, carriedOut_{0}, completed_{0};
  std::atomic<long long> firstStopNs_{0};  // steady clock, 0: none this run
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<bool> answer_;
  std::atomic<bool> waiting_{false};
};

// What the ground truth showed when last read on the controlling thread. The GUI draws from
// this copy, never from the truth itself: a served simulator's truth is a link over the
// robot's connection that only the controlling thread may use (devices/DeviceSet.h, Threads).
struct TruthSnapshot {
    Pose sensorToTracker = Pose::Identity();
    Pose rcmToTracker = Pose::Identity();
    Vector3d tipMm = Vector3d::Zero();
    Vector3d baseMm = Vector3d::Zero();
    JointValues joints;
    Matrix3d stageMatrix = Matrix3d::Identity();
};

// The connected device set (devices/DeviceSet.h, made by devices/DeviceFactory.h from the
// Devices panel's URLs: "sim", igtl://..., any registered transport) seen through the
// wrappers above, and what the set offers (truth, clock, simulated person, simulator
// control, tracker model) for the station to use where it exists.
class DeviceHub {
public:
    DeviceHub();
    ~DeviceHub();
    // Any thread: connects a set made by the factory (the robot, which may reveal what it
    // offers, then the tracker, tried even when the robot failed) and enables the robot; on
    // failure nothing stays connected and the error names each device that failed, with its
    // URL ("robot igtl://...: ...; and tracker igtl://...: ...").
    static Status connect(DeviceSet& devices);
    // GUI thread: uses a connected set (replacing whatever was connected).
    void adopt(std::unique_ptr<DeviceSet> devices);
    void disconnect();
    bool connected() const;

    DeviceSet* devices() const;
    MonitoredTracker* tracker() const;
    GuardedRobot* robot() const;
    // What the set offers (null when it does not).
    const GroundTruth* truth() const;
    const Clock* clock() const;
    HandHeldMotion* handHeld() const;
    SimulatorControl* simulator() const;
    const TrackerSpec* trackerModel() const;
    std::string description() const;

    // On the controlling thread (the worker during a job, the GUI thread otherwise): reads
    // the truth into the snapshot. The wrappers do it after every sample and motion.
    void refreshTruth();
    // Any thread: the last snapshot (nullopt without a truth).
    std::optional<TruthSnapshot> truthSnapshot() const;

    void setPlaybackSpeed(double factor);  // 0 = as fast as possible; where the set lets us
    // The robot's insertion gate (see GuardedRobot), kept across reconnections.
    void setInsertionGate(std::function<bool()> askOperator);

    // What the URL fields accept (every transport's help).
    static std::string urlHelp();

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
