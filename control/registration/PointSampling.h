#pragma once
// Digitising one fiducial: the tracked tool tip rests on it while the tracker reports many
// samples; their mean is the point, provided the tool held still. The caller passes the tip
// positions (tracker frame, mm) of one touch in time order, invalid samples included (a sample
// the tracker reported out of view or missing); the function returns the average or refuses.
//
// Stillness is judged two ways:
//   drift   the distance between the means of the first and the last third of the valid
//           samples; the tool moved when it exceeds maxDriftMm AND driftSigmas times its own
//           standard error (sqrt(sum over axes of s_a^2 (1/n1 + 1/n3)), s_a the pooled per-axis
//           SD within the two thirds), so tracker noise alone does not refuse a touch;
//   spread  the RMS distance of the valid samples from their mean exceeds maxRmsSpreadMm (set
//           it to about twice the tracker's 3-D position RMS).
// A refusal is ErrorKind::Refused (hold the tool still and sample again); too few valid
// samples is Refused too (the tracker lost the tool: sample again), an empty sequence BadInput.
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

struct TipSample {
    double timeS = 0.0;
    Vector3d pointMm = Vector3d::Zero();
    bool valid = true;  // false: the tracker did not see the tool (the point is not used)
};

struct PointAveragingOptions {
    int minSamples = 10;
    double maxDriftMm = 0.5;
    double driftSigmas = 4.0;
    double maxRmsSpreadMm = 5.0;
};

struct AveragedPoint {
    Vector3d pointMm = Vector3d::Zero();   // mean of the valid samples
    double rmsSpreadMm = 0.0;              // RMS distance of the samples from the mean
    double standardErrorMm = 0.0;          // 3-D standard error of the mean: rmsSpread / sqrt(n)
    double driftMm = 0.0;                  // first-third to last-third mean distance
    int samplesUsed = 0;
    int samplesInvalid = 0;
    double durationS = 0.0;                // last minus first valid sample time
};

Result<AveragedPoint> averageStillPoint(const std::vector<TipSample>& samples,
                                        const PointAveragingOptions& options = {});

}  // namespace vrcm
