#pragma once
// Calibration procedures run against any Tracker (and Robot, for the stage): they collect the
// readings the maths in control/ needs. With real devices the person holding the tool makes
// the pivot and spin motions while these record; a simulator's simulated person
// (devices/HandHeldMotion.h, offered by DeviceSet::handHeld()) plays that part when one is
// given. Samples whose status is not OK are skipped and counted, never used.
//
// Two levels: the raw procedures (runPivotCalibration, runSpinCalibration,
// runStageAxisCalibration: pose counts and fit options) and the station's calibrations
// (pivotCalibration, spinCalibration, stageCalibration, runCalibrations: one CalibrationOptions,
// the simulated person when there is one, the pivot threshold from the tracker's model when it
// is known), which the planner's Calibration panel, `vrcm calibrate`, `vrcm run --calibration
// simulate` and vrcm-sim-server all use.
#include <string>
#include <vector>

#include "control/calibration/Calibration.h"
#include "control/calibration/PivotCalibration.h"
#include "control/calibration/SpinCalibration.h"
#include "control/calibration/StageAxisCalibration.h"
#include "control/core/Error.h"
#include "devices/Clock.h"
#include "devices/GroundTruth.h"
#include "devices/HandHeldMotion.h"
#include "devices/Robot.h"
#include "devices/files/Scenario.h"
#include "devices/Tracker.h"

