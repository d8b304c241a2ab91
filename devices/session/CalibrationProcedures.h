#pragma once
// Calibration procedures run against any Tracker (and Robot, for the stage): they collect the
// readings the maths in control/ needs. With real devices the person holding the tool makes
// the pivot and spin motions while these record; in the simulator SimulatedWorld's hand-held
// motions play that part (devices/CalibrationSimulated.h). Samples whose status is not OK are
// skipped and counted, never used.
#include <string>
#include <vector>

#include "control/calibration/Calibration.h"
#include "control/calibration/PivotCalibration.h"
#include "control/calibration/SpinCalibration.h"
#include "control/calibration/StageAxisCalibration.h"
#include "devices/Robot.h"
#include "devices/Tracker.h"

namespace vrcm {

struct PoseCollection {
    bool ok = false;
    std::string reason;            // why fewer poses than asked were collected
    std::vector<Pose> poses;       // sensorToTracker of OK samples, in arrival order
    int skipped = 0;               // samples not OK
    double firstAcquiredAtS = 0.0;
    double lastAcquiredAtS = 0.0;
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

}  // namespace vrcm
