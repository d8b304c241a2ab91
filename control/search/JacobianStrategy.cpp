#include "control/search/JacobianStrategy.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "control/search/StrategyRegistry.h"

namespace vrcm {

JacobianStrategy::JacobianStrategy(const JacobianParameters& p, double toleranceDeg)
    : p_(p), tolerance_(toleranceDeg), trust_(p.trustRadiusDeg) {}

void JacobianStrategy::start(const Joint2& x, const Evaluation& e) {
    x_ = x;
    take(e);
    stage_ = Stage::ProbeAlpha;
    J_.setZero();
    trust_ = p_.trustRadiusDeg;
    failures_ = 0;
    reprobes_ = 0;
    probeSign_[0] = probeSign_[1] = 1;
}

void JacobianStrategy::beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                                  bool sameHeuristic) {
    tolerance_ = toleranceDeg;
    x_ = x;
    take(e);
    failures_ = 0;
    reprobes_ = 0;
    if (!sameHeuristic || stage_ != Stage::Servo) {
        stage_ = Stage::ProbeAlpha;
        J_.setZero();
        probeSign_[0] = probeSign_[1] = 1;
    }
}

double JacobianStrategy::probeSize() const {
    const double floorDeg = std::max(10.0 * sigmaAngleDeg_, 1e-3);
    return std::min(p_.probeDeg, std::max(angleDeg_, floorDeg));
}

StrategyDecision JacobianStrategy::probe(int j) {
    lastProbe_ = probeSize();
    stage_ = j == 0 ? Stage::AwaitAlpha : Stage::AwaitBeta;
    Joint2 dx = Joint2::Zero();
    dx(j) = probeSign_[j] * lastProbe_;
    return {false, x_ + dx};
}

Joint2 JacobianStrategy::gaussNewtonStep(double* resolutionDeg) const {
    const Eigen::Matrix2d JtJ = J_.transpose() * J_;
    const double mu = p_.damping * JtJ.trace() / 2.0;
    const Eigen::Matrix2d H = JtJ + mu * Eigen::Matrix2d::Identity();
    const Joint2 g = J_.transpose() * r_;
    const Joint2 dx = -H.inverse() * g;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(JtJ, Eigen::EigenvaluesOnly);
    const double smin = std::sqrt(std::max(es.eigenvalues()(0), 0.0));
    *resolutionDeg = smin > 0.0 ? sigmaR_ / smin : HUGE_VAL;
    return dx;
}

StrategyDecision JacobianStrategy::decide() {
    if (f_ <= 1e-15) return {true, x_};
    switch (stage_) {
        case Stage::ProbeAlpha:
        case Stage::AwaitAlpha: return probe(0);
        case Stage::ProbeBeta:
        case Stage::AwaitBeta: return probe(1);
        case Stage::Servo: break;
    }
    // A degenerate Jacobian (e.g. probes swamped by noise) cannot be inverted: re-probe.
    const Eigen::Matrix2d JtJ = J_.transpose() * J_;
    if (!(std::abs(JtJ.determinant()) > 1e-18 * std::max(1e-300, JtJ.trace() * JtJ.trace())))
        return probe(0);
    double resolution = 0.0;
    Joint2 dx = gaussNewtonStep(&resolution);
    const double tol = std::max(tolerance_, p_.noiseFactor * resolution);
    const double len = dx.norm();
    if (!(len >= tol)) {
        // A short step is only convergence if the reading agrees: a Jacobian corrupted by
        // noisy or shortened probes can predict a tiny step while the needle is still far off.
        const bool inconsistent = angleDeg_ > tolerance_ + 3.0 * sigmaAngleDeg_ + 2.0 * len;
        if (!inconsistent || reprobes_ >= 3) return {true, x_};
        ++reprobes_;
        return probe(0);
    }
    if (len > trust_) dx *= trust_ / len;
    return {false, x_ + dx};
}

