#pragma once
// Paired-point rigid registration of fiducials (image to tracker) and its error analysis, as
// SlicerIGT's Fiducial Registration Wizard does it, with the error figures it reports and the
// checks it leaves to the user. Plain maths on value types; docs/images.md has the derivation.
//
// Registration (Arun, Huang and Blostein 1987; Umeyama 1991): with centroids m0, f0 of the
// moving points m_i and fixed points f_i and H = sum_i (m_i - m0)(f_i - f0)^T = U S V^T,
//     R = V diag(1, 1, d) U^T,   d = sign(det(V U^T)),   t = f0 - R m0,
// the rotation minimising sum |R m_i + t - f_i|^2; d = -1 is the reflection guard (without it a
// noisy or planar configuration can return a mirror image, det R = -1).
//
// Errors (Fitzpatrick, West and Maurer, IEEE TMI 17(5), 1998), for N fiducials with
// independent isotropic localisation error of RMS FLE (3-D, both sides combined):
//     FRE  = sqrt(mean_i |R m_i + t - f_i|^2)          (what the registration reports)
//     <FRE^2> = (1 - 2/N) FLE^2   so   FLE_est = FRE sqrt(N / (N - 2))
//     <TRE^2(r)> = (FLE^2 / N) (1 + (1/3) sum_k d_k^2 / f_k^2)
// where, in the moving frame, k runs over the principal axes of the fiducial configuration,
// d_k is the distance of the target r from axis k and f_k the RMS distance of the fiducials
// from it. FRE and TRE are uncorrelated for a given configuration (Fitzpatrick 2009): a small
// FRE does not promise a small TRE; the formula is the expectation.
//
// Checks (warnings, the result is still returned):
//   few-points        N == 3: the registration is exactly determined up to noise; FRE is
//                     computed from 3 residual degrees of freedom and tells little.
//   nearly-collinear  the second principal spread is below collinearRatio of the first:
//                     rotation about the fiducials' line is poorly determined (TRE grows
//                     away from the line).
//   swapped-pair      exchanging the tracker points of two fiducials lowers FRE below
//                     swapRatio of its value (and the two hold the largest residuals): the
//                     pair was most likely digitised in the wrong order.
//   outlier           (N >= 5) one residual exceeds outlierFactor times the RMS of the others.
// Refusals (BadInput): fewer than 3 pairs, different counts, non-finite points, or collinear
// (or coincident) points, for which no unique rotation exists.
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

struct RegistrationOptions {
    double collinearRatio = 0.1;   // warn when sqrt(lambda2 / lambda1) of the spread is below
    double swapRatio = 0.5;        // warn when a swap lowers FRE below this fraction of it
    double outlierFactor = 3.0;
};

struct RegistrationWarning {
    std::string code;      // "few-points", "nearly-collinear", "swapped-pair", "outlier"
    std::string message;   // one sentence, fiducials named by index (1-based) or label
    int first = -1;        // the fiducial(s) concerned, 0-based; -1 when none
    int second = -1;
};

// Principal axes of a point configuration (its spread about the centroid).
struct FiducialConfiguration {
    Vector3d centroid = Vector3d::Zero();
    Matrix3d axes = Matrix3d::Identity();    // columns: principal directions, largest spread first
    Vector3d spreadMm = Vector3d::Zero();    // RMS extent along each axis (sqrt of the eigenvalues)
    Vector3d rmsDistanceFromAxisMm = Vector3d::Zero();  // f_k of the TRE formula
};
FiducialConfiguration analyseConfiguration(const std::vector<Vector3d>& points);

struct RigidRegistration {
    Pose movingToFixed = Pose::Identity();   // e.g. imageToTracker
    double freMm = 0.0;                      // RMS of the residuals
    double fleEstimateMm = 0.0;              // FRE sqrt(N/(N-2)); 0 for N == 3 and FRE == 0
    std::vector<double> residualsMm;         // |R m_i + t - f_i|, in input order
    FiducialConfiguration configuration;     // of the moving points (the TRE frame)
    std::vector<RegistrationWarning> warnings;
    bool hasWarning(const std::string& code) const;
};

// `labels` (optional, same size) name fiducials in warnings; empty: "fiducial 3".
Result<RigidRegistration> registerPointsRigid(const std::vector<Vector3d>& moving,
                                              const std::vector<Vector3d>& fixed,
                                              const RegistrationOptions& options = {},
                                              const std::vector<std::string>& labels = {});

// Fitzpatrick and West's expected TRE (RMS, mm) at `target` (moving frame) for fiducials at
// `fiducials` (moving frame) localised with RMS error `fleMm`.
double expectedTreMm(const FiducialConfiguration& configuration, int fiducialCount, const Vector3d& target,
                     double fleMm);

// Just the fit (no checks): the least-squares rotation and translation, reflection guarded.
Pose fitRigid(const std::vector<Vector3d>& moving, const std::vector<Vector3d>& fixed);

}  // namespace vrcm
