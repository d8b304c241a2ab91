#pragma once
// Safety near the patient: while the tip is at the entry, every rotation increment displaces
// the tip (it is off the fulcrum) until the compensating Cartesian move brings it back. This
// estimator bounds that displacement from what the tracker has shown, never from the
// kinematics, with the rotation stage's geometry as the model (docs/controller.md, "Safety
// near the patient"):
//
// The stage is Rx(alpha) Ry(beta) about the RCM point, the tip a fixed point p of the RCM
// frame. Beta turns the tip about an axis that turns with it: its lever k_beta (tip mm per
// commanded degree) is the same at every pose. Alpha turns the tip about a fixed axis, but the
// tip's distance from that axis depends on beta:
//     k_alpha(beta)^2 = s_a^2 (p_y^2 + (p_z cos b - p_x sin b)^2),   b = s_b beta (+ offset),
// so that between two poses |k_alpha(beta)^2 - k_alpha(beta')^2| <= D |sin(s_b (beta - beta'))|
// with D = s_a^2 (p_x^2 + p_z^2) = (s_a / s_b)^2 k_beta^2 (s_j the stage's true degrees per
// commanded degree, measured here from the sensor's own rotation). Neither lever depends on
// alpha.
//
// Each joint's squared lever is the pooled, noise-corrected upper confidence bound over its
// single-joint moves i (measured displacement m_i, its 3-D standard error sigma_i, commanded
// angle a_i):
//     k^2 = (sum (m_i^2 - sigma_i^2 + a_i^2 drift_i) + 2 sqrt(sum var_i)) / sum a_i^2,
// m_i^2 - sigma_i^2 being unbiased for the true squared displacement (the plain |m_i| of a
// small noisy move mostly measures the noise), var_i = 4 m_i^2 sigma_i^2 / 3 + 2 sigma_i^4 / 3
// its variance, and drift_i = D |sin(s_b (beta - beta_i))| (alpha only; D and s_b as upper
// bounds, the prior's squared lever while beta's lever or scale is unknown). A move mostly
// along one joint (the other's predicted share below a quarter) counts for that joint with the
// upper bound |dtip| + k_other |d_other|. Any other combined move whose displacement exceeds
// k_a |da| + k_b |db| by more than two standard errors raises both levers by the excess ratio.
// A joint whose lever has not been observed yet counts with the prior bound maxLeverMm (per
// radian).
//
// A proposed increment is shortened (scaled, keeping its direction) so that
//     |t - E| + margin.offset + safety * (k_a |da| + k_b |db|) + margin.perDeg * |d|_1 <= bound,
// |t - E| the measured distance of the tip from the entry (PlacementWorkflow). The bound is on
// the true tip's excursion from the point of the skin it rests on: the true point that the
// tracker and the calibrations read as the entry at the pose the motion starts from (the
// entry itself for an exact tool and a tracker without a static field). What lies between the
// measured and the true tip there is of two kinds (ExcursionMargin, docs/controller.md):
//  - the reading's jitter (two standard errors of the tip, in `offset`);
//  - the static errors (the tool calibration's, the tracker's field), which are the same at
//    the same pose: they shift the resting point, not the excursion from it; what they add to
//    a motion is their CHANGE over it, bounded per degree turned (`perDeg`).
// k_a is taken at the worse end of the move's beta interval.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/geometry/Geometry.h"

namespace vrcm {

// What may lie between the measured and the true tip (3-D standard errors, mm) and the margin
// they make near the patient. The static error of the measured tip at a pose is
//     s = b(p_s) + r(p_s) x R p + R delta
// (b, r the field's position and orientation errors at the sensor's position p_s, p the tip
// in the sensor frame, R the sensor's orientation, delta the tool calibration's tip error).
// Between two poses a rotation theta (rad) apart whose sensor positions are d apart,
//     |Delta s| <= theta (sigma_tool + sigma_static) + 2 sigma_static d / L    (RMS)
// with sigma_static^2 = rms(b)^2 + (2/3) rms(r)^2 |p|^2 the tip's static error and L the
// field's correlation length: a smooth field's error changes by rms(b) d / L over d (its
// rotation part, a derivative field, by sqrt(3) rms(r) d / L), and a fixed error vector turns
// by at most theta |.|. Over a rotation of the tip's excursion e, the sensor moves by at most
// d <= e + theta |p|. Without a known length (L <= 0) two poses' field errors count as
// independent (sqrt(2) sigma_static).
struct ExcursionMargin {
    static constexpr double kSigmas = 2.0;
    double readingMm = 0.0;       // the reading's standard error of the tip
    double toolMm = 0.0;          // the tool calibration's standard error of the tip (delta)
    double staticMm = 0.0;        // the tracker's static error at the tip (sigma_static)
    double staticLengthMm = 0.0;  // L, the distance over which it changes
    double leverMm = 0.0;         // |p|, the tip's distance from the sensor
    double boundMm = 0.0;         // e's bound (the excursion bound)
    double safety = 1.0;          // true degrees per commanded degree, upper bound
    // kSigmas (reading + the static change of a zero step: the sensor moving by e).
    double offsetMm() const;
    // kSigmas times the static change per commanded degree (|da| + |db|).
    double perDegMm() const;
    // The offset with an infinitely long reading: when it alone fills the bound no step is safe.
    double floorMm() const;
    // How much the static error changes the tip over a translation of moveMm: 2 sigma_static d
    // / L over d, at most sqrt(2) sigma_static (two independent poses, also where L is unknown).
    // 0 without a static error.
    double fieldChangeMm(double moveMm) const;
    // "2 x (reading 0.20 + field 0.02) mm + 2 x (tool calibration 0.58 + ...) mm/rad"
    std::string describe() const;
};

// The tip's displacement over a rotation predicted as a vector (the swept compensation,
// docs/controller.md): meanMm in the tracker frame, and errorMm a bound on the true
// displacement's distance from it (two standard errors of the fit plus the model's terms).
// For the move t dTheta (t in [0, 1]) the error bound is t errorMm + t^2 quadraticErrorMm (the
// move's own second-order and arc terms grow with the square of its angle).
struct DisplacementPrediction {
    bool known = false;
    Vector3d meanMm = Vector3d::Zero();
    double errorMm = 0.0;
    double quadraticErrorMm = 0.0;
};

class ExcursionEstimator {
public:
    // The sweep start's allowance for the move there, in multiples of its error bound (sweptStart).
    static constexpr double kStartSigmas = 3.0;

