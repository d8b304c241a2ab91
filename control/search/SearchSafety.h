#pragma once
// Safety near the patient: while the tip is at the entry, every rotation increment displaces
// the tip (it is off the fulcrum) until the compensating Cartesian move brings it back. This
// estimator bounds that excursion from what the tracker has shown, never from the kinematics:
// for each joint j the lever k_j (tip mm per commanded degree) is an upper confidence bound,
//   k_j = (sum |dtip_i| + 2 sqrt(sum sigma_i^2)) / sum |dtheta_j,i|,
// over that joint's single-joint moves i, sigma_i the standard error of the measured
// displacement (a small noisy probe can show less than the tip really moved; two standard
// errors cover that). For a rotation about a fixed axis the lever is the tip's distance from
// that axis, the same at every angle, so all observations pool. A move mostly along one joint
// (the other's predicted share below a quarter) counts for that joint with the upper bound
// |dtip| + k_other |d_other|. Any other combined move whose
// displacement exceeds k_a |da| + k_b |db| by more than two standard errors raises both
// levers by the excess ratio. A joint whose lever has not been observed yet counts with the
// prior bound maxLeverMm (per radian); a combined move with one lever unknown gives that one
// the upper bound |dtip| + k_known |d_known|.
// A proposed increment is shortened (scaled, keeping its direction) so that
//   offset + safety * (k_a |da| + k_b |db|) <= bound,
// offset being the tip's present distance from the entry plus two standard errors.
#include <Eigen/Core>

#include "control/geometry/Geometry.h"

namespace vrcm {

class ExcursionEstimator {
public:
    ExcursionEstimator(double boundMm, double maxLeverMm, double safetyFactor);

    // A rotation of (dAlpha, dBeta) commanded degrees moved the measured tip by dTipMm, known
    // to sigmaMm (3-D standard error of the difference of the two readings).
    void observe(const Eigen::Vector2d& dThetaDeg, const Vector3d& dTipMm, double sigmaMm = 0.0);
    bool leverKnown(int joint) const { return known_[joint]; }
    double leverMmPerDeg(int joint) const { return k_[joint] * scale_; }
    // safety * (k_a |da| + k_b |db|); a lever not observed yet counts as the prior bound.
    double predictedExcursionMm(const Eigen::Vector2d& dThetaDeg) const;
    // The longest multiple t in [0, 1] of dTheta allowed with the tip `offsetMm` from the
    // entry now; returns t * dTheta.
    Eigen::Vector2d clip(const Eigen::Vector2d& dThetaDeg, double offsetMm) const;
    double boundMm() const { return bound_; }

private:
    double bound_;
    double priorLever_;  // mm per degree
    double safety_;
    double sumTip_[2] = {0.0, 0.0};
    double sumAngle_[2] = {0.0, 0.0};
    double sumVar_[2] = {0.0, 0.0};
    double k_[2] = {0.0, 0.0};
    bool known_[2] = {false, false};
    double scale_ = 1.0;
};

}  // namespace vrcm
