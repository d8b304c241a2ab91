#pragma once
// Accuracy against the tracker's static distortion (`vrcm distortion`): Table I's three sets x
// three workflows run with a tracker model whose field RMS (position and orientation
// together) is scaled by each factor, the jitter unchanged; and, at each factor, how well the
// relative measurement the Virtual RCM relies on survives the field: the tip displacement
// between two nearby poses (a small rotation increment, as a Virtual RCM step makes) read
// through the field, against the absolute tip position read through it.
//
// The relative-measurement part evaluates the field itself (devices/sim/TrackerDistortion.h,
// no jitter: the question is what a smooth field does to differences), with the true tool
// transform, at poses around each set's start: alpha and beta within +-20 deg and the stage
// within +-20 mm of it, and a second pose incrementDeg away in a random direction.
// All metrics are ground truth; trial i of every cell uses seed baseSeed + i (a new field per
// seed unless the tracker's distortion has its own seed).
#include <functional>
#include <vector>

#include "devices/studies/Study.h"

namespace vrcm {

struct DistortionStudyOptions {
    TrackerSpec tracker;                    // e.g. trackerPreset("fob-2004-field")
    std::vector<double> scales{0.0, 0.25, 0.5, 1.0, 1.5, 2.0};  // of the field's RMS
    PlanFrame planFrame = PlanFrame::Tracker;
    RunParameters params;                   // workflow is set per cell
    CalibrationMode calibration = CalibrationMode::Simulate;
    int trials = 10;
    unsigned long long baseSeed = 1;
    int threads = 0;
    int relativePairs = 300;                // pose pairs per set for the relative measurement
    double incrementDeg = 1.0;              // the rotation between the two poses of a pair
};

struct DistortionStudyPoint {
    double scale = 0.0;
    double positionRmsMm = 0.0;             // the field's RMS at this scale
    double orientationRmsDeg = 0.0;
    // Per workflow (allWorkflows() order), pooled over the three sets' ok runs.
    std::vector<MonteCarloResult> workflows;
    // Relative measurements through the field (ground truth, no jitter), pooled over the sets:
    double tipErrorRmsMm = 0.0;             // RMS |measured tip - true tip|
    double displacementErrorRmsMm = 0.0;    // RMS |measured - true tip displacement| of a pair
    double displacementMeanMm = 0.0;        // mean |true tip displacement| of a pair
};

// Throws a BadInput Failure for unusable options.
std::vector<DistortionStudyPoint> runDistortionStudy(const DistortionStudyOptions& options,
                                                     const std::function<void(int, int)>& progress = {});

// Least-squares slope of y against x (0 with fewer than two distinct x).
double slopeOf(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace vrcm
