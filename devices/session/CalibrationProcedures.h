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
};
PivotProcedureResult runPivotCalibration(Tracker& tracker, int poses,
                                         const PivotCalibrationOptions& fitOptions = {},
                                         const PoseCollectionOptions& collect = {});

// Spin: collect `poses` readings while the tool spins about its shaft, then calibrateSpin,
// oriented with the pivot tip.
struct SpinProcedureResult {
    SpinCalibrationResult fit;
    int samplesSkipped = 0;
};
SpinProcedureResult runSpinCalibration(Tracker& tracker, const Vector3d& tipInSensorMm, int poses,
                                       const SpinCalibrationOptions& fitOptions = {},
                                       const PoseCollectionOptions& collect = {});

// Stage: the robot (Enabled, tool on the holder, away from the patient) moves the stage to
// stations +-stepMm along each axis from where it is, and back; at each station the mean of
// samplesPerStation OK readings acquired after the motion completed (plus settleS) is taken.
// A station the robot refuses at a limit is retried at half the amplitude, down to
// minStepMm, then dropped; the pattern keeps both directions of an axis when it can. The stage
// is commanded back to where it started in every case (commanded increments sum to zero; with
// open-loop execution errors the true position may differ by those errors). Motions are
// counted in `motions`.
struct StageProcedureOptions {
    double stepMm = 40.0;
    double minStepMm = 2.0;
    int samplesPerStation = 40;
    double settleS = 0.0;
    PoseCollectionOptions collect;
    StageAxisCalibrationOptions fit;
};
struct StageProcedureResult {
    StageAxisCalibrationResult fit;
    std::vector<StageStation> stations;
    int motions = 0;              // stage motions commanded (accepted or refused)
    bool returnedToStart = false;  // the commanded offset is back to zero
    int samplesSkipped = 0;
};
StageProcedureResult runStageAxisCalibration(Tracker& tracker, Robot& robot,
                                             const StageProcedureOptions& options = {});

StageCalibration makeStageCalibration(const StageAxisCalibrationResult& fit);

// ---- the station's calibrations ----------------------------------------------------------

struct CalibrationOptions {
    int pivotPoses = 200;
    int spinPoses = 100;
    HandHeldPivotMotion pivotMotion;  // what a simulated person does (ignored without one)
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

// The calibration results the controller uses.
struct CalibrationSet {
    ToolCalibration tool;
    StageCalibration stage;
};

// Each calibration alone. `hand` (may be null: a person does it) plays the pivot and spin
// motions and puts the tool back after them; `model` (may be null) is the tracker's nominal
// accuracy for the pivot threshold. The tracker must be Connected or Enabled; the stage step
// needs the robot Enabled.
PivotProcedureResult pivotCalibration(Tracker& tracker, HandHeldMotion* hand, const CalibrationOptions& o = {},
                                      const TrackerSpec* model = nullptr);
SpinProcedureResult spinCalibration(Tracker& tracker, HandHeldMotion* hand, const Vector3d& tipInSensorMm,
                                    const CalibrationOptions& o = {});
StageProcedureResult stageCalibration(Tracker& tracker, Robot& robot, const CalibrationOptions& o = {});

// Pivot, spin and stage in that order, stopping at the first refusal.
struct CalibrationRun {
    Status status;                 // Refused with the first refusal ("pivot calibration refused: ...")
    PivotProcedureResult pivot;
    SpinProcedureResult spin;
    StageProcedureResult stage;
    CalibrationSet calibration;    // meaningful when ok()
    double simTimeS = 0.0;         // clock time the calibrations took (0 without a clock)
    bool ok() const { return status.ok(); }
};
CalibrationRun runCalibrations(Tracker& tracker, Robot& robot, HandHeldMotion* hand,
                               const CalibrationOptions& o = {}, const TrackerSpec* model = nullptr,
                               const Clock* clock = nullptr);

// The true tool transform and stage matrix (`--calibration ideal`).
CalibrationSet idealCalibrations(const GroundTruth& truth);

}  // namespace vrcm