void JacobianStrategy::observe(const Joint2& x, const Evaluation& e) {
    const Joint2 s = x - x_;
    const Vector3d y = e.residual - r_;
    const double fOld = f_;
    switch (stage_) {
        case Stage::AwaitAlpha:
            if (std::abs(s(0)) > 0.0) J_.col(0) = y / s(0);
            stage_ = Stage::ProbeBeta;
            break;
        case Stage::AwaitBeta:
            if (std::abs(s(1)) > 0.0) J_.col(1) = y / s(1);
            stage_ = Stage::Servo;
            trust_ = p_.trustRadiusDeg;
            failures_ = 0;
            break;
        case Stage::ProbeAlpha:
        case Stage::ProbeBeta: break;
        case Stage::Servo: {
            const double ss = s.squaredNorm();
            const double noise = 4.0 * std::sqrt(2.0) * std::max(sigmaR_, e.residualSigma);
            if (ss > 0.0 && (J_ * s).norm() > noise) J_ += (y - J_ * s) * s.transpose() / ss;
            if (e.objective < fOld) {
                trust_ = std::min(p_.trustRadiusDeg, std::max(trust_, 2.0 * std::sqrt(ss)));
                failures_ = 0;
            } else {
                trust_ = std::max(0.5 * std::sqrt(ss), 1e-9);
                if (++failures_ >= 3) {
                    stage_ = Stage::ProbeAlpha;
                    failures_ = 0;
                }
            }
            break;
        }
    }
    x_ = x;
    take(e);
}

void JacobianStrategy::reevaluate(const Evaluation& e) { take(e); }

void JacobianStrategy::take(const Evaluation& e) {
    r_ = e.residual;
    f_ = e.objective;
    sigmaR_ = e.residualSigma;
    angleDeg_ = e.angleDeg;
    sigmaAngleDeg_ = e.angleSigmaDeg;
}

void JacobianStrategy::refused() {
    switch (stage_) {
        case Stage::AwaitAlpha:
            probeSign_[0] = -probeSign_[0];
            stage_ = Stage::ProbeAlpha;
            break;
        case Stage::AwaitBeta:
            probeSign_[1] = -probeSign_[1];
            stage_ = Stage::ProbeBeta;
            break;
        default:
            trust_ *= 0.5;
            ++failures_;
            break;
    }
}

// ---- registration -------------------------------------------------------------------------

namespace {

const ParameterBinding<JacobianParameters>& jacobianParameters() {
    static const ParameterBinding<JacobianParameters> b =
        ParameterBinding<JacobianParameters>("jacobian")
            .real(&JacobianParameters::probeDeg, "probeDeg", "Probe size", "deg", 0.01, 30,
                  "size of each probing motion that estimates the Jacobian")
            .real(&JacobianParameters::trustRadiusDeg, "trustRadiusDeg", "Trust radius", "deg",
                  0.01, 90, "initial and maximal length of one Gauss-Newton step")
            .real(&JacobianParameters::damping, "damping", "Damping", "", 0, 1,
                  "Levenberg damping relative to trace(J^T J)/2")
            .real(&JacobianParameters::toleranceDeg, "toleranceDeg", "Tolerance", "deg", 1e-9, 10,
                  "converged when the next step is shorter than this")
            .real(&JacobianParameters::noiseFactor, "noiseFactor", "Noise factor", "", 0, 10,
                  "... or shorter than this many standard errors of the reading");
    return b;
}

}  // namespace

StrategyInfo jacobianStrategyInfo() {
    StrategyInfo s;
    s.name = "jacobian";
    s.label = "Jacobian (Broyden)";
    s.help = "Uncalibrated visual servoing: Broyden-updated Jacobian, damped Gauss-Newton steps";
    s.parameters = jacobianParameters().infos();
    s.toleranceDeg = [](const RunParameters& p) { return jacobianParameters().read(p).toleranceDeg; };
    s.make = [](const RunParameters& p, double toleranceDeg) -> std::unique_ptr<SearchStrategy> {
        return std::make_unique<JacobianStrategy>(jacobianParameters().read(p), toleranceDeg);
    };
    return s;
}

}  // namespace vrcm
