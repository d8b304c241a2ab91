#pragma once
// Stage-axis calibration (../shared/method.md, "What must be known", 2): the stage is moved to
// a set of stations q_j (commanded mm, relative to where it started) while the rotation stage
// is still, so every point of the tool translates by M q_j. With p_j the averaged tracked
// sensor position at station j, the least-squares fit of
//     p_j = c + M q_j     (c: position at q = 0)
// gives M (tracker mm per commanded mm; column i = axis i's direction times its scale). A
// pattern whose stations do not span three dimensions is refused, as is a fit whose measured
// motion is degenerate (condition number of M above the threshold).
#include <array>
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

// One stage move of the per-move fit: what was commanded and what the tracked point did.
struct StageMove {
    Vector3d commandedMm = Vector3d::Zero();  // commanded increment dq (commanded mm)
    Vector3d displacementMm =
        Vector3d::Zero();  // measured displacement p_after - p_before, tracker frame
};

struct StageStation {
    Vector3d commandedMm = Vector3d::Zero();  // commanded position relative to the start
    Vector3d positionMm = Vector3d::Zero();   // mean tracked position, tracker frame
    int samples = 1;                          // readings averaged
};

struct StageAxisCalibrationOptions {
    double maxConditionNumber = 1000.0;
    double rankTolerance = 1e-6;  // relative singular value of the centred pattern
};

struct StageAxisCalibrationResult {
    Status status =
        Status::refused("stage calibration not run");  // Refused, or what stopped the pattern
    bool ok() const { return status.ok(); }
    Matrix3d matrix = Matrix3d::Identity();      // M, dp_tracker = M dq
    std::array<Vector3d, 3> axesInTracker{Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ()};
    Vector3d scale = Vector3d::Ones();           // |column i| of M
    Vector3d interAxisAnglesDeg = Vector3d::Zero();  // angles (1,2), (1,3), (2,3)
    double residualRmsMm = 0.0;                  // 3-D RMS of p_j - c - M q_j
    double conditionNumber = 0.0;                // of M (sigma_max / sigma_min)
    int stations = 0;
    Vector3d originMm = Vector3d::Zero();        // c
    // Per-move fit only (calibrateStageAxesFromMoves; zero from the station fit):
    int moves = 0;
    // The residual's part that an execution error cannot explain: per move, its component
    // orthogonal to M_i dq_i for every axis i the move commanded (for a single-axis move: across
    // the move). RMS over the moves, mm (3-D).
    double acrossResidualRmsMm = 0.0;
    // What white station noise of per-axis variance v leaves there: E across^2 = v *
    // acrossNoiseGain (exact for independent stations measured before and after each move in
    // sequence, see calibrateStageAxesFromMoves); and how many independent components it has (for
    // the check).
    double acrossNoiseGain = 0.0;
    int acrossComponents = 0;
    // RMS over the single-axis moves of the residual along the move relative to its length:
    // the execution error and the jitter's share, biased low by the fit's own degrees of freedom.
    double alongRelativeRms = 0.0;
    // The per-move execution error e (robot.stage.execution_error's estimate) from those along
    // residuals: net of the station noise's share (its variance per axis from the across
    // residuals, acrossResidualRmsMm against acrossNoiseGain) and of the fit's degrees of
    // freedom; negative where the pattern leaves no along residual (one move per axis).
    double executionError = -1.0;
    // Its upper confidence bound: the largest e whose expected sum of squared along residuals
    // lies within kUpperSigmas standard deviations above the one seen (a sum below the noise's
    // own expectation counts as that noise); negative where executionError is.
    double executionErrorUpper = -1.0;
    // A later translation's 1-sigma 3-D error relative to its length, in the worst direction:
    // its own execution error and the fitted matrix's error, from the moves' execution errors
    // and from the station noise (its variance per axis from the across residuals).
    // moveErrorFraction from the estimates (executionError, that variance), negative where
    // executionError is; moveErrorBound from their upper bounds (executionErrorUpper, the
    // variance bounded the same way over the across residuals' components), negative where
    // either cannot be bounded.
    double moveErrorFraction = -1.0;
    double moveErrorBound = -1.0;
    // One-sided: a bound that covers about 95 % of fits.
    static constexpr double kUpperSigmas = 1.645;
};

StageAxisCalibrationResult calibrateStageAxes(const std::vector<StageStation>& stations,
                                              const StageAxisCalibrationOptions& options = {});

// The per-move fit (issue 10): each move's measured displacement against its own command,
//     d_k = M dq_k (+ M diag(dq_k) e_k + noise),       M = D Q^T (Q Q^T)^-1,
// with Q = [dq_1 .. dq_K], D = [d_1 .. d_K]. An open-loop execution error e_k (per move and axis,
// zero mean) enters only its own move, so it neither accumulates along the pattern (as it does in
// the station fit, where every station carries the errors of all moves before it) nor leaks into
// the other axes' columns: a single-axis move's error lies along its own column. The moves must
// be consecutive (move k from the measurement k to k + 1), as runStageAxisCalibration makes them,
// for acrossNoiseGain: with station noise of per-axis variance v, the residuals are
// r = (I - H) B eps (H the hat matrix of Q^T, B the K x (K+1) difference matrix), so
// E |across_k|^2 = v [(I - H) B B^T (I - H)]_kk (3 - a_k), a_k the axes move k commands.
// Refused as calibrateStageAxes refuses: fewer than 3 moves, a pattern that does not span three
// dimensions, a degenerate measured motion.
StageAxisCalibrationResult calibrateStageAxesFromMoves(
    const std::vector<StageMove>& moves, const StageAxisCalibrationOptions& options = {});

}  // namespace vrcm
