#include "control/search/JacobianStrategy.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "control/geometry/Geometry.h"
#include "control/search/StrategyRegistry.h"

namespace vrcm {

namespace {

// The relative execution error the model fit allows each motion (docs/controller.md).
constexpr double kExecutionFraction = 0.01;

// The rotation by the rotation vector v (|v| radians about v).
Matrix3d rotationByVector(const Vector3d& v) {
    return Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix();
}

Vector3d logMap(const Matrix3d& R) {
    const Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}

// Two unit vectors perpendicular to the unit vector v and to each other.
void tangents(const Vector3d& v, Vector3d* e1, Vector3d* e2) {
    const Vector3d t = std::abs(v.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
    *e1 = v.cross(t).normalized();
    *e2 = v.cross(*e1);
}

double wrapRad(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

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
    probes_ = 0;
    probeSign_[0] = probeSign_[1] = 1;
    model_ = JointModel{};
    seen_.clear();
    otherSolution_ = false;
    modelRefusals_ = 0;
    fullProbes_ = false;
    pending_ = lastCorrection_ = Correction{};
    record(x, e);
}

void JacobianStrategy::beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                                  bool sameHeuristic) {
    tolerance_ = toleranceDeg;
    x_ = x;
    take(e);
    record(x, e);
    failures_ = 0;
    reprobes_ = 0;
    modelRefusals_ = 0;
    otherSolution_ = false;
    pending_ = lastCorrection_ = Correction{};
    if (useModel()) {
        // Translations do not turn the sensor: the joint model holds whatever the heuristic.
        stage_ = Stage::Servo;
        return;
    }
    if (!sameHeuristic || stage_ != Stage::Servo) {
        stage_ = Stage::ProbeAlpha;
        J_.setZero();
        probeSign_[0] = probeSign_[1] = 1;
    }
}

double JacobianStrategy::probeSize() const {
    if (fullProbes_) return p_.probeDeg;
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

// ---- the rotation-joint model ---------------------------------------------------------------

Matrix3d JacobianStrategy::predict(const JointModel& m, const Matrix3d& R, const Joint2& d) {
    return rotationFromAxisAngleDeg(m.a, m.sa * d(0)) *
           rotationFromAxisAngleDeg(R * m.b, m.sb * d(1)) * R;
}

void JacobianStrategy::record(const Joint2& x, const Evaluation& e) {
    if (!e.haveOrientation) return;
    const double sigma = std::max(degToRad(e.orientationSigmaDeg), 1e-9);
    // A new reading at the same position (a re-reading, a new phase after translations, which
    // do not turn the sensor) replaces the old one when it is better.
    if (!seen_.empty() && (seen_.back().x - x).norm() == 0.0) {
        if (sigma <= seen_.back().sigmaRad) {
            seen_.back().R = e.orientation;
            seen_.back().sigmaRad = sigma;
        }
        return;
    }
    seen_.push_back(Seen{x, e.orientation, sigma, false});
}

void JacobianStrategy::fitModel() {
    // Levenberg-Marquardt over (a, b on their spheres, s_a, s_b): the residual of each motion
    // is the rotation between the orientation seen after it and the one the model predicts,
    // in units of the two readings' standard errors.
    struct Pair {
        const Seen* from;
        const Seen* to;
        double w;
    };
    std::vector<Pair> pairs;
    for (std::size_t i = 1; i < seen_.size(); ++i) {
        const Joint2 s = seen_[i].x - seen_[i - 1].x;
        if (s.norm() == 0.0 || seen_[i].afterMismatch) continue;
        // An open-loop stage executes a move with an error proportional to it (the contract's
        // execution_error, up to about 1 %): a long move pins the axes but not the scales.
        const double exec = kExecutionFraction * degToRad(s.norm());
        pairs.push_back({&seen_[i - 1], &seen_[i],
                         1.0 / std::sqrt(seen_[i - 1].sigmaRad * seen_[i - 1].sigmaRad +
                                         seen_[i].sigmaRad * seen_[i].sigmaRad + exec * exec)});
    }
    if (pairs.size() < 2) return;
    const int n = 3 * static_cast<int>(pairs.size());
    auto residuals = [&](const JointModel& m) {
        Eigen::VectorXd r(n);
        for (std::size_t k = 0; k < pairs.size(); ++k) {
            const Matrix3d pred = predict(m, pairs[k].from->R, pairs[k].to->x - pairs[k].from->x);
            r.segment<3>(3 * k) = pairs[k].w * logMap(pairs[k].to->R * pred.transpose());
        }
        return r;
    };
    auto moved = [](const JointModel& m, const Eigen::Matrix<double, 6, 1>& d) {
        JointModel q = m;
        Vector3d e1, e2;
        tangents(m.a, &e1, &e2);
        const Vector3d va = d(0) * e1 + d(1) * e2;
        q.a = va.norm() > 0.0 ? Vector3d((rotationByVector(va) * m.a).normalized()) : m.a;
        tangents(m.b, &e1, &e2);
        const Vector3d vb = d(2) * e1 + d(3) * e2;
        q.b = vb.norm() > 0.0 ? Vector3d((rotationByVector(vb) * m.b).normalized()) : m.b;
        q.sa = m.sa + d(4);
        q.sb = m.sb + d(5);
        return q;
    };
    JointModel m = model_;
    Eigen::VectorXd r = residuals(m);
    double cost = r.squaredNorm();
    double lambda = 1e-3;
    for (int it = 0; it < 30; ++it) {
        Eigen::MatrixXd Jm(n, 6);
        const double h = 1e-7;
        for (int j = 0; j < 6; ++j) {
            Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
            d(j) = h;
            Jm.col(j) = (residuals(moved(m, d)) - r) / h;
        }
        const Eigen::Matrix<double, 6, 6> A = Jm.transpose() * Jm;
        const Eigen::Matrix<double, 6, 1> g = Jm.transpose() * r;
        bool improved = false;
        for (int tries = 0; tries < 10 && !improved; ++tries) {
            Eigen::Matrix<double, 6, 6> H = A;
            H.diagonal() += lambda * (A.diagonal().array() + 1e-12).matrix();
            const Eigen::Matrix<double, 6, 1> d = -H.ldlt().solve(g);
            const JointModel q = moved(m, d);
            const Eigen::VectorXd rq = residuals(q);
            if (rq.allFinite() && rq.squaredNorm() < cost) {
                m = q;
                r = rq;
                const double drop = cost - rq.squaredNorm();
                cost = rq.squaredNorm();
                lambda = std::max(lambda / 10.0, 1e-12);
                improved = true;
                if (drop < 1e-12 * (1.0 + cost)) it = 30;
            } else {
                lambda *= 10.0;
            }
        }
        if (!improved) break;
    }
    if (m.sa > 0.0 && m.sb > 0.0 && std::isfinite(m.sa) && std::isfinite(m.sb)) model_ = m;
}

bool JacobianStrategy::modelStep(Joint2* dx, double* resolutionDeg) const {
    const Vector3d a = model_.a;
    const Vector3d b = (R_ * model_.b).normalized();
    const Vector3d u = u_;
    // The model's du/dx (per commanded radian): what the reading can resolve.
    Eigen::Matrix<double, 3, 2> D;
    D.col(0) = model_.sa * a.cross(u);
    D.col(1) = model_.sb * b.cross(u);
    const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(D);
    const double smin = svd.singularValues()(1);
    *resolutionDeg = smin > 0.0 ? sigmaAngleDeg_ / smin : HUGE_VAL;
    // Beta turns u about b onto the cone about a that contains the aim: a . Rot(b, phi) u = a .
    // aim.
    const Vector3d uPar = u.dot(b) * b, uPerp = u - uPar, bxu = b.cross(u);
    const double A = a.dot(uPerp), B = a.dot(bxu), C = a.dot(aim_) - a.dot(uPar);
    const double radius = std::hypot(A, B);
    if (!(radius > 1e-9)) return false;
    const double phi0 = std::atan2(B, A);
    const double c = std::clamp(C / radius, -1.0, 1.0);
    const double spread = std::acos(c);
    Joint2 best = Joint2::Zero(), other = Joint2::Zero();
    double bestLen = HUGE_VAL;
    for (double phi : {phi0 + spread, phi0 - spread}) {
        phi = wrapRad(phi);
        const Vector3d v = uPar + std::cos(phi) * uPerp + std::sin(phi) * bxu;
        // Alpha turns v about a onto the aim.
        const Vector3d vp = v - v.dot(a) * a, wp = aim_ - aim_.dot(a) * a;
        const double psi = std::atan2(a.dot(vp.cross(wp)), vp.dot(wp));
        const Joint2 d(radToDeg(psi) / model_.sa, radToDeg(phi) / model_.sb);
        if (d.norm() < bestLen) {
            other = bestLen < HUGE_VAL ? best : d;
            best = d;
            bestLen = d.norm();
        } else {
            other = d;
        }
    }
    *dx = otherSolution_ ? other : best;
    return dx->allFinite();
}

// ---- the search -----------------------------------------------------------------------------

StrategyDecision JacobianStrategy::decide() {
    if (f_ <= 1e-15) return {true, x_};
    switch (stage_) {
        case Stage::ProbeAlpha:
        case Stage::AwaitAlpha: return probe(0);
        case Stage::ProbeBeta:
        case Stage::AwaitBeta: return probe(1);
        case Stage::Servo: break;
    }
    double resolution = 0.0;
    Joint2 dx = Joint2::Zero();
    if (useModel()) {
        if (modelRefusals_ >= 2) return {true, x_};
        if (!modelStep(&dx, &resolution)) return probe(0);
    } else {
        // A degenerate Jacobian (e.g. probes swamped by noise) cannot be inverted: re-probe.
        const Eigen::Matrix2d JtJ = J_.transpose() * J_;
        if (!(std::abs(JtJ.determinant()) > 1e-18 * std::max(1e-300, JtJ.trace() * JtJ.trace())))
            return probe(0);
        dx = gaussNewtonStep(&resolution);
    }
    const double tol = std::max(tolerance_, p_.noiseFactor * resolution);
    const double len = dx.norm();
    if (useModel() && lastCorrection_.made) {
        // The last correction was placed by a reading that resolved it: what it leaves is its
        // execution error and that reading's error, below what a reading resolves. A step
        // within the noise of the two readings (and twice that execution error) is the same
        // misalignment seen again, not a new one: converged.
        const double noise = std::hypot(lastCorrection_.resolutionDeg, resolution);
        if (len < std::max(tol, p_.noiseFactor * noise +
                                    2.0 * kExecutionFraction * lastCorrection_.lengthDeg))
            return {true, x_};
    }
    if (!(len >= tol)) {
        // A short step is only convergence if the reading agrees: a model corrupted by
        // noisy or shortened probes can predict a tiny step while the needle is still far off.
        const bool inconsistent = angleDeg_ > tolerance_ + 3.0 * sigmaAngleDeg_ + 2.0 * len;
        if (!inconsistent || reprobes_ >= 3) return {true, x_};
        ++reprobes_;
        return probe(0);
    }
    // The identified model's step is only shortened once one of its steps failed (the trust
    // radius shrank); Broyden's linear model is trusted within the trust radius only.
    if (len > trust_ && (!useModel() || trust_ < p_.trustRadiusDeg)) dx *= trust_ / len;
    StrategyDecision d{false, x_ + dx};
    d.finalReadingFirst = useModel() && len < p_.finalReadingDeg && tol > tolerance_;
    // A last correction (shorter than finalReadingDeg) whose predicted residual, its execution
    // error plus this reading's error, is below what this reading resolves.
    pending_ = {
        useModel() && len < p_.finalReadingDeg && kExecutionFraction * len + resolution < tol, len,
        resolution};
    return d;
}

void JacobianStrategy::observe(const Joint2& x, const Evaluation& e) {
    const Joint2 s = x - x_;
    const Vector3d y = e.residual - r_;
    const double fOld = f_;
    const Matrix3d Rold = R_;
    const bool oriented = haveOrientation_ && e.haveOrientation;
    record(x, e);
    switch (stage_) {
        case Stage::AwaitAlpha:
            ++probes_;
            if (std::abs(s(0)) > 0.0) {
                J_.col(0) = y / s(0);
                if (oriented) {
                    const Vector3d v = logMap(e.orientation * Rold.transpose());
                    if (v.norm() > 0.0) {
                        model_.a = v.normalized() * (s(0) > 0.0 ? 1.0 : -1.0);
                        model_.sa = radToDeg(v.norm()) / std::abs(s(0));
                    }
                }
            }
            stage_ = Stage::ProbeBeta;
            break;
        case Stage::AwaitBeta:
            ++probes_;
            if (std::abs(s(1)) > 0.0) {
                J_.col(1) = y / s(1);
                if (oriented) {
                    // The beta motion seen through the alpha motion that came with it.
                    const Matrix3d Ra = rotationFromAxisAngleDeg(model_.a, model_.sa * s(0));
                    const Vector3d v = logMap(Ra.transpose() * e.orientation * Rold.transpose());
                    if (v.norm() > 0.0) {
                        model_.b = Rold.transpose() * v.normalized() * (s(1) > 0.0 ? 1.0 : -1.0);
                        model_.sb = radToDeg(v.norm()) / std::abs(s(1));
                        model_.valid = true;
                        fitModel();
                    }
                }
            }
            stage_ = Stage::Servo;
            trust_ = p_.trustRadiusDeg;
            failures_ = 0;
            break;
        case Stage::ProbeAlpha:
        case Stage::ProbeBeta: break;
        case Stage::Servo: {
            lastCorrection_ = pending_;
            pending_ = Correction{};
            const double ss = s.squaredNorm();
            const double noise = 4.0 * std::sqrt(2.0) * std::max(sigmaR_, e.residualSigma);
            if (ss > 0.0 && (J_ * s).norm() > noise) J_ += (y - J_ * s) * s.transpose() / ss;
            bool moved = true;
            if (model_.valid && oriented && ss > 0.0) {
                // A motion the readings should have seen and did not: the robot did not do
                // what the model says; probe again at full size rather than refit to it.
                const double predicted = logMap(predict(model_, Rold, s) * Rold.transpose()).norm();
                const double observed = logMap(e.orientation * Rold.transpose()).norm();
                const double sigma =
                    std::hypot(degToRad(e.orientationSigmaDeg),
                               seen_.size() > 1 ? seen_[seen_.size() - 2].sigmaRad : 0.0);
                moved = !(predicted > 4.0 * sigma && observed < 0.5 * predicted);
                if (moved) fitModel();
            }
            otherSolution_ = false;
            if (!moved) {
                seen_.back().afterMismatch = true;  // no pair spans the motion that did not happen
                stage_ = Stage::ProbeAlpha;
                failures_ = 0;
                fullProbes_ = true;
                break;
            }
            if (e.objective < fOld) {
                trust_ = std::min(p_.trustRadiusDeg, std::max(trust_, 2.0 * std::sqrt(ss)));
                failures_ = 0;
            } else {
                trust_ = std::max(0.5 * std::sqrt(ss), 1e-9);
                // The identified model fails rarely: twice in a row is enough to doubt it.
                if (++failures_ >= (model_.valid ? 2 : 3)) {
                    // Three motions that did not help: the model is wrong (or the robot did
                    // not move as commanded); probe again, at full size so that the motion
                    // is one the readings see.
                    stage_ = Stage::ProbeAlpha;
                    failures_ = 0;
                    fullProbes_ = true;
                }
            }
            break;
        }
    }
    x_ = x;
    take(e);
}

void JacobianStrategy::reevaluate(const Evaluation& e) {
    take(e);
    record(x_, e);
}

void JacobianStrategy::take(const Evaluation& e) {
    r_ = e.residual;
    f_ = e.objective;
    sigmaR_ = e.residualSigma;
    angleDeg_ = e.angleDeg;
    sigmaAngleDeg_ = e.angleSigmaDeg;
    haveOrientation_ = e.haveOrientation;
    if (e.haveOrientation) {
        R_ = e.orientation;
        aim_ = e.aim.normalized();
        u_ = e.needle.direction();
    }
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
            // A model step the limits refused: the other solution; when that is refused too,
            // the path is out of the joints' reach from here (decide() ends the phase).
            if (useModel()) {
                ++modelRefusals_;
                otherSolution_ = !otherSolution_;
            } else {
                trust_ *= 0.5;
                ++failures_;
            }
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
                  "... or shorter than this many standard errors of the reading")
            .real(&JacobianParameters::finalReadingDeg, "finalReadingDeg", "Final-reading step",
                  "deg", 0, 90,
                  "a last correction shorter than this waits for the final reading when the "
                  "reading cannot place it within the tolerance");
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
