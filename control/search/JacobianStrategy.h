#pragma once
// Uncalibrated visual servoing with the tracker as the sensor. The feature is the needle
// direction u (what the heuristic's zero asks of it, the aim a*: cross: the path direction w;
// distance: tip -> target) and the heuristic's residual vector r (cross: u - w; distance: the
// perpendicular from the target to the needle line), functions of the commanded joints
// x = (alpha, beta) whose model nobody gives the strategy.
//
// Rotation-joint model (when the evaluations carry the reading's orientation, as every
// workflow's do): the tracker shows the whole sensor orientation R, and two revolute joints
// in series act on it as R(x_k + d) = Rot(a, s_a d_alpha) Rot(R_k b, s_b d_beta) R_k, with a
// the alpha axis (fixed in the tracker frame), b the beta axis (fixed in the sensor frame)
// and s_a, s_b the stages' unknown scales. The six numbers are identified from what the
// robot did, never from the kinematics:
// - Two probing motions (alpha, then beta, of size p = clamp(angle error, 10 noise standard
//   errors, probeDeg)) give them in closed form: the axis-angle of R' R^T.
// - After every later motion they are refitted (Levenberg-Marquardt) to every motion seen
//   since the start, in every phase: translations do not turn the sensor, so the model stays
//   valid across Hybrid's phases and for either heuristic, and the fine phase never re-probes.
// - The step solves the model for u = a* in closed form (beta turns u onto the cone about a
//   that contains a*, alpha turns it onto a*; of the two solutions the shorter), shortened to
//   the trust radius (halved after a move that did not lower the objective; three such in a
//   row re-probe). One solve lands within the execution error of the motion; the next
//   corrects that.
// - Converged when the step is below max(tolerance, noiseFactor * sigma_x), sigma_x = the
//   angle's standard error over the smallest singular value of du/dx (what the reading can
//   resolve): no further rotation when what is left is below what the reading can see. A
//   step shorter than finalReadingDeg that this reading cannot place within the tolerance
//   (noiseFactor * sigma_x > tolerance) asks for the phase's final reading first
//   (StrategyDecision::finalReadingFirst): the last correction is made once, from it. After
//   a last correction of length L whose predicted residual (0.01 L + sigma_x) is below what
//   its reading resolves, a step within noiseFactor times the two readings' noise (plus
//   0.02 L) is the same misalignment seen again: converged.
// Without orientations (an evaluation not made from a reading) it is Broyden's method on r:
// the probes give J = [dr/dalpha, dr/dbeta] by finite differences, every later motion s with
// observed change y updates it, J <- J + (y - J s) s^T / (s^T s), unless |J s| is below four
// noise standard errors; the step is damped Gauss-Newton dx = -(J^T J + mu I)^-1 J^T r,
// mu = damping * trace(J^T J) / 2, with the same trust radius and convergence rule (sigma_r
// over the smallest singular value of J). In both, a short step while the reading still shows
// a misalignment well above its noise means a wrong model: it is probed again (three times
// per phase at most).
#include <vector>

#include <Eigen/Core>

#include "control/search/SearchStrategy.h"

namespace vrcm {

struct JacobianParameters {
    double probeDeg = 10.0;       // [0.01, 30] size of each probing motion (coarse / free space)
    double trustRadiusDeg = 40.0; // [0.01, 90] initial and maximal trust radius of one step
    double damping = 1e-3;        // [0, 1] Levenberg damping, relative to trace(J^T J) / 2
    double toleranceDeg = 0.01;   // [1e-9, 10] converged when the next step is below this
    double noiseFactor = 4.0;     // [0, 10] ... or below this many standard errors of the reading
    double finalReadingDeg = 2.0;  // [0, 90] a model step below this that the reading cannot
                                   // place within the tolerance waits for the final reading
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
    // The identified rotation-joint model (valid once both probes were seen with orientations).
    bool haveJointModel() const { return model_.valid; }
    int probesTaken() const { return probes_; }

  private:
    enum class Stage { ProbeAlpha, AwaitAlpha, ProbeBeta, AwaitBeta, Servo };
    double probeSize() const;
    // Probes joint j (0 alpha, 1 beta) from x_ and awaits its reading.
    StrategyDecision probe(int j);
    // The reading at x_: residual, objective and their noise.
    void take(const Evaluation& e);
    Joint2 gaussNewtonStep(double* resolutionDeg) const;

    // The rotation-joint model and the motions it is fitted to.
    struct JointModel {
        bool valid = false;
        Vector3d a = Vector3d::UnitX();  // alpha axis, tracker frame
        Vector3d b = Vector3d::UnitY();  // beta axis, sensor frame
        double sa = 1.0, sb = 1.0;       // true deg per commanded deg
    };
    struct Seen {
        Joint2 x;
        Matrix3d R;
        double sigmaRad;
        bool afterMismatch;  // reached by a motion the readings did not see
    };
    // R after the commanded increment d from orientation R.
    static Matrix3d predict(const JointModel& m, const Matrix3d& R, const Joint2& d);
    void record(const Joint2& x, const Evaluation& e);
    void fitModel();
    // The model's step onto the aim from the latest reading; resolution as gaussNewtonStep's.
    bool modelStep(Joint2* dx, double* resolutionDeg) const;
    bool useModel() const { return model_.valid && haveOrientation_; }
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
    int probes_ = 0;
    JointModel model_;
    std::vector<Seen> seen_;
    bool haveOrientation_ = false;
    Matrix3d R_ = Matrix3d::Identity();
    Vector3d aim_ = Vector3d::Zero();
    Vector3d u_ = Vector3d::Zero();
    bool otherSolution_ = false;  // after a refused model step: the other of the two solutions
    int modelRefusals_ = 0;       // refused model steps in this phase
    bool fullProbes_ = false;     // probes of probeDeg after repeated failures
    // A model correction that the reading it came from resolved (decide(), docs/controller.md).
    struct Correction {
        bool made = false;
        double lengthDeg = 0.0;
        double resolutionDeg = 0.0;  // that reading's sigma_x
    };
    Correction pending_;         // the step decide() returned
    Correction lastCorrection_;  // the step observe() saw made
};

}  // namespace vrcm
