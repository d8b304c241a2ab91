#pragma once
// Digitising one point with the tracked tool, e.g. a fiducial for the image-to-tracker
// registration (docs/images.md): the person holds the needle tip on it, the procedure reads the
// tracker, maps each sample's sensor pose through the tool's tip calibration to a tip position
// (tracker frame, mm) and averages them with control/registration/PointSampling.h
// (averageStillPoint), which refuses while the tool moves. A simulator's simulated person
// (devices/HandHeldMotion.h, DeviceSet::handHeld()) plays the touch when one is given, as it
// plays the pivot and spin of the tool calibrations (devices/session/CalibrationProcedures.h):
// digitisePoint begins the touch, reads, and puts the tool back (endHandHeld) in every outcome.
//
// Samples: exactly `samples` tracker samples are read (OK or not; at 60 Hz the default 60 take
// a second); one that is not OK, or whose pose is not finite, is kept in the result flagged
// invalid and not averaged. No sample within sampleTimeoutS, or a cancel request, ends the
// procedure refused. With a clock, samples acquired before the touch began (a tracker's latency
// delivers them after it) are skipped, not counted.
//
// Thresholds: with a tracker model and autoThresholds the spread limit is set from the model:
// maxRmsSpreadMm = max(2 s, 0.5 mm), s = sqrt(sigma_p^2 + (2/3) sigma_r^2 |tip|^2 + tremor^2)
// the expected 3-D RMS spread of the tip (sigma_p the position RMS, sigma_r the orientation RMS
// in rad, |tip| the tip's distance from the sensor, tremor the simulated person's); with AR(1)
// jitter (jitter_correlation_s) the drift test's sigmas are raised by sqrt(n / n_eff) of a third
// of the samples, since correlated samples average less (control/sensing/PoseAverage.h).
//
// Threads: run on the controlling thread (the CLI's, the planner's worker), as the
// calibrations are; `cancel` may be set from any thread.
#include <atomic>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"
#include "control/registration/PointSampling.h"
#include "devices/Clock.h"
#include "devices/HandHeldMotion.h"
#include "devices/Tracker.h"
#include "devices/files/Scenario.h"

namespace vrcm {

struct DigitiseOptions {
    int samples = 60;             // tracker samples read (OK or not); at least averaging.minSamples
    double sampleTimeoutS = 1.0;  // per sample, device clock
    PointAveragingOptions averaging;  // stillness (maxRmsSpreadMm replaced by autoThresholds)
    bool autoThresholds = true;       // spread limit and drift sigmas from the tracker model
    HandHeldTouchMotion touch;        // what a simulated person does (ignored without one)
    const std::atomic<bool>* cancel = nullptr;  // set: refused "cancelled" before the next sample
};

struct DigitiseResult {
    Status status;        // Refused (moved, not seen, no sample, cancelled); BadInput (options)
    AveragedPoint point;  // the averaged tip, tracker frame; meaningful when ok()
    std::vector<TipSample> samples;   // every sample read, in order (invalid ones flagged)
    PointAveragingOptions averaging;  // the thresholds judged by (after autoThresholds)
    double expectedSpreadMm = 0.0;    // s above, from the model; 0 without one
    bool ok() const { return status.ok(); }
};

// The expected 3-D RMS spread of tip samples (the formula above; tremorMm 0 for a real person).
double expectedTipSpreadMm(const TrackerSpec& model, const Vector3d& tipInSensorMm,
                           double tremorMm = 0.0);

// The raw procedure: reads options.samples samples from now (those acquired before notBeforeS
// skipped) and averages their tips. No hand-held motion, no model: the thresholds as given.
DigitiseResult runPointDigitising(Tracker& tracker, const Vector3d& tipInSensorMm,
                                  const DigitiseOptions& options = {}, double notBeforeS = -1e300);

// The station's: `hand` (may be null: a person holds the tool) touches options.touch and puts the
// tool back afterwards; `model` (may be null) sets the thresholds; `clock` (may be null) skips
// samples acquired before the touch began. The tracker must be Connected or Enabled.
// tipInSensorMm is the calibrated tip (the pivot calibration's, ToolCalibration::tipInSensorMm).
DigitiseResult digitisePoint(Tracker& tracker, HandHeldMotion* hand, const Vector3d& tipInSensorMm,
                             const DigitiseOptions& options = {},
                             const TrackerSpec* model = nullptr, const Clock* clock = nullptr);

}  // namespace vrcm
