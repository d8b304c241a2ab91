#pragma once
// The simulated tracker's static error (docs/scenario-format.md, "Tracker error models"): a
// smooth, seeded field over the tracker volume plus an optional local source (metal), both
// functions of the sensor's TRUE position p in the tracker frame (the undistorted world):
//
//   reported pose = (Exp(r(p)) R, t + b(p))      for a true pose (R, t), p = t,
//
// then the jitter (white or AR(1), SimulatedWorld) is applied on top.
//
// The field is a warp of space. b(p) is a sum of K random Fourier features,
//     b(p) = A sum_k c_k cos(w_k . p + phi_k),   c_k ~ N(0, I3), w_k ~ N(0, I3 / L^2),
//     phi_k ~ U[0, 2 pi),
// a Gaussian-process-like field with squared-exponential correlation exp(-|d|^2 / (2 L^2))
// (L = correlation_length_mm): the same pose always reads the same bias and poses a few mm
// apart read nearly the same one. The orientation bias is the warp's local rotation,
//     r(p) = B * (1/2) curl b(p),
// the rotation a small rigid body (or an optical tracker's marker set) sees through a smooth
// warp, so where the needle is aligned and where its path was digitised the two biases agree.
// A and B are chosen so that the 3-D RMS of |b| and of the angle |r| over the working volume
// (a cube of side volume_size_mm centred at volume_center_mm, midpoint rule on a 16^3 grid)
// are exactly the stated RMS values; the field is statistically the same outside the volume.
// The warp's own rotation has RMS angle about sqrt(3/2) (rms_b / sqrt(3)) / L, so B is 1 (r is
// exactly the rotation the position warp implies) only when L = sqrt(3/2) (rms_b / sqrt(3)) /
// rms_r; for fob-2004-field (2.54 mm, 0.5 deg, L = 80 mm) B is about 0.39: the sensor turns less
// than the warp would turn it.
//
// Metal at m: with d = p - m and rho = max(|d|, core_radius_mm),
//     b_metal(p) = e_pos (r_ref / rho)^3 d / |d|,   r_metal(p) = e_rot (r_ref / rho)^3 axis:
// both grow as 1/r^3 towards the metal and are held at their core-radius values inside it.
//
// Randomness: the field's coefficients are drawn once, at construction, from the stream the
// caller gives (SimulatedWorld's field stream); evaluating the field draws nothing. Plain
// C++ and Eigen; immutable after construction, so any thread may read it.
#include <random>
#include <vector>

#include "control/geometry/Geometry.h"
#include "devices/files/Scenario.h"

namespace vrcm {

class TrackerDistortion {
public:
    // Random features in the field (more: closer to a Gaussian process, slower to evaluate).
    static constexpr int kFeatures = 64;

    // A field from the spec's distortion (if any) and metal (if any). fieldStream supplies the
    // field's coefficients (unused without a distortion).
    TrackerDistortion(const TrackerSpec& spec, std::mt19937_64 fieldStream);

    // Anything to apply (a field with a non-zero RMS, or metal).
    bool active() const { return active_; }
    // b(p) in mm and r(p) as a rotation vector in radians, field and metal together.
    Vector3d positionBiasMm(const Vector3d& pMm) const;
    Vector3d rotationBiasRad(const Vector3d& pMm) const;
    // The reported (static part of the) pose for a true pose.
    Pose apply(const Pose& truth) const;
    // The true point whose position the tracker reads as readingMm: solves p + b(p) = reading
    // by fixed-point iteration (converges where |grad b| < 1: everywhere in a smooth field;
    // inside a strong metal source's core the last iterate is returned).
    Vector3d worldPointReadAs(const Vector3d& readingMm) const;

    // The field alone (no metal), unscaled parts exposed for tests of the normalisation.
    Vector3d fieldPositionBiasMm(const Vector3d& pMm) const;
    Vector3d fieldRotationBiasRad(const Vector3d& pMm) const;

private:
    void evaluate(const Vector3d& p, Vector3d* b, Vector3d* halfCurl) const;

    bool active_ = false;
    bool field_ = false;
    std::vector<Vector3d> c_, w_;
    std::vector<double> phi_;
    double positionScale_ = 0.0;  // A
    double rotationScale_ = 0.0;  // B
    std::optional<MetalSpec> metal_;
};

}  // namespace vrcm
