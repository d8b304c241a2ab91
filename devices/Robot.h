#pragma once
// A needle-placement robot without encoders: relative motions of the Cartesian stage
// (commanded mm), the rotation stage (degrees of alpha about x and beta about y of the RCM
// frame) and the insertion stage (mm along the needle). Each motion completes or is refused
// with a reason; the interface reports what was commanded, never a measured joint value.
#include <string>

#include "control/core/Motion.h"
#include "control/geometry/Geometry.h"
#include "devices/DeviceState.h"

namespace vrcm {

class Robot {
public:
    virtual ~Robot() = default;
    virtual DeviceState state() const = 0;
    // A lifecycle request (devices/DeviceState.h): ok, or why not (devices/DeviceLifecycle.h).
    virtual Status request(DeviceRequest r) = 0;
    // Blocking motions: return when the motion completed or was refused.
    virtual MotionResult moveStage(const Vector3d& dqMm) = 0;
    virtual MotionResult rotate(double dAlphaDeg, double dBetaDeg) = 0;
    virtual MotionResult insert(double dDepthMm) = 0;
    // Halts at once: a motion under way ends as Stopped and the robot drops to Connected, so
    // every further motion is refused until it is enabled again. Safe from any thread.
    virtual void stop() = 0;
};

}  // namespace vrcm
