#pragma once
// Uncalibrated visual servoing (Jagersand; Broyden) with the tracker as the sensor. The
// feature is the heuristic's residual vector r (cross: u - w, the needle direction minus the
// path direction; distance: the perpendicular from the target to the needle line), a
// function of the commanded joints x = (alpha, beta) whose model nobody knows.
//
// - Two probing motions (alpha, then beta, of size p) give the first Jacobian columns
//   J = [dr/dalpha, dr/dbeta] (3 x 2) by finite differences. p = clamp(estimated angle error,
//   10 noise standard errors, probeDeg).
// - Every later motion s with observed change y = r' - r updates J by Broyden's rank-one rule
//   J <- J + (y - J s) s^T / (s^T s), unless |J s| is below four noise standard errors (the
//   difference would be mostly noise).
// - The step is damped Gauss-Newton (Levenberg): dx = -(J^T J + mu I)^-1 J^T r,
//   mu = damping * trace(J^T J) / 2, shortened to the trust radius. The trust radius doubles
//   (up to trustRadiusDeg) after a move that lowered the objective and halves after one that
//   did not; three failures in a row re-probe the Jacobian.
// - Converged when |dx| < max(tolerance, noiseFactor * sigma_x), sigma_x = the residual's
//   standard error over the smallest singular value of J (what the reading can resolve) —
//   unless the reading still shows a misalignment well above its noise and that step, which
//   means the Jacobian is wrong (noisy or shortened probes): then it is probed again (three
//   times per phase at most).
#include <Eigen/Core>

#include "control/search/SearchStrategy.h"

namespace vrcm {

struct JacobianParameters {
    double probeDeg = 4.0;        // [0.01, 30] size of each probing motion (coarse / free space)
    double trustRadiusDeg = 40.0; // [0.01, 90] initial and maximal trust radius of one step
    double damping = 1e-3;        // [0, 1] Levenberg damping, relative to trace(J^T J) / 2
    double toleranceDeg = 0.01;   // [1e-9, 10] converged when the next step is below this
    double noiseFactor = 4.0;     // [0, 10] ... or below this many standard errors of the reading
};

// The registration of the strategy "jacobian" (control/search/StrategyRegistry.h).
struct StrategyInfo;
StrategyInfo jacobianStrategyInfo();

class JacobianStrategy : public SearchStrategy {
public:
    JacobianStrategy(const JacobianParameters& p, double toleranceDeg);
    void start(const Joint2& x, const Evaluation& e) override;
    StrategyDecision decide() override;
    void observe(const Joint2& x, const Evaluation& e) override;
    void reevaluate(const Evaluation& e) override;
    void refused() override;
    void beginPhase(const Joint2& x, const Evaluation& e, double toleranceDeg,
                    bool sameHeuristic) override;

    bool haveJacobian() const { return stage_ == Stage::Servo; }
    const Eigen::Matrix<double, 3, 2>& jacobian() const { return J_; }  // per degree

private:
    enum class Stage { ProbeAlpha, AwaitAlpha, ProbeBeta, AwaitBeta, Servo };
    double probeSize() const;
    // Probes joint j (0 alpha, 1 beta) from x_ and awaits its reading.
    StrategyDecision probe(int j);
    // The reading at x_: residual, objective and their noise.
    void take(const Evaluation& e);
    Joint2 gaussNewtonStep(double* resolutionDeg) const;
    JacobianParameters p_;
    double tolerance_ = 0.0;
    Stage stage_ = Stage::ProbeAlpha;
    Eigen::Matrix<double, 3, 2> J_ = Eigen::Matrix<double, 3, 2>::Zero();
    Joint2 x_ = Joint2::Zero();
    Vector3d r_ = Vector3d::Zero();
    double f_ = 0.0;
    double sigmaR_ = 0.0;
    double angleDeg_ = 0.0;       // the evaluation's angle error estimate
    double sigmaAngleDeg_ = 0.0;
    double trust_ = 0.0;
    int failures_ = 0;
    int reprobes_ = 0;
    int probeSign_[2] = {1, 1};
    double lastProbe_ = 0.0;
    bool awaitingServo_ = false;
};

}  // namespace vrcm
