#pragma once
// The person at the station during the tool calibrations: the tool is taken off the holder,
// pivoted with its tip in a divot, then spun about its shaft, and put back. With real devices
// a person does this while the procedures record the tracker (devices/session/
// CalibrationProcedures.h); a simulator plays the person through this interface
// (SimulatedWorld: each tracker sample acquired during a motion sees a new, random pose of the
// tool, as PLUS's fake tracker does in its pivot-calibration mode). A device set offers it
// when it can (DeviceSet::handHeld()); nobody else branches on "simulated or not".

namespace vrcm {

struct HandHeldPivotMotion {
    // The needle tip stays in a divot at the tip's present position; the tool's orientation is
    // the present one rotated by a random rotation whose angle is uniform in volume up to
    // maxTiltDeg (random axis).
    double maxTiltDeg = 30.0;
};
struct HandHeldSpinMotion {
    // The tool spins about the needle's present line (through the tip, along the axis) by a
    // random angle uniform in [-maxSpinDeg, maxSpinDeg].
    double maxSpinDeg = 180.0;
};

class HandHeldMotion {
public:
    virtual ~HandHeldMotion() = default;
    // A motion starts now and lasts until endHandHeld(), which puts the tool back on the robot
    // exactly as it was mounted. The robot is not seen by the tracker meanwhile.
    virtual void beginHandHeldPivot(const HandHeldPivotMotion& m) = 0;
    virtual void beginHandHeldSpin(const HandHeldSpinMotion& m) = 0;
    virtual void endHandHeld() = 0;
};

}  // namespace vrcm
