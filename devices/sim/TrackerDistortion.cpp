#include "devices/sim/TrackerDistortion.h"

#include <cmath>

namespace vrcm {

namespace {

constexpr int kGrid = 16;  // normalisation grid points per axis over the working volume

Matrix3d expRotationOf(const Vector3d& w) {
    const double a = w.norm();
    if (a == 0.0) return Matrix3d::Identity();
    return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

}  // namespace

TrackerDistortion::TrackerDistortion(const TrackerSpec& spec, std::mt19937_64 rng) : metal_(spec.metal) {
    if (spec.metal && (spec.metal->positionErrorMm > 0 || spec.metal->orientationErrorDeg > 0)) active_ = true;
    if (!spec.distortion) return;
    const DistortionSpec& d = *spec.distortion;
    if (!(d.positionRmsMm > 0 || d.orientationRmsDeg > 0)) return;
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 2.0 * kPi);
    c_.resize(kFeatures);
    w_.resize(kFeatures);
    phi_.resize(kFeatures);
    for (int k = 0; k < kFeatures; ++k) {
        for (int a = 0; a < 3; ++a) c_[static_cast<std::size_t>(k)][a] = normal(rng);
        for (int a = 0; a < 3; ++a) w_[static_cast<std::size_t>(k)][a] = normal(rng) / d.correlationLengthMm;
        phi_[static_cast<std::size_t>(k)] = uniform(rng);
    }
    // Scale both parts to their RMS over the working volume (midpoint rule).
    double sumB = 0.0, sumR = 0.0;
    const double h = d.volumeSizeMm / kGrid;
    const Vector3d corner = d.volumeCenterMm - Vector3d::Constant(0.5 * d.volumeSizeMm);
    for (int i = 0; i < kGrid; ++i)
        for (int j = 0; j < kGrid; ++j)
            for (int k = 0; k < kGrid; ++k) {
                const Vector3d p = corner + h * Vector3d(i + 0.5, j + 0.5, k + 0.5);
                Vector3d b, r;
                evaluate(p, &b, &r);
                sumB += b.squaredNorm();
                sumR += r.squaredNorm();
            }
    const double n = static_cast<double>(kGrid) * kGrid * kGrid;
    const double rmsB = std::sqrt(sumB / n), rmsR = std::sqrt(sumR / n);
    positionScale_ = rmsB > 0 ? d.positionRmsMm / rmsB : 0.0;
    rotationScale_ = rmsR > 0 ? degToRad(d.orientationRmsDeg) / rmsR : 0.0;
    field_ = true;
    active_ = true;
}

void TrackerDistortion::evaluate(const Vector3d& p, Vector3d* b, Vector3d* halfCurl) const {
    Vector3d sb = Vector3d::Zero(), sc = Vector3d::Zero();
    for (std::size_t k = 0; k < c_.size(); ++k) {
        const double phase = w_[k].dot(p) + phi_[k];
        if (b) sb += std::cos(phase) * c_[k];
        // curl(c cos(w.p + phi)) = grad(cos(.)) x c = -sin(.) w x c
        if (halfCurl) sc -= 0.5 * std::sin(phase) * w_[k].cross(c_[k]);
    }
    if (b) *b = sb;
    if (halfCurl) *halfCurl = sc;
}

Vector3d TrackerDistortion::fieldPositionBiasMm(const Vector3d& p) const {
    if (!field_) return Vector3d::Zero();
    Vector3d b;
    evaluate(p, &b, nullptr);
    return positionScale_ * b;
}

Vector3d TrackerDistortion::fieldRotationBiasRad(const Vector3d& p) const {
    if (!field_) return Vector3d::Zero();
    Vector3d r;
    evaluate(p, nullptr, &r);
    return rotationScale_ * r;
}

Vector3d TrackerDistortion::positionBiasMm(const Vector3d& p) const {
    Vector3d b = fieldPositionBiasMm(p);
    if (metal_) {
        const Vector3d d = p - metal_->positionMm;
        const double dist = d.norm();
        if (dist > 0.0) {
            const double rho = std::max(dist, metal_->coreRadiusMm);
            const double f = std::pow(metal_->referenceDistanceMm / rho, 3);
            b += metal_->positionErrorMm * f * (d / dist);
        }
    }
    return b;
}

Vector3d TrackerDistortion::rotationBiasRad(const Vector3d& p) const {
    Vector3d r = fieldRotationBiasRad(p);
    if (metal_) {
        const double rho = std::max((p - metal_->positionMm).norm(), metal_->coreRadiusMm);
        const double f = std::pow(metal_->referenceDistanceMm / rho, 3);
        r += degToRad(metal_->orientationErrorDeg) * f * metal_->orientationAxis;
    }
    return r;
}

Pose TrackerDistortion::apply(const Pose& truth) const {
    if (!active_) return truth;
    const Vector3d p = truth.translation();
    return makePose(expRotationOf(rotationBiasRad(p)) * truth.linear(), p + positionBiasMm(p));
}

Vector3d TrackerDistortion::worldPointReadAs(const Vector3d& reading) const {
    if (!active_) return reading;
    Vector3d p = reading;
    for (int it = 0; it < 200; ++it) {
        // Damped after the first 50 iterations, for the steep gradients near a metal core.
        const double damping = it < 50 ? 1.0 : 0.5;
        const Vector3d next = p + damping * (reading - positionBiasMm(p) - p);
        const bool done = (next - p).norm() < 1e-10;
        p = next;
        if (done) break;
    }
    return p;
}

}  // namespace vrcm
