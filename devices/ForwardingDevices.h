#pragma once
// Devices that forward every call to another device: the base of the wrappers (the planner's
// monitored tracker and guarded robot, the injected faults, the simulator's devices made alone,
// the tests' counting and failing devices). A wrapper overrides what it changes and inherits the
// rest, so a call added to Tracker or Robot is forwarded everywhere by one line here.
// (devices/sim/Simulation.cpp's faces do not use it: they hold the present world alive across
// each whole call, which a reference returned by target() cannot.)
//
//   class Counting : public RobotWrapper {           // a fixed inner device
//   public:
//       using RobotWrapper::RobotWrapper;
//       MotionResult rotate(double a, double b) override { ++n; return RobotWrapper::rotate(a, b);
//       } int n = 0;
//   };
//
// ForwardingTracker / ForwardingRobot forward to target(), which may change from call to call
// (a simulator's present world); TrackerWrapper / RobotWrapper to one device given at
// construction, which must outlive the wrapper.
#include <optional>
#include <string>

#include "devices/Robot.h"
#include "devices/Tracker.h"

namespace vrcm {

class ForwardingTracker : public Tracker {
  public:
    DeviceState state() const override { return target().state(); }
    Status request(DeviceRequest r) override { return target().request(r); }
    std::string toolName() const override { return target().toolName(); }
    std::optional<TrackerSample> nextSample(double timeoutS) override {
        return target().nextSample(timeoutS);
    }
    Status lastProblem() const override { return target().lastProblem(); }

  protected:
    virtual Tracker& target() const = 0;
};

class ForwardingRobot : public Robot {
  public:
    DeviceState state() const override { return target().state(); }
    Status request(DeviceRequest r) override { return target().request(r); }
    MotionResult moveStage(const Vector3d& dqMm) override { return target().moveStage(dqMm); }
    MotionResult rotate(double dAlphaDeg, double dBetaDeg) override {
        return target().rotate(dAlphaDeg, dBetaDeg);
    }
    MotionResult insert(double dDepthMm) override { return target().insert(dDepthMm); }
    void stop() override { target().stop(); }

  protected:
    virtual Robot& target() const = 0;
};

class TrackerWrapper : public ForwardingTracker {
  public:
    explicit TrackerWrapper(Tracker& inner) : inner_(inner) {}

  protected:
    Tracker& target() const override { return inner_; }

  private:
    Tracker& inner_;
};

class RobotWrapper : public ForwardingRobot {
  public:
    explicit RobotWrapper(Robot& inner) : inner_(inner) {}

  protected:
    Robot& target() const override { return inner_; }

  private:
    Robot& inner_;
};

}  // namespace vrcm