namespace vrcm {

// What a calibration's residuals say about the tracker: the fit's RMS residual beside what the
// tracker's jitter alone would leave, from its model (docs/scenario-format.md, "Calibrations
// under distortion"). Residuals well above the jitter (ratio > kDistortionWarningRatio) mean an
// error that is the same at the same place and that averaging cannot remove: a static field
// distortion; the pivot's and spin's warnings say so (the stage's ratio is only reported: its
// open-loop execution errors look the same). Without a tracker model the jitter is unknown and
// nothing is judged.
struct ResidualCheck {
    double residual = 0.0;        // the fit's RMS residual: mm (pivot, stage) or deg (spin)
    double jitterResidual = 0.0;  // what the model's jitter alone leaves; 0: unknown
    double warningRatio = 0.0;    // the ratio above which it warns (0: it never warns)
    std::string warning;          // empty: nothing seen
    double ratio() const { return jitterResidual > 0.0 ? residual / jitterResidual : 0.0; }
    bool warned() const { return !warning.empty(); }
};
// With jitter alone the ratio is 1 to within the RMS's statistical spread, about
// 1 / sqrt(2 k) for k independent residual components (a pivot's 200 white poses: 3n - 6 = 594,
// 3 %; AR(1) jitter of rho 0.82 makes them worth about 10 times fewer). It warns above
// residualWarningRatio(k) = max(kDistortionWarningRatio, 1 + 4 / sqrt(2 k)): four standard
// deviations, and never below 1.3. A field raises the ratio only by what the fit cannot absorb
// (its constant and linear parts over the ~30 deg the tool is pivoted become a shifted pivot
// point and tip; fob-2004-field: 1.4-1.7).
constexpr double kDistortionWarningRatio = 1.3;
double residualWarningRatio(int independentComponents);

struct PoseCollection {
    Status status;                 // Refused: why fewer poses than asked were collected
    std::vector<Pose> poses;       // sensorToTracker of OK samples, in arrival order
    int skipped = 0;               // samples not OK
    double firstAcquiredAtS = 0.0;
    double lastAcquiredAtS = 0.0;
    bool ok() const { return status.ok(); }
};

struct PoseCollectionOptions {
    double sampleTimeoutS = 1.0;   // per sample; none in time ends the collection
    int maxSkipped = 1000;         // more non-OK samples than this ends the collection
    double notBeforeS = -1e300;    // discard samples acquired before this device time
};

// Reads `count` OK poses from the tracker.
PoseCollection collectPoses(Tracker& tracker, int count, const PoseCollectionOptions& options = {});

// Pivot: collect `poses` readings while the tip rests in a divot, then calibratePivot.
struct PivotProcedureResult {
    PivotCalibrationResult fit;
    int samplesSkipped = 0;
    ResidualCheck residuals;  // filled by pivotCalibration() when the tracker's model is known
};
PivotProcedureResult runPivotCalibration(Tracker& tracker, int poses,
                                         const PivotCalibrationOptions& fitOptions = {},
                                         const PoseCollectionOptions& collect = {});

// Spin: collect `poses` readings while the tool spins about its shaft, then calibrateSpin,
// oriented with the pivot tip.
struct SpinProcedureResult {
    SpinCalibrationResult fit;
    int samplesSkipped = 0;
    ResidualCheck residuals;  // filled by spinCalibration() when the tracker's model is known
};
SpinProcedureResult runSpinCalibration(Tracker& tracker, const Vector3d& tipInSensorMm, int poses,
                                       const SpinCalibrationOptions& fitOptions = {},
                                       const PoseCollectionOptions& collect = {});

// Stage: the robot (Enabled, tool on the holder, away from the patient) moves the stage out
// along each axis by +stepMm and straight back, then by -stepMm and back (`rounds` times), and
// the mean of samplesPerStation OK readings acquired after each motion completed (plus settleS)
// is taken before and after every move. Each move's measured displacement is fitted against its
// own command (calibrateStageAxesFromMoves: open-loop execution errors do not accumulate, and a
// single-axis move's error stays in its own column). A move the robot refuses at a limit is
// retried at half the amplitude, down to minStepMm, then dropped. The stage is commanded back to
// where it started in every case (commanded increments sum to zero; with open-loop execution
// errors the true position may differ by those errors). Motions are counted in `motions`.
// Before issue 10 the pattern visited stations +-stepMm along each axis one after the other and
// fitted the stations' positions (calibrateStageAxes), 40 samples a station.
struct StageProcedureOptions {
    double stepMm = 40.0;
    double minStepMm = 2.0;
    int samplesPerStation = 25;
    int rounds = 1;
    double settleS = 0.0;
    PoseCollectionOptions collect;
    StageAxisCalibrationOptions fit;
};
struct StageProcedureResult {
    StageAxisCalibrationResult fit;
    std::vector<StageStation> stations;  // every measurement, at its commanded offset
    std::vector<StageMove> moves;        // every measured move, in order (what the fit uses)
    int motions = 0;              // stage motions commanded (accepted or refused)
    bool returnedToStart = false;  // the commanded offset is back to zero
    int samplesSkipped = 0;
    ResidualCheck residuals;  // filled by stageCalibration() when the tracker's model is known
};
StageProcedureResult runStageAxisCalibration(Tracker& tracker, Robot& robot,
                                             const StageProcedureOptions& options = {});

StageCalibration makeStageCalibration(const StageAxisCalibrationResult& fit);

// ---- the station's calibrations ----------------------------------------------------------

struct CalibrationOptions {
    // The pivot: 400 poses of a sweep (the shaft tilted 20-45 deg from where it was, towards every
    // side, and the tool rolled up to half a turn either way about its shaft, tip in the divot).
    // Before issue 10 it was 200 poses of the "ball" motion up to 30 deg (HandHeldPivotMotion{}):
    // the tip's standard error is sigma / sqrt(sum (R_k - mean R)^T (R_k - mean R)), and poses
    // spread over the cone's rim and rolled about the shaft make that sum about 5 times larger
    // per pose (docs/controller.md, "Calibration floor").
    int pivotPoses = 400;
    // The spin: the axis's error falls as 1/sqrt(poses) and is the final angle error's floor; 400
    // poses (100 before) halve it (docs/controller.md, "Why the default is 1.75").
    int spinPoses = 400;
    HandHeldPivotMotion pivotMotion{45.0, 20.0,
                                    180.0};  // what a simulated person does (ignored without one)
    HandHeldSpinMotion spinMotion;
    PivotCalibrationOptions pivot;    // maxRmsErrorMm is replaced when autoThresholds applies
    SpinCalibrationOptions spin;
    StageProcedureOptions stage;
    // With a known tracker model, derive the pivot acceptance threshold from its nominal
    // accuracy (what a user reads on the data sheet): pivotRmsThresholdMm() of
    // control/calibration/PivotCalibration.h.
    bool autoThresholds = true;
    double nominalNeedleLengthMm = kNominalNeedleLengthMm;
};

// A tracker model's total accuracy, what a data sheet states: sqrt(jitter^2 + field^2) of
// position and orientation (the jitter alone without a static field). The pivot acceptance
// threshold (pivotRmsThresholdMm of control/calibration/PivotCalibration.h) is taken from these.
double totalPositionRmsMm(const TrackerSpec& tracker);
double totalOrientationRmsDeg(const TrackerSpec& tracker);

// The residual checks from a tracker model's jitter (position_rms_mm, orientation_rms_deg,
// jitter_correlation_s at rate_hz):
//   pivot: E residual^2 = (sigma_p^2 + (2/3) sigma_r^2 |tip|^2) (3n - 6) / (3n)
//   spin:  E residual^2 = (4/3) sigma_r^2 (2m - 2) / (2m)      (m pairs, angles)
//   stage: E residual^2 = sigma_p^2 / n_eff(samples, rho) (3J - 12) / (3J)   (J stations,
//          n_eff as in control/sensing/PoseAverage.h: correlated samples average less)
// Pivot and spin warn above kDistortionWarningRatio times that; the stage only reports its
// ratio: its open-loop execution errors raise the residual as a field does.
ResidualCheck pivotResidualCheck(const PivotCalibrationResult& fit, const TrackerSpec& model);
ResidualCheck spinResidualCheck(const SpinCalibrationResult& fit, const TrackerSpec& model);
ResidualCheck stageResidualCheck(const StageAxisCalibrationResult& fit, int samplesPerStation,
                                 const TrackerSpec& model);

// The calibration results the controller uses.
struct CalibrationSet {
    ToolCalibration tool;
    StageCalibration stage;
};

// Each calibration alone. `hand` (may be null: a person does it) plays the pivot and spin
// motions and puts the tool back after them; `model` (may be null) is the tracker's nominal
// accuracy, for the pivot threshold and the residual checks. The tracker must be Connected or
// Enabled; the stage step needs the robot Enabled.
PivotProcedureResult pivotCalibration(Tracker& tracker, HandHeldMotion* hand, const CalibrationOptions& o = {},
                                      const TrackerSpec* model = nullptr);
SpinProcedureResult spinCalibration(Tracker& tracker, HandHeldMotion* hand, const Vector3d& tipInSensorMm,
                                    const CalibrationOptions& o = {}, const TrackerSpec* model = nullptr);
StageProcedureResult stageCalibration(Tracker& tracker, Robot& robot, const CalibrationOptions& o = {},
                                      const TrackerSpec* model = nullptr);

// Pivot, spin and stage in that order, stopping at the first refusal.
struct CalibrationRun {
    Status status;  // the first failure ("pivot calibration refused: ..."), its kind kept
    PivotProcedureResult pivot;
    SpinProcedureResult spin;
    StageProcedureResult stage;
    CalibrationSet calibration;    // meaningful when ok()
    double simTimeS = 0.0;         // clock time the calibrations took (0 without a clock)
    bool ok() const { return status.ok(); }
    // The residual checks' warnings, pivot, spin, stage (empty: none, or no model).
    std::vector<std::string> warnings() const;
};
CalibrationRun runCalibrations(Tracker& tracker, Robot& robot, HandHeldMotion* hand,
                               const CalibrationOptions& o = {}, const TrackerSpec* model = nullptr,
                               const Clock* clock = nullptr);

// The true tool transform and stage matrix (`--calibration ideal`).
CalibrationSet idealCalibrations(const GroundTruth& truth);

}  // namespace vrcm
