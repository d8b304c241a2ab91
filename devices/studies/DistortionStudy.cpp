#include "devices/studies/DistortionStudy.h"

#include <cmath>
#include <random>

#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"
#include "devices/sim/TrackerDistortion.h"

namespace vrcm {

namespace {

TrackerSpec scaledTracker(const TrackerSpec& base, double scale) {
    TrackerSpec t = base;
    if (t.distortion) {
        t.distortion->positionRmsMm *= scale;
        t.distortion->orientationRmsDeg *= scale;
    }
    if (t.metal) {
        t.metal->positionErrorMm *= scale;
        t.metal->orientationErrorDeg *= scale;
    }
    return t;
}

struct RelativeSums {
    double tip2 = 0.0, disp2 = 0.0, disp = 0.0;
    int n = 0;
};

// Pairs of nearby poses around the scenario's start, seen through the field of `seed`.
void relativeMeasurements(const Scenario& sc, unsigned long long seed, int pairs, double incrementDeg,
                          RelativeSums& sums) {
    // The world builds the field exactly as a run with this seed sees it.
    const SimulatedWorld world(sc, seed);
    const TrackerDistortion& field = world.distortion();
    const ToolCalibration tool = world.trueTool();
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const JointValues start = simStartJoints(sc.robot);
    for (int i = 0; i < pairs; ++i) {
        JointValues a = start;
        a.alphaDeg += 20.0 * u(rng);
        a.betaDeg += 20.0 * u(rng);
        for (int k = 0; k < 3; ++k) a.stageMm[k] += 20.0 * u(rng);
        const double phi = kPi * u(rng);
        JointValues b = a;
        b.alphaDeg += incrementDeg * std::cos(phi);
        b.betaDeg += incrementDeg * std::sin(phi);
        const Pose pa = simSensorToTracker(sc.robot, a), pb = simSensorToTracker(sc.robot, b);
        const Vector3d ta = pa * tool.tipInSensorMm, tb = pb * tool.tipInSensorMm;
        const Vector3d ma = field.apply(pa) * tool.tipInSensorMm, mb = field.apply(pb) * tool.tipInSensorMm;
        sums.tip2 += (ma - ta).squaredNorm();
        sums.disp2 += ((mb - ma) - (tb - ta)).squaredNorm();
        sums.disp += (tb - ta).norm();
        ++sums.n;
    }
}

void pool(MonteCarloResult& into, const MonteCarloResult& from) {
    into.runs.insert(into.runs.end(), from.runs.begin(), from.runs.end());
}

}  // namespace

double slopeOf(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t n = std::min(x.size(), y.size());
    if (n < 2) return 0.0;
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < n; ++i) {
        mx += x[i];
        my += y[i];
    }
    mx /= static_cast<double>(n);
    my /= static_cast<double>(n);
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    return sxx > 0 ? sxy / sxx : 0.0;
}

std::vector<DistortionStudyPoint> runDistortionStudy(const DistortionStudyOptions& o,
                                                     const std::function<void(int, int)>& progress) {
    if (o.scales.empty()) throw Failure(ErrorKind::BadInput, "scales: at least one is needed");
    for (double s : o.scales)
        if (!(s >= 0.0) || !std::isfinite(s)) throw Failure(ErrorKind::BadInput, "scales: each must be >= 0");
    if (!o.tracker.distortion && !o.tracker.metal)
        throw Failure(ErrorKind::BadInput, "tracker: the preset has no distortion to scale (use a -field preset)");
    if (o.trials < 1) throw Failure(ErrorKind::BadInput, "trials: must be at least 1");
    if (o.relativePairs < 1) throw Failure(ErrorKind::BadInput, "pairs: must be at least 1");

    const int perScale = 3 * static_cast<int>(allWorkflows().size()) * o.trials;
    const int total = perScale * static_cast<int>(o.scales.size());
    std::vector<DistortionStudyPoint> points;
    int done = 0;
    for (double scale : o.scales) {
        DistortionStudyPoint pt;
        pt.scale = scale;
        Table1Variant variant;
        variant.tracker = scaledTracker(o.tracker, scale);
        variant.planFrame = o.planFrame;
        if (variant.tracker->distortion) {
            pt.positionRmsMm = variant.tracker->distortion->positionRmsMm;
            pt.orientationRmsDeg = variant.tracker->distortion->orientationRmsDeg;
        }
        const int before = done;
        const std::vector<Table1Cell> cells =
            runTable1(o.params, o.calibration, o.trials, o.baseSeed, o.threads,
                      [&](int k, int) {
                          if (progress) progress(before + k, total);
                      },
                      variant);
        done = before + perScale;
        pt.workflows.resize(allWorkflows().size());
        for (const Table1Cell& c : cells) {
            for (std::size_t w = 0; w < allWorkflows().size(); ++w)
                if (allWorkflows()[w] == c.workflow) pool(pt.workflows[w], c.ours);
        }
        for (MonteCarloResult& m : pt.workflows) fillStatistics(m);

        RelativeSums sums;
        for (int set = 1; set <= 3; ++set) {
            const Scenario sc = variant.apply(loadScenario("table1-set" + std::to_string(set)));
            for (int t = 0; t < o.trials; ++t)
                relativeMeasurements(sc, o.baseSeed + static_cast<unsigned long long>(t),
                                     std::max(1, o.relativePairs / o.trials), o.incrementDeg, sums);
        }
        if (sums.n > 0) {
            pt.tipErrorRmsMm = std::sqrt(sums.tip2 / sums.n);
            pt.displacementErrorRmsMm = std::sqrt(sums.disp2 / sums.n);
            pt.displacementMeanMm = sums.disp / sums.n;
        }
        points.push_back(std::move(pt));
    }
    return points;
}

}  // namespace vrcm
