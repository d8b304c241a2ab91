#pragma once
// First-order error propagation of the heuristics (../shared/method.md, "noise"):
// sigma_f^2 = sum_i (df/dx_i)^2 sigma_i^2 over independent readings x_i, with the analytic
// Jacobian of each heuristic, and a Monte Carlo check of it.
//
// Two noise models for the readings:
// - pose (what a 6-DOF tracker does): the sensor pose carries independent per-axis
//   translation noise sigma_t = position_rms / sqrt(3) and a small rotation with per-axis
//   sigma_phi = orientation_rms / sqrt(3) (rad). Tip and base are then CORRELATED: both move
//   by dt, and by dphi x (lever arm). x = (dt_x, dt_y, dt_z, dphi_x, dphi_y, dphi_z).
// - independent coordinates (as the article writes it): each of the 6 coordinates of tip and
//   base carries its own independent sigma. x = (tip_x, tip_y, tip_z, base_x, base_y, base_z).
// The cross product is blind to translation noise (tip and base shift together), the
// distance metric is not; that is the article's argument for the cross product.
// At an exact minimum (f = 0) f is not differentiable; the first-order sigma is then reported
// as 0 and only the Monte Carlo figure is meaningful.
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "control/heuristic/Heuristic.h"

namespace vrcm {

enum class HeuristicFunction { CrossRaw, CrossNormalised, TipToEntry, LineToTarget };
const char* toString(HeuristicFunction f);

double heuristicFunction(HeuristicFunction f, const NeedleMeasurement& n, const Plan& plan);

using Gradient6 = Eigen::Matrix<double, 1, 6>;
// Analytic gradient with respect to (tip, base) coordinates.
Gradient6 gradientTipBase(HeuristicFunction f, const NeedleMeasurement& n, const Plan& plan);
// Analytic gradient with respect to the pose perturbation (dt, dphi) applied as
// p -> R(dphi) (p - t) + t + dt to every point p = sensorToTracker * p_sensor.
Gradient6 gradientPose(HeuristicFunction f, const Pose& sensorToTracker,
                       const ControllerKnowledge& k, const Plan& plan);

// First-order standard deviations under the two noise models.
double sigmaPoseModel(HeuristicFunction f, const Pose& sensorToTracker,
                      const ControllerKnowledge& k, const Plan& plan, double positionRmsMm,
                      double orientationRmsDeg);
double sigmaIndependentCoordinates(HeuristicFunction f, const NeedleMeasurement& n,
                                   const Plan& plan, double sigmaPerCoordinateMm);

struct PropagationReport {
    HeuristicFunction function = HeuristicFunction::CrossNormalised;
    double value = 0.0;              // noise-free value
    double sigmaFirstOrder = 0.0;    // pose model, first order
    double sigmaMonteCarlo = 0.0;    // pose model, sample standard deviation
    double meanMonteCarlo = 0.0;     // mean of the noisy values (bias near a minimum)
    Gradient6 gradient = Gradient6::Zero();  // d f / d(dt, dphi)
    int trials = 0;
};
// Both figures at a pose, with `trials` seeded Monte Carlo samples of the pose model.
PropagationReport propagate(HeuristicFunction f, const Pose& sensorToTracker,
                            const ControllerKnowledge& k, const Plan& plan,
                            double positionRmsMm, double orientationRmsDeg, int trials,
                            std::uint64_t seed);

}  // namespace vrcm
