#pragma once
// The person at the station during the tool calibrations and the fiducial registration: the
// tool is taken off the holder, pivoted with its tip in a divot, spun about its shaft, or held
// with its tip on a fiducial, and put back. With real devices a person does this while the
// procedures record the tracker (devices/session/CalibrationProcedures.h,
// devices/session/PointDigitising.h); a simulator plays the person through this interface
// (SimulatedWorld: each tracker sample acquired during a motion sees a new, random pose of the
// tool, as PLUS's fake tracker does in its pivot-calibration mode). A device set offers it
// when it can (DeviceSet::handHeld()); nobody else branches on "simulated or not".
#include "control/geometry/Geometry.h"

namespace vrcm {

struct HandHeldPivotMotion {
    // The needle tip stays in a divot at the tip's present position. With maxTwistDeg and
    // minTiltDeg both 0 (the "ball" motion, these defaults), the tool's orientation is the present
    // one rotated by a random rotation whose angle is uniform in volume up to maxTiltDeg (random
    // axis): most poses lie near the middle of the ball and carry little information on the tip.
    // Otherwise (the "sweep" motion, what CalibrationOptions asks for) the person sweeps the
    // shaft around the divot and twists it: per sample, the shaft is tilted from its present
    // direction by an angle uniform in [minTiltDeg, maxTiltDeg] towards a random azimuth, and the
    // tool is turned about its own shaft by an angle uniform in [-maxTwistDeg, maxTwistDeg].
    double maxTiltDeg = 30.0;
    double minTiltDeg = 0.0;
    double maxTwistDeg = 0.0;
};
struct HandHeldSpinMotion {
    // The tool spins about the needle's present line (through the tip, along the axis) by a
    // random angle uniform in [-maxSpinDeg, maxSpinDeg].
    double maxSpinDeg = 180.0;
};

struct HandHeldTouchMotion {
    // The person rests the needle tip on a point, pointMm (tracker frame, the true world: where
    // the fiducial is, e.g. fiducialsInTracker() of devices/phantom/Phantom.h), and holds it
    // there. Per touch (drawn once when the touch begins, seeded): the tip's true resting place
    // is pointMm plus an isotropic Gaussian offset of 3-D RMS touchErrorRmsMm (how well a person
    // finds the centre of a bead), and the tool's orientation is the mounted one rotated by a
    // random rotation whose angle is uniform in volume up to maxTiltDeg (random axis). Per
    // tracker sample: an isotropic Gaussian tremor of 3-D RMS tremorMm of the whole tool, and,
    // when driftMmPerS > 0, a steady slide of the tip at that speed along a random direction
    // fixed per touch (a hand that does not hold still). The tracker's own errors (distortion,
    // jitter, dropouts) apply to every sample as always.
    Vector3d pointMm = Vector3d::Zero();
    double touchErrorRmsMm = 0.5;
    double tremorMm = 0.05;
    double maxTiltDeg = 30.0;
    double driftMmPerS = 0.0;
};

class HandHeldMotion {
public:
    virtual ~HandHeldMotion() = default;
    // A motion starts now and lasts until endHandHeld(), which puts the tool back on the robot
    // exactly as it was mounted. The robot is not seen by the tracker meanwhile.
    virtual void beginHandHeldPivot(const HandHeldPivotMotion& m) = 0;
    virtual void beginHandHeldSpin(const HandHeldSpinMotion& m) = 0;
    virtual void beginHandHeldTouch(const HandHeldTouchMotion& m) = 0;
    virtual void endHandHeld() = 0;
};

}  // namespace vrcm