    ExcursionEstimator(double boundMm, double maxLeverMm, double safetyFactor);

    // A rotation of (dAlpha, dBeta) commanded degrees, begun at commanded beta betaDeg, moved
    // the measured tip by dTipMm, known to sigmaMm (3-D standard error of the difference of
    // the two readings), and turned the sensor by rotatedDeg, known to rotatedSigmaDeg.
    void observe(const Eigen::Vector2d& dThetaDeg, double betaDeg, const Vector3d& dTipMm,
                 double sigmaMm = 0.0, double rotatedDeg = -1.0, double rotatedSigmaDeg = 0.0);
    bool leverKnown(int joint) const { return !obs_[joint].empty(); }
    // Upper bound of the joint's lever (tip mm per commanded degree) at commanded beta; the
    // prior while the joint is unobserved.
    double leverMmPerDeg(int joint, double betaDeg) const;
    // safety * (k_a |da| + k_b |db|) + perDegMm (|da| + |db|), k_a the larger over
    // [beta, beta + dBeta].
    double predictedExcursionMm(const Eigen::Vector2d& dThetaDeg, double betaDeg,
                                double perDegMm = 0.0) const;
    // The longest multiple t in [0, 1] of dTheta allowed with the tip `offsetMm` (reading
    // margin included) from the entry now and the static change perDegMm; returns t * dTheta.
    Eigen::Vector2d clip(const Eigen::Vector2d& dThetaDeg, double betaDeg, double offsetMm,
                         double perDegMm = 0.0) const;
    // The vector model (the swept compensation). The tool is a rigid body turning about the
    // RCM point, which is fixed in the sensor frame: in the sensor frame beta's displacement
    // per commanded degree (s_b b x r) is the same at every pose, alpha's (s_a a x r, a seen
    // from the sensor) turns about b as beta changes, by at most s_b |dbeta| times
    // s_a |r| <= sqrt(k_a(beta)^2 + D) (D as above), and neither depends on alpha. The
    // displacements seen, rotated into the sensor frame of the pose each began at, are fitted
    // as dtip_s = J_s (da, db) by weighted least squares over the moves nearest in beta
    // (nested pools; the one with the least upper bound |mean| + error wins). The error bound is
    // two standard errors of the prediction (scaled up by the fit's residuals when they exceed
    // the readings' noise) plus: the pooled moves' own drift (alpha's column over their beta
    // distance) and second-order terms carried through the fit's weights, the move's second-order
    // and arc terms (5/8 theta |mean|), its execution error (executionErrorFraction() of each
    // joint's share) and the sensor orientation's error (two standard errors).
    //   sensorRotation: the sensor's orientation (tracker frame) where the move begins.
    void observeVector(const Eigen::Vector2d& dThetaDeg, double betaDeg,
                       const Matrix3d& sensorRotation, const Vector3d& dTipMm, double sigmaMm);
    DisplacementPrediction predictDisplacement(const Eigen::Vector2d& dThetaDeg, double betaDeg,
                                               const Matrix3d& sensorRotation,
                                               double rotationSigmaDeg) const;
    // The longest multiple t dTheta (t in [0, 1]) whose swept path keeps
    //     max(|v|, |v + mean| + error + quadraticError + perDegMm |t dTheta|_1) + offsetMm
    //         <= bound,
    // predicted for the step t dTheta itself (v the tip's measured offset from the entry now,
    // offsetMm the margin's constant part); zero when nothing is predicted. The distance from
    // a point along the chord is convex, so the path's largest value is at one of its ends;
    // the arc's sagitta is in the error.
    Eigen::Vector2d sweptClip(const Eigen::Vector2d& dThetaDeg, double betaDeg,
                              const Matrix3d& sensorRotation, double rotationSigmaDeg,
                              const Vector3d& offsetFromEntryMm, double offsetMm,
                              double perDegMm) const;
    // Where to put the tip (relative to the entry) so that a rotation sweeps it across the
    // entry, for the longest step t dTheta that then fits (in *stepDeg): minus rho along the
    // prediction (|mean| = m, error radius g = errors + perDegMm |t dTheta|_1), so that the
    // sweep ends at most |m - rho| + g from the entry: rho = (m + g) / 2 (both ends equally far)
    // where allowed, within [m + g - (bound - offsetMm), min(m, start room)]. The start room:
    // the move there, from the tip's offset v, misses by at most kStartSigmas f of its length
    // (f the translation's error bound, RunParameters::moveErrorBound), from a reading of
    // standard error readingMm; both count with one standard error more than the margin's two
    // (the sweep puts the tip near the edge of the room on every step, so the allowance is for a
    // run of hundreds of moves, not for one: with two, a noise-free tracker saw a 3-sigma miss
    // take the tip 0.004 mm past the bound): (bound - offsetMm - readingMm - 3 f |v|) /
    // (1 + 3 f). Zero when no step fits so.
    Vector3d sweptStart(const Eigen::Vector2d& dThetaDeg, double betaDeg,
                        const Matrix3d& sensorRotation, double rotationSigmaDeg,
                        const Vector3d& offsetFromEntryMm, double offsetMm, double perDegMm,
                        double moveErrorBound, double readingMm,
                        Eigen::Vector2d* stepDeg = nullptr) const;
    double boundMm() const { return bound_; }
    // The rotation stage's execution error per move, as a fraction of each joint's commanded
    // motion, that the vector model allows: safety - 1 until measured (kMinTurns rotations),
    // then kSigmas times a bound e on its standard deviation, never more than safety - 1. With
    // the stage's scales s_j fitted (scaleBound's least squares, central), a move's measured
    // angle phi misses phi0 = sqrt(s_a^2 da^2 + s_b^2 db^2) by
    //     (s_a^2 da^2 e_a + s_b^2 db^2 e_b) / phi0 + noise,
    // so the n moves' sum of squares n / (n - 2) sum r_i^2 (2 scales fitted) has expectation
    // e^2 sum w_i + sum nu_i and variance sum 2 (nu_i + e^2 w_i)^2, with
    // w_i = (s_a^4 da^4 + s_b^4 db^4) / phi0^2 and nu_i the angle's variance along the
    // rotation (a third of the 3-D one). e^2 is the largest whose expectation lies within one
    // standard error above the sum seen (a sum below the noise's own expectation counts as
    // that noise): a prediction bound for the next move's error, docs/controller.md.
    double executionErrorFraction() const;
    // The joint's scale (true degrees per commanded degree) as measured from the sensor's
    // rotation: upper (upper = true) or lower confidence bound; negative when not measured.
    double scaleBound(int joint, bool upper) const;

