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
//   frozen-stream  every later sample repeats the last OK pose with a fresh timestamp, OK
//   pose-jump      `count` samples into the reading, every later pose is offset by `sizeMm`
//   nan-pose       `count` samples later, three samples (status OK) with a NaN position
//   clock-offset   every later timestamp is `sizeS` in the past (as if before the motion)
//   outliers       every `count`-th later sample is offset by `sizeMm`
//   stuck-joint    stage axis 1 no longer moves (the others do; the robot reports completion)
//   lost-steps     every later motion executes only (1 - fraction) of its increment
//   partial-motion the next motion stops half-way and reports a fault
//   estop          the operator presses E-STOP when the next motion is sent (onEstop())
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "devices/Robot.h"
#include "devices/Tracker.h"

namespace vrcm {

struct FaultSpec {
    enum class Kind {
        DropoutBurst, FrozenStream, PoseJump, NanPose, ClockOffset, Outliers,
        StuckJoint, LostSteps, PartialMotion, Estop
    };
    Kind kind = Kind::FrozenStream;
    int atMotion = 3;        // the fault begins after this many of the run's motions
    int count = 0;           // samples (dropout, pose-jump delay, outlier period)
    double sizeMm = 0.0;     // pose-jump and outlier offset
    double sizeS = 0.0;      // clock offset
    double fraction = 0.0;   // lost steps
};
const char* toString(FaultSpec::Kind k);  // "dropout-burst", "frozen-stream", ...
// The catalogue's faults with their default sizes, in catalogue order.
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

class FaultyTracker : public Tracker {
public:
    FaultyTracker(Tracker& tracker, FaultInjector& fault) : t_(tracker), f_(fault) {}
    DeviceState state() const override { return t_.state(); }
    Status request(DeviceRequest r) override { return t_.request(r); }
    std::string toolName() const override { return t_.toolName(); }
    std::optional<TrackerSample> nextSample(double timeoutS) override;

private:
    Tracker& t_;
    FaultInjector& f_;
    Pose lastOk_ = Pose::Identity();
    int since_ = 0;  // samples since the onset
};

class FaultyRobot : public Robot {
public:
    FaultyRobot(Robot& robot, FaultInjector& fault) : r_(robot), f_(fault) {}
    DeviceState state() const override { return r_.state(); }
    Status request(DeviceRequest q) override { return r_.request(q); }
    MotionResult moveStage(const Vector3d& dqMm) override;
    MotionResult rotate(double dAlphaDeg, double dBetaDeg) override;
    MotionResult insert(double dDepthMm) override;
    void stop() override { r_.stop(); }

private:
    // The fault's verdict on a motion about to be sent: the increment scale per component
    // (1 = as commanded) and whether it ends part-way with a fault.
    MotionResult finish(MotionResult m, bool partial);
    bool beginIfDue();
    Robot& r_;
    FaultInjector& f_;
    bool partialDone_ = false;
};

}  // namespace vrcm
