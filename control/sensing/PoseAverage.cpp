#include "control/sensing/PoseAverage.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vrcm {

double ar1EffectiveSamples(int n, double rho) {
    if (n <= 0) return 0.0;
    if (rho <= 0.0) return static_cast<double>(n);
    // n + 2 sum_{k=1}^{n-1} (n - k) rho^k, in closed form.
    const double nn = static_cast<double>(n);
    const double r = std::min(rho, 1.0 - 1e-12);
    const double s = r * (nn * (1.0 - r) - (1.0 - std::pow(r, nn))) / ((1.0 - r) * (1.0 - r));
    return nn * nn / (nn + 2.0 * s);
}

double ar1StdErrorFactor(int n, double rho) {
    if (rho <= 0.0) return 1.0;
    const double neff = ar1EffectiveSamples(n, rho);
    if (!(neff > 1.0 + 1e-12)) return std::numeric_limits<double>::infinity();
    return std::sqrt((n - 1.0) / (neff - 1.0));
}

double ar1Correlation(double dtS, double tauS) {
    if (!(tauS > 0.0) || !(dtS >= 0.0)) return 0.0;
    return std::exp(-dtS / tauS);
}

void PoseAverage::add(const Pose& p, double acquiredAtS) {
    if (n_ == 0) {
        R0_ = p.linear();
        firstS_ = acquiredAtS;
    }
    lastS_ = acquiredAtS;
    const Eigen::AngleAxisd aa(R0_.transpose() * p.linear());
    const Vector3d v = aa.angle() * aa.axis();
    ++n_;
    const Vector3d dT = p.translation() - meanT_;
    meanT_ += dT / n_;
    m2T_ += dT.cwiseProduct(p.translation() - meanT_);
    const Vector3d dV = v - meanV_;
    meanV_ += dV / n_;
    m2V_ += dV.cwiseProduct(v - meanV_);
    if (corr_.estimate) {
        t_.push_back(p.translation());
        v_.push_back(v);
    }
}

Pose PoseAverage::mean() const {
    Pose p = Pose::Identity();
    const double a = meanV_.norm();
    p.linear() = a > 0.0 ? Matrix3d(R0_ * Eigen::AngleAxisd(a, meanV_ / a).toRotationMatrix()) : R0_;
    p.translation() = meanT_;
    return p;
}

double PoseAverage::estimatedCorrelation(const std::vector<Vector3d>& x, const Vector3d& mean) const {
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const Vector3d d = x[i] - mean;
        den += d.squaredNorm();
        if (i > 0) num += d.dot(x[i - 1] - mean);
    }
    if (!(den > 0.0)) return 0.0;
    return std::clamp(num / den, 0.0, 0.99);
}

double PoseAverage::correlation() const {
    if (!corr_.any() || n_ < 2) return 0.0;
    double rho = 0.0;
    if (corr_.correlationTimeS > 0.0) rho = ar1Correlation((lastS_ - firstS_) / (n_ - 1), corr_.correlationTimeS);
    if (corr_.estimate && n_ >= 3)
        rho = std::max({rho, estimatedCorrelation(t_, meanT_), estimatedCorrelation(v_, meanV_)});
    return rho;
}

double PoseAverage::positionStdErrMm() const {
    if (n_ <= 1) return 0.0;
    const double white = std::sqrt(m2T_.sum() / (n_ - 1) / n_);
    if (!corr_.any() || white == 0.0) return white;
    return white * ar1StdErrorFactor(n_, correlation());
}

double PoseAverage::rotationStdErrDeg() const {
    if (n_ <= 1) return 0.0;
    const double white = radToDeg(std::sqrt(m2V_.sum() / (n_ - 1) / n_));
    if (!corr_.any() || white == 0.0) return white;
    return white * ar1StdErrorFactor(n_, correlation());
}

}  // namespace vrcm