  private:
    struct Observation {
        double angleDeg;  // |commanded angle|
        double y;         // m^2 - sigma^2
        double var;       // its variance
        double betaDeg;   // commanded beta at the move (alpha: where it was measured)
    };
    struct VectorObservation {
        Eigen::Vector2d dDeg;   // commanded
        double betaLo, betaHi;  // commanded beta over the move
        Vector3d dTipSensorMm;  // the displacement in the sensor frame where it began
        double weight;          // per-axis 1 / variance
    };
    std::vector<VectorObservation> vecObs_;
    // Alpha's drift coefficient D (mm^2 per commanded deg^2) and beta's scale upper bound
    // (infinite when not measured).
    void alphaDrift(double& D, double& sbUp) const;
    double squaredLever(int joint, double betaLo, double betaHi) const;
    double lever(int joint, double betaLo, double betaHi) const;
    void add(int joint, double moved, double sigma, double angle, double betaDeg);

    double bound_;
    double priorLever_;  // mm per degree
    double safety_;
    std::vector<Observation> obs_[2];
    // Sensor rotation per commanded degree from every move: the two axes are perpendicular,
    // so phi^2 = s_a^2 da^2 + s_b^2 db^2 (first order); least squares in (s_a^2, s_b^2).
    Eigen::Matrix2d rotA_ = Eigen::Matrix2d::Zero();     // sum x x^T, x = (da^2, db^2)
    Eigen::Matrix2d rotVarA_ = Eigen::Matrix2d::Zero();  // sum var_i x x^T
    Eigen::Vector2d rotB_ = Eigen::Vector2d::Zero();     // sum x (phi^2 - sigma^2)
    double scale_ = 1.0;
    // Every rotation's commanded squares, its measured angle (deg) and that angle's variance
    // along the rotation (deg^2): the execution error's measure.
    struct Turn {
        double a2, b2, phiDeg, varDeg2;
    };
    std::vector<Turn> turns_;
    double executionBound_ = -1.0;  // kSigmas e (upper), negative while not measured
    void measureExecution();
    double priorExecution() const;  // safety - 1
    // Both scales resolved by the turns' least squares (rotA_ well conditioned).
    bool bothScalesResolved() const;
};

}  // namespace vrcm
