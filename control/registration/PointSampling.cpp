#include "control/registration/PointSampling.h"

#include <algorithm>
#include <cmath>

#include "control/core/Text.h"

namespace vrcm {

namespace {

struct Moments {
    Vector3d mean = Vector3d::Zero();
    Vector3d sumSq = Vector3d::Zero();  // per-axis sum of squared deviations from the mean
    int n = 0;
};

Moments momentsOf(const std::vector<Vector3d>& p, std::size_t begin, std::size_t end) {
    Moments m;
    m.n = static_cast<int>(end - begin);
    for (std::size_t i = begin; i < end; ++i) m.mean += p[i];
    m.mean /= static_cast<double>(m.n);
    for (std::size_t i = begin; i < end; ++i) m.sumSq += (p[i] - m.mean).cwiseAbs2();
    return m;
}

}  // namespace

Result<AveragedPoint> averageStillPoint(const std::vector<TipSample>& samples, const PointAveragingOptions& options) {
    if (samples.empty()) return Error{ErrorKind::BadInput, "no samples of the tool tip"};
    std::vector<Vector3d> p;
    p.reserve(samples.size());
    AveragedPoint a;
    double t0 = 0.0, t1 = 0.0;
    for (const TipSample& s : samples) {
        if (!s.valid || !s.pointMm.allFinite()) {
            ++a.samplesInvalid;
            continue;
        }
        if (p.empty()) t0 = s.timeS;
        t1 = s.timeS;
        p.push_back(s.pointMm);
    }
    const int n = static_cast<int>(p.size());
    const int need = std::max(options.minSamples, 3);
    if (n < need)
        return Error{ErrorKind::Refused,
                     format("only %d of %zu samples saw the tool (%d needed): keep the tool in view and sample again",
                            n, samples.size(), need)};
    a.samplesUsed = n;
    a.durationS = t1 - t0;

    const Moments all = momentsOf(p, 0, p.size());
    a.pointMm = all.mean;
    a.rmsSpreadMm = std::sqrt(all.sumSq.sum() / n);
    a.standardErrorMm = a.rmsSpreadMm / std::sqrt(static_cast<double>(n));

    const std::size_t third = p.size() / 3;
    const Moments first = momentsOf(p, 0, third), last = momentsOf(p, p.size() - third, p.size());
    a.driftMm = (last.mean - first.mean).norm();
    const double pooledDof = std::max(1, first.n + last.n - 2);
    const Vector3d varAxis = (first.sumSq + last.sumSq) / pooledDof;
    const double driftSe = std::sqrt(varAxis.sum() * (1.0 / first.n + 1.0 / last.n));
    if (a.driftMm > options.maxDriftMm && a.driftMm > options.driftSigmas * driftSe)
        return Error{ErrorKind::Refused,
                     format("the tool moved while sampling: its tip drifted %.2f mm between the first and the last "
                            "third of the %d samples (limit %.2f mm, noise %.2f mm): hold it still on the fiducial "
                            "and sample again",
                            a.driftMm, n, options.maxDriftMm, driftSe)};
    if (a.rmsSpreadMm > options.maxRmsSpreadMm)
        return Error{ErrorKind::Refused,
                     format("the tool was not still: the samples spread %.2f mm RMS about their mean (limit %.2f mm): "
                            "hold it still on the fiducial and sample again",
                            a.rmsSpreadMm, options.maxRmsSpreadMm)};
    return a;
}

}  // namespace vrcm
