#include "control/registration/PointRegistration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "control/core/Text.h"

namespace vrcm {

namespace {

Vector3d centroidOf(const std::vector<Vector3d>& p) {
    Vector3d c = Vector3d::Zero();
    for (const Vector3d& x : p) c += x;
    return c / static_cast<double>(p.size());
}

double freOf(const Pose& T, const std::vector<Vector3d>& moving, const std::vector<Vector3d>& fixed) {
    double s = 0.0;
    for (std::size_t i = 0; i < moving.size(); ++i) s += (T * moving[i] - fixed[i]).squaredNorm();
    return std::sqrt(s / static_cast<double>(moving.size()));
}

std::string nameOf(const std::vector<std::string>& labels, std::size_t i) {
    if (i < labels.size() && !labels[i].empty()) return "'" + labels[i] + "'";
    return "fiducial " + std::to_string(i + 1);
}

}  // namespace

bool RigidRegistration::hasWarning(const std::string& code) const {
    return std::any_of(warnings.begin(), warnings.end(), [&](const RegistrationWarning& w) { return w.code == code; });
}

FiducialConfiguration analyseConfiguration(const std::vector<Vector3d>& points) {
    FiducialConfiguration c;
    if (points.empty()) return c;
    c.centroid = centroidOf(points);
    Matrix3d scatter = Matrix3d::Zero();
    for (const Vector3d& p : points) scatter += (p - c.centroid) * (p - c.centroid).transpose();
    scatter /= static_cast<double>(points.size());
    const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(scatter);
    // Eigen sorts ascending: reverse so the largest spread comes first.
    Vector3d lambda;
    for (int k = 0; k < 3; ++k) {
        lambda[k] = std::max(0.0, eig.eigenvalues()[2 - k]);
        c.axes.col(k) = eig.eigenvectors().col(2 - k);
    }
    if (c.axes.determinant() < 0) c.axes.col(2) = -c.axes.col(2);
    for (int k = 0; k < 3; ++k) {
        c.spreadMm[k] = std::sqrt(lambda[k]);
        c.rmsDistanceFromAxisMm[k] = std::sqrt(lambda.sum() - lambda[k]);
    }
    return c;
}

double expectedTreMm(const FiducialConfiguration& conf, int fiducialCount, const Vector3d& target, double fleMm) {
    if (fiducialCount < 1) return std::numeric_limits<double>::infinity();
    const Vector3d r = target - conf.centroid;
    double sum = 0.0;
    for (int k = 0; k < 3; ++k) {
        const double fk2 = conf.rmsDistanceFromAxisMm[k] * conf.rmsDistanceFromAxisMm[k];
        const double along = r.dot(conf.axes.col(k));
        const double dk2 = std::max(0.0, r.squaredNorm() - along * along);
        if (fk2 <= 0.0) {
            if (dk2 > 0.0) return std::numeric_limits<double>::infinity();
            continue;
        }
        sum += dk2 / fk2;
    }
    return std::sqrt(fleMm * fleMm / fiducialCount * (1.0 + sum / 3.0));
}

Pose fitRigid(const std::vector<Vector3d>& moving, const std::vector<Vector3d>& fixed) {
    const Vector3d m0 = centroidOf(moving), f0 = centroidOf(fixed);
    Matrix3d H = Matrix3d::Zero();
    for (std::size_t i = 0; i < moving.size(); ++i) H += (moving[i] - m0) * (fixed[i] - f0).transpose();
    const Eigen::JacobiSVD<Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Matrix3d U = svd.matrixU(), V = svd.matrixV();
    Matrix3d D = Matrix3d::Identity();
    D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Matrix3d R = V * D * U.transpose();
    return makePose(R, f0 - R * m0);
}

Result<RigidRegistration> registerPointsRigid(const std::vector<Vector3d>& moving, const std::vector<Vector3d>& fixed,
                                              const RegistrationOptions& options,
                                              const std::vector<std::string>& labels) {
    const std::size_t n = moving.size();
    if (n != fixed.size())
        return Error{ErrorKind::BadInput,
                     format("%zu image fiducials but %zu tracker fiducials: each fiducial needs both", n, fixed.size())};
    if (n < 3)
        return Error{ErrorKind::BadInput,
                     format("%zu fiducial pair%s: a rigid registration needs at least 3 fiducials that are not on one "
                            "line (4 or more, spread around the target, for a meaningful error estimate)",
                            n, n == 1 ? "" : "s")};
    for (std::size_t i = 0; i < n; ++i)
        if (!moving[i].allFinite() || !fixed[i].allFinite())
            return Error{ErrorKind::BadInput, nameOf(labels, i) + " has a non-finite coordinate"};

    RigidRegistration r;
    r.configuration = analyseConfiguration(moving);
    const FiducialConfiguration fixedConf = analyseConfiguration(fixed);
    for (const FiducialConfiguration* c : {static_cast<const FiducialConfiguration*>(&r.configuration), &fixedConf}) {
        const char* side = c == &r.configuration ? "image" : "tracker";
        if (c->spreadMm[0] <= 1e-9)
            return Error{ErrorKind::BadInput, format("the %s fiducials all coincide: no registration exists", side)};
        if (c->spreadMm[1] <= 1e-6 * c->spreadMm[0])
            return Error{ErrorKind::BadInput,
                         format("the %s fiducials lie on one line: the rotation about it is undetermined; add a "
                                "fiducial off that line",
                                side)};
    }

    r.movingToFixed = fitRigid(moving, fixed);
    r.residualsMm.resize(n);
    for (std::size_t i = 0; i < n; ++i) r.residualsMm[i] = (r.movingToFixed * moving[i] - fixed[i]).norm();
    r.freMm = freOf(r.movingToFixed, moving, fixed);
    r.fleEstimateMm = r.freMm * std::sqrt(static_cast<double>(n) / static_cast<double>(n - 2));

    if (n == 3)
        r.warnings.push_back({"few-points",
                              "only 3 fiducials: the fit has 3 residual degrees of freedom and FRE says little about "
                              "the accuracy; use 4 or more, spread around the target",
                              -1, -1});
    for (const FiducialConfiguration* c : {static_cast<const FiducialConfiguration*>(&r.configuration), &fixedConf}) {
        const double ratio = c->spreadMm[1] / c->spreadMm[0];
        if (ratio < options.collinearRatio) {
            r.warnings.push_back(
                {"nearly-collinear",
                 format("the %s fiducials are nearly collinear (spread %.1f mm across their line against %.1f mm "
                        "along it): rotation about that line is poorly determined and TRE grows away from it",
                        c == &r.configuration ? "image" : "tracker", c->spreadMm[1], c->spreadMm[0]),
                 -1, -1});
            break;
        }
    }

    // A swapped pair: the exchange that best explains the residuals.
    int swapI = -1, swapJ = -1;
    if (r.freMm > 1e-9) {
        double best = std::numeric_limits<double>::infinity();
        std::vector<Vector3d> swapped = fixed;
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j) {
                std::swap(swapped[i], swapped[j]);
                const double fre = freOf(fitRigid(moving, swapped), moving, swapped);
                std::swap(swapped[i], swapped[j]);
                if (fre < best) {
                    best = fre;
                    swapI = static_cast<int>(i);
                    swapJ = static_cast<int>(j);
                }
            }
        const bool patternFits = swapI >= 0 && r.residualsMm[static_cast<std::size_t>(swapI)] > r.freMm &&
                                 r.residualsMm[static_cast<std::size_t>(swapJ)] > r.freMm;
        if (swapI >= 0 && best < options.swapRatio * r.freMm && patternFits) {
            r.warnings.push_back(
                {"swapped-pair",
                 format("%s and %s look swapped: their residuals are %.2f and %.2f mm, and exchanging their tracker "
                        "points lowers FRE from %.2f to %.2f mm; check the order they were touched in",
                        nameOf(labels, static_cast<std::size_t>(swapI)).c_str(),
                        nameOf(labels, static_cast<std::size_t>(swapJ)).c_str(),
                        r.residualsMm[static_cast<std::size_t>(swapI)], r.residualsMm[static_cast<std::size_t>(swapJ)],
                        r.freMm, best),
                 swapI, swapJ});
        } else {
            swapI = swapJ = -1;
        }
    }

    if (n >= 5 && swapI < 0) {
        const auto worst = static_cast<std::size_t>(
            std::max_element(r.residualsMm.begin(), r.residualsMm.end()) - r.residualsMm.begin());
        double others = 0.0;
        for (std::size_t i = 0; i < n; ++i)
            if (i != worst) others += r.residualsMm[i] * r.residualsMm[i];
        others = std::sqrt(others / static_cast<double>(n - 1));
        if (r.residualsMm[worst] > 1e-9 && r.residualsMm[worst] > options.outlierFactor * others)
            r.warnings.push_back({"outlier",
                                  format("%s has a residual of %.2f mm, %.1f times the RMS of the others (%.2f mm): "
                                         "check where it was localised in the image and touched",
                                         nameOf(labels, worst).c_str(), r.residualsMm[worst],
                                         r.residualsMm[worst] / std::max(others, 1e-12), others),
                                  static_cast<int>(worst), -1});
    }
    return r;
}

}  // namespace vrcm
