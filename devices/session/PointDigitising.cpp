#include "devices/session/PointDigitising.h"

#include <algorithm>
#include <cmath>

#include "control/core/Text.h"
#include "control/sensing/PoseAverage.h"

namespace vrcm {

double expectedTipSpreadMm(const TrackerSpec& m, const Vector3d& tipInSensorMm, double tremorMm) {
    const double sp = m.positionRmsMm, sr = degToRad(m.orientationRmsDeg);
    return std::sqrt(sp * sp + (2.0 / 3.0) * sr * sr * tipInSensorMm.squaredNorm() +
                     tremorMm * tremorMm);
}

namespace {

Status checkOptions(const DigitiseOptions& o, const Vector3d& tipInSensorMm) {
    if (!tipInSensorMm.allFinite())
        return Status::badInput("digitise: the tool's tip calibration is not finite");
    if (o.samples < std::max(o.averaging.minSamples, 3))
        return Status::badInput(format("digitise: %d samples asked, at least %d needed", o.samples,
                                       std::max(o.averaging.minSamples, 3)));
    if (o.samples > 1000000) return Status::badInput("digitise: more than 1000000 samples asked");
    if (!(o.sampleTimeoutS > 0.0) || !std::isfinite(o.sampleTimeoutS))
        return Status::badInput(
            "digitise: the sample timeout must be a positive number of seconds");
    return Status::success();
}

}  // namespace

DigitiseResult runPointDigitising(Tracker& tracker, const Vector3d& tipInSensorMm,
                                  const DigitiseOptions& o, double notBeforeS) {
    DigitiseResult r;
    r.averaging = o.averaging;
    if (Status s = checkOptions(o, tipInSensorMm); !s) {
        r.status = s;
        return r;
    }
    r.samples.reserve(static_cast<std::size_t>(o.samples));
    while (static_cast<int>(r.samples.size()) < o.samples) {
        if (o.cancel && o.cancel->load()) {
            r.status = Status::refused("digitise: cancelled");
            return r;
        }
        const std::optional<TrackerSample> s = tracker.nextSample(o.sampleTimeoutS);
        if (!s) {
            r.status =
                Status::refused(format("digitise: no tracker sample within %g s (tracker %s)",
                                       o.sampleTimeoutS, toString(tracker.state())));
            return r;
        }
        if (s->acquiredAtS < notBeforeS) continue;
        TipSample t;
        t.timeS = s->acquiredAtS;
        t.valid = s->status == ToolStatus::Ok && s->sensorToTracker.matrix().allFinite();
        if (t.valid) t.pointMm = s->sensorToTracker * tipInSensorMm;
        r.samples.push_back(t);
    }
    Result<AveragedPoint> a = averageStillPoint(r.samples, r.averaging);
    if (!a) {
        r.status = Status::failure(a.error().kind, "digitise: " + a.message());
        return r;
    }
    r.point = *a;
    return r;
}

DigitiseResult digitisePoint(Tracker& tracker, HandHeldMotion* hand, const Vector3d& tipInSensorMm,
                             const DigitiseOptions& options, const TrackerSpec* model,
                             const Clock* clock) {
    DigitiseOptions o = options;
    double expected = 0.0;
    if (model && tipInSensorMm.allFinite()) {
        expected = expectedTipSpreadMm(*model, tipInSensorMm,
                                       hand ? std::max(0.0, o.touch.tremorMm) : 0.0);
        if (o.autoThresholds) {
            o.averaging.maxRmsSpreadMm = std::max(2.0 * expected, 0.5);
            if (model->jitterCorrelationS > 0.0 && model->rateHz > 0.0) {
                const double rho = ar1Correlation(1.0 / model->rateHz, model->jitterCorrelationS);
                o.averaging.driftSigmas *= ar1StdErrorFactor(std::max(o.samples / 3, 2), rho);
            }
        }
    }
    if (Status s = checkOptions(o, tipInSensorMm); !s) {
        DigitiseResult r;
        r.status = s;
        r.averaging = o.averaging;
        return r;
    }
    const double begunAtS = clock ? clock->nowS() : -1e300;
    if (hand) hand->beginHandHeldTouch(o.touch);
    DigitiseResult r = runPointDigitising(tracker, tipInSensorMm, o, begunAtS);
    if (hand) hand->endHandHeld();
    r.expectedSpreadMm = expected;
    return r;
}

}  // namespace vrcm
