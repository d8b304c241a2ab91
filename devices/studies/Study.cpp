#include "devices/studies/Study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "devices/DeviceFactory.h"
#include "devices/files/ScenarioFile.h"

namespace vrcm {

const char* toString(CalibrationMode m) {
    return m == CalibrationMode::Simulate ? "simulate" : "ideal";
}

std::optional<CalibrationMode> calibrationFromString(const std::string& s) {
    if (s == "simulate") return CalibrationMode::Simulate;
    if (s == "ideal") return CalibrationMode::Ideal;
    return std::nullopt;
}

CalibrationSource calibrationSourceFor(CalibrationMode m) {
    return m == CalibrationMode::Simulate ? CalibrationSource::simulate() : CalibrationSource::ideal();
}

SimulatedRun runSimulated(const Scenario& scenario, const RunParameters& params,
                          CalibrationMode calibration, std::optional<unsigned long long> seed,
                          const std::function<void(const StepEvent&)>& onEvent) {
    DeviceContext context;
    context.scenario = scenario;
    context.seed = seed;
    std::unique_ptr<DeviceSet> devices = makeDevices("sim", "sim", context).value();
    StationSetup setup = StationSetup::forScenario(scenario, params);
    setup.calibration = calibrationSourceFor(calibration);
    setup.requireTruth = true;
    setup.seed = seed;
    const StationRun run = runStation(*devices, setup, onEvent).value();
    SimulatedRun out;
    out.result = run.result;
    out.calibrationSimTimeS = run.calibration.simTimeS;
    return out;
}

// ---- statistics ----------------------------------------------------------------------------

Statistic summarize(std::vector<double> v) {
    Statistic s;
    s.n = static_cast<int>(v.size());
    if (v.empty()) {
        s.mean = s.sd = s.median = s.p95 = s.min = s.max = std::nan("");
        return s;
    }
    std::sort(v.begin(), v.end());
    double sum = 0.0;
    for (double x : v) sum += x;
    s.mean = sum / s.n;
    double ss = 0.0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
    // Linear interpolation between order statistics (type 7 quantiles).
    auto q = [&](double p) {
        const double h = (s.n - 1) * p;
        const int lo = static_cast<int>(std::floor(h));
        const int hi = std::min(lo + 1, s.n - 1);
        return v[lo] + (h - lo) * (v[hi] - v[lo]);
    };
    s.median = q(0.5);
    s.p95 = q(0.95);
    s.min = v.front();
    s.max = v.back();
    return s;
}

void fillStatistics(MonteCarloResult& m) {
    std::vector<double> a, e, t, r, tr, st, ct;
    m.ok = 0;
    for (const RunResult& x : m.runs) {
        if (x.status != RunStatus::Ok) continue;
        ++m.ok;
        a.push_back(x.finalAngleErrorDeg);
        e.push_back(x.finalEntryErrorMm);
        t.push_back(x.finalTargetDisplacementMm);
        r.push_back(x.steps.rotation);
        tr.push_back(x.steps.translation);
        st.push_back(x.simTimeS);
        ct.push_back(x.computeTimeMs);
    }
    m.angleErrorDeg = summarize(a);
    m.entryErrorMm = summarize(e);
    m.targetDisplacementMm = summarize(t);
    m.rotationSteps = summarize(r);
    m.translationSteps = summarize(tr);
    m.simTimeS = summarize(st);
    m.computeTimeMs = summarize(ct);
}

namespace {

template <class Job>
void parallelFor(int n, int threads, const Job& job) {
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::max(1, std::min(threads, n));
    std::atomic<int> next{0};
    auto worker = [&] {
        for (int i = next++; i < n; i = next++) job(i);
    };
    if (threads == 1) {
        worker();
        return;
    }
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
}

}  // namespace

MonteCarloResult runMonteCarlo(const Scenario& scenario, const RunParameters& params,
                               CalibrationMode calibration, int trials,
                               unsigned long long baseSeed, int threads,
                               const std::function<void(int, int)>& progress) {
    validate(params).orThrow();
    if (trials < 1) throw Failure(ErrorKind::BadInput, "trials: must be at least 1");
    MonteCarloResult m;
    m.runs.resize(static_cast<size_t>(trials));
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    m.threads = std::max(1, std::min(threads, trials));
    std::mutex mu;
    int done = 0;
    const auto t0 = std::chrono::steady_clock::now();
    parallelFor(trials, m.threads, [&](int i) {
        m.runs[static_cast<size_t>(i)] =
            runSimulated(scenario, params, calibration, baseSeed + static_cast<unsigned long long>(i)).result;
        if (progress) {
            std::lock_guard<std::mutex> lock(mu);
            progress(++done, trials);
        }
    });
    m.wallTimeS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fillStatistics(m);
    return m;
}

// ---- Table I -------------------------------------------------------------------------------

ArticleFigures articleTable1(int set, WorkflowKind w) {
    static const double angle[3] = {15.6, 28.7, 51.4};
    static const double disp[3] = {21.2, 41.8, 118.2};
    static const int rot[3] = {17, 35, 66};
    static const int fine[3] = {2, 2, 3};
    static const double amAngle[3] = {2.2, 2.8, 2.1}, amDisp[3] = {1.05, 2.81, 3.40};
    static const double vrAngle[3] = {2.8, 2.2, 2.8}, vrDisp[3] = {1.68, 3.02, 5.15};
    static const double hyAngle[3] = {1.4, 1.7, 1.9}, hyDisp[3] = {0.78, 2.44, 3.99};
    if (set < 1 || set > 3) throw Failure(ErrorKind::BadInput, "set: must be 1, 2 or 3");
    const int i = set - 1;
    ArticleFigures f;
    f.initialAngleDeg = angle[i];
    f.initialDisplacementMm = disp[i];
    f.rotation = rot[i];
    switch (w) {
        case WorkflowKind::AlignMove:
            f.translation = 1;
            f.angleErrorDeg = amAngle[i];
            f.targetDisplacementMm = amDisp[i];
            break;
        case WorkflowKind::VirtualRcm:
            f.translation = rot[i];
            f.angleErrorDeg = vrAngle[i];
            f.targetDisplacementMm = vrDisp[i];
            break;
        case WorkflowKind::Hybrid:
            f.fineRotation = fine[i];
            f.translation = fine[i];
            f.angleErrorDeg = hyAngle[i];
            f.targetDisplacementMm = hyDisp[i];
            break;
    }
    return f;
}

Scenario Table1Variant::apply(Scenario s) const {
    if (tracker) s.tracker = *tracker;
    if (planFrame) s.plan.frame = *planFrame;
    return s;
}

ArticleRange articleRange(WorkflowKind w) {
    ArticleRange r;
    r.angleMinDeg = r.displacementMinMm = 1e300;
    r.angleMaxDeg = r.displacementMaxMm = -1e300;
    for (int set = 1; set <= 3; ++set) {
        const ArticleFigures f = articleTable1(set, w);
        r.angleMinDeg = std::min(r.angleMinDeg, f.angleErrorDeg);
        r.angleMaxDeg = std::max(r.angleMaxDeg, f.angleErrorDeg);
        r.displacementMinMm = std::min(r.displacementMinMm, f.targetDisplacementMm);
        r.displacementMaxMm = std::max(r.displacementMaxMm, f.targetDisplacementMm);
    }
    return r;
}

bool withinFactor(double x, double min, double max, double factor) {
    return x >= min / factor && x <= max * factor;
}

std::vector<Table1Cell> runTable1(const RunParameters& params, CalibrationMode calibration,
                                  int trials, unsigned long long baseSeed, int threads,
                                  const std::function<void(int, int)>& progress, const Table1Variant& variant) {
    std::vector<Table1Cell> cells;
    const int total = 3 * static_cast<int>(allWorkflows().size()) * trials;
    int done = 0;
    for (int set = 1; set <= 3; ++set) {
        const Scenario sc = variant.apply(loadScenario("table1-set" + std::to_string(set)));
        for (WorkflowKind w : allWorkflows()) {
            RunParameters p = params;
            p.workflow = w;
            if (w == WorkflowKind::AlignMove) p.heuristic = HeuristicKind::Cross;
            Table1Cell c;
            c.set = set;
            c.workflow = w;
            c.article = articleTable1(set, w);
            const int before = done;
            c.ours = runMonteCarlo(sc, p, calibration, trials, baseSeed, threads, [&](int k, int) {
                if (progress) progress(before + k, total);
            });
            done = before + trials;
            std::vector<double> coarse, fine, ia, id;
            for (const RunResult& r : c.ours.runs) {
                ia.push_back(r.initialAngleErrorDeg);
                id.push_back(r.initialTargetDisplacementMm);
                if (r.status != RunStatus::Ok) continue;
                coarse.push_back(r.steps.coarseRotation);
                fine.push_back(r.steps.rotation - r.steps.coarseRotation);
            }
            c.coarseRotation = summarize(coarse);
            c.fineRotation = summarize(fine);
            c.initialAngleDeg = summarize(ia);
            c.initialDisplacementMm = summarize(id);
            cells.push_back(std::move(c));
        }
    }
    return cells;
}

}  // namespace vrcm
