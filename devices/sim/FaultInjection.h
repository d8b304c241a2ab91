#pragma once
// Injected faults (issue 11): a Tracker and a Robot that forward to real ones (the simulator's)
// and misbehave from a given point of the run on, as a failing device or an operator would.
// The station drives a run through them (StationSetup::tracker / robot); the fault catalogue
// (devices/studies/FaultCatalogue.h, `vrcm faults`) runs every fault in every workflow.
//
// The fault's clock is the run's motions: once armed (after the calibrations), the fault begins
// when `atMotion` motions have completed (the next sample drawn, or the next motion sent).
//   dropout-burst  the next `count` samples are OUT_OF_VIEW (shorter than sensing.timeoutS:
//                  the run waits and goes on)
//   latency-spike  the next `count` samples arrive `sizeS` late: each is the one taken sizeS
//                  before (pose and timestamp), those overtaken are lost
//   frozen-stream  every later sample repeats the last OK pose with a fresh timestamp, OK
//   pose-jump      `count` samples into the reading, every later pose is offset by `sizeMm`
//   nan-pose       `count` samples later, three samples (status OK) with a NaN position
//   clock-offset   every later timestamp is `sizeS` in the past (as if before the motion)
//   outliers       every `count`-th later sample is offset by `sizeMm`
//   stuck-joint    stage axis 1 no longer moves (the others do; the robot reports completion)
//   lost-steps     every later motion executes only (1 - fraction) of its increment
//   partial-motion the next motion stops half-way and reports a fault
//   slow-reply     every later reply comes `sizeS` late (wall clock; the motion itself is not)
//   missing-reply  the next motion is carried out but its reply never comes: reported as the
//                  network robot reports a reply timeout (a fault), and the robot is stopped
//   disconnect     the connection drops before the next motion: nothing more reaches the
//                  robot, every request is refused, the state is Disconnected
//   estop          the operator presses E-STOP when the next motion is sent (onEstop())
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "devices/ForwardingDevices.h"
#include "devices/Robot.h"
#include "devices/Tracker.h"
#include "devices/sim/FaultSpec.h"

namespace vrcm {

// The catalogue's faults with their default sizes, in catalogue order (one of each kind).
std::vector<FaultSpec> catalogueFaults();

// The shared state of one injected fault: the run's motions, the onset, what happened after it.
class FaultInjector {
public:
    explicit FaultInjector(FaultSpec spec) : spec_(spec) {}
    const FaultSpec& spec() const { return spec_; }
    // Counting starts here (after the calibrations).
    void arm() { armed_ = true; }
    bool armed() const { return armed_; }
    bool active() const { return armed_ && motions_ >= spec_.atMotion; }
    bool begun() const { return begun_; }
    int motions() const { return motions_; }            // motions completed since arm()
    int motionsSent() const { return sent_; }           // motions sent since arm()
    int motionsSentAtOnset() const { return sentAtOnset_; }
    // The operator's E-STOP (estop fault): called when the fault begins.
    std::function<void()> onEstop;

    void begin();
    void motionSent() { if (armed_) ++sent_; }
    void motionCompleted() { if (armed_) ++motions_; }

private:
    FaultSpec spec_;
    bool armed_ = false;
    bool begun_ = false;
    int motions_ = 0;
    int sent_ = 0;
    int sentAtOnset_ = 0;
};

class FaultyTracker : public TrackerWrapper {
  public:
    FaultyTracker(Tracker& tracker, FaultInjector& fault) : TrackerWrapper(tracker), f_(fault) {}
    std::optional<TrackerSample> nextSample(double timeoutS) override;

  private:
    FaultInjector& f_;
    // latency-spike: the sample taken `sizeS` before the newest (the history holds the last
    // sizeS and a little more).
    TrackerSample delayed(const TrackerSample& newest);
    Pose lastOk_ = Pose::Identity();
    int since_ = 0;  // samples since the onset
    std::deque<TrackerSample> history_;
};

class FaultyRobot : public RobotWrapper {
  public:
    FaultyRobot(Robot& robot, FaultInjector& fault) : RobotWrapper(robot), f_(fault) {}
    DeviceState state() const override;
    Status request(DeviceRequest q) override;
    MotionResult moveStage(const Vector3d& dqMm) override;
    MotionResult rotate(double dAlphaDeg, double dBetaDeg) override;
    MotionResult insert(double dDepthMm) override;
    void stop() override;

  private:
    // Counts the motion about to be sent; true when the fault applies to it (begun).
    bool beginIfDue();
    // What the caller hears of the motion the inner robot carried out: `partial`, a part-way
    // stop; the reply's delay or loss (slow-reply, missing-reply).
    MotionResult finish(MotionResult m, bool partial);
    // The part of a motion's increment carried out (lost-steps, partial-motion, once; 1 for
    // the other kinds); `partial`: this motion ends part-way with a fault.
    double incrementScale(bool& partial);
    // disconnect: the refusal of a motion that never left.
    MotionResult refusedDisconnected() const;
    bool disconnected() const;
    FaultInjector& f_;
    bool partialDone_ = false;
    bool replyLost_ = false;
};

}  // namespace vrcm
