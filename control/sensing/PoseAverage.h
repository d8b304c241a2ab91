#pragma once
// One tracker reading from many samples: the mean pose and the standard errors of that mean,
// for white or temporally correlated jitter (docs/controller.md, "Noise-aware sensing").
// devices/session/RunSession averages every reading with it, and its stop rule compares these
// standard errors with the phase's targets.
//
// Mean: translation by Welford; rotation as the mean of the rotation vectors of R0^T R_i in
// the tangent space of the first sample (exact to first order for tracker noise).
//
// Standard errors. With independent samples, SE^2 = s^2 / n per component (s^2 the sample
// variance), summed over the three components (a 3-D standard error, an RMS angle for the
// rotation). With first-order autoregressive (AR(1)) jitter of lag-1 correlation rho, n
// samples close in time buy less: the variance of their mean is sigma^2 / n_eff,
//     n_eff = n^2 / (n + 2 sum_{k=1}^{n-1} (n - k) rho^k)   (-> n (1 - rho) / (1 + rho)),
// and s^2 itself underestimates sigma^2 (E s^2 = sigma^2 n (1 - 1/n_eff) / (n - 1)), so
//     SE^2 = (s^2 / n) (n - 1) / (n_eff - 1),
// which is s^2 / n again for rho = 0 and infinite while n_eff <= 1 (no early stop then).
// rho comes from a known correlation time tau of the tracker's jitter (rho = exp(-dt / tau),
// dt the mean spacing of the samples averaged) and/or is estimated from the samples (the
// pooled lag-1 autocorrelation of the translation and rotation components, clamped to
// [0, 0.99]); with both, the larger is used. With neither, every operation is exactly the
// independent-sample one.
//
// Plain value type, no I/O; poses are sensorToTracker (tracker frame), times in seconds.
#include <vector>

#include "control/geometry/Geometry.h"

namespace vrcm {

struct SampleCorrelation {
    double correlationTimeS = 0.0;  // known AR(1) correlation time of the jitter; 0: none known
    bool estimate = false;          // estimate rho from the samples themselves
    bool any() const { return correlationTimeS > 0.0 || estimate; }
};

// n_eff of n samples of an AR(1) sequence with lag-1 correlation rho in [0, 1).
double ar1EffectiveSamples(int n, double rho);
// The factor sqrt((n - 1) / (n_eff - 1)) that turns s / sqrt(n) into the standard error of the
// mean; 1 for rho = 0, +infinity when n_eff <= 1.
double ar1StdErrorFactor(int n, double rho);
// Lag-1 autocorrelation of series sampled dtS apart with correlation time tauS.
double ar1Correlation(double dtS, double tauS);

class PoseAverage {
public:
    explicit PoseAverage(SampleCorrelation correlation = {}) : corr_(correlation) {}

    void add(const Pose& sensorToTracker, double acquiredAtS);
    int count() const { return n_; }
    Pose mean() const;
    double positionStdErrMm() const;
    double rotationStdErrDeg() const;
    // The lag-1 correlation the standard errors assume (0 without SampleCorrelation), and the
    // effective number of independent samples it gives.
    double correlation() const;
    double effectiveSamples() const { return ar1EffectiveSamples(n_, correlation()); }

private:
    double estimatedCorrelation(const std::vector<Vector3d>& series, const Vector3d& mean) const;

    SampleCorrelation corr_;
    int n_ = 0;
    Matrix3d R0_ = Matrix3d::Identity();
    Vector3d meanT_ = Vector3d::Zero(), m2T_ = Vector3d::Zero();
    Vector3d meanV_ = Vector3d::Zero(), m2V_ = Vector3d::Zero();
    double firstS_ = 0.0, lastS_ = 0.0;
    std::vector<Vector3d> t_, v_;  // kept only when estimating the correlation
};

}  // namespace vrcm
