#pragma once
// Study engines shared by the command line (`vrcm run`, `table1`, `montecarlo`) and the GUI:
// one simulated run of a scenario end to end (simulated world, calibrations, RunSession), many
// seeded runs spread over threads with summary statistics, and the article's Table I with our
// figures beside it. All metrics come from the simulator's ground truth.
#include <array>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "control/workflow/RunTypes.h"
#include "devices/files/Scenario.h"
#include "devices/session/Station.h"

namespace vrcm {

// --calibration simulate (pivot, spin and stage calibrations in the simulated world with the
// scenario's tracker noise) or ideal (the true tool transform and stage matrix).
enum class CalibrationMode { Simulate, Ideal };
const char* toString(CalibrationMode m);
std::optional<CalibrationMode> calibrationFromString(const std::string& s);

struct SimulatedRun {
    RunResult result;
    double calibrationSimTimeS = 0.0;  // simulated time the calibrations took (not in the run's)
};

// The station source of a mode (devices/session/Station.h).
CalibrationSource calibrationSourceFor(CalibrationMode m);

// Runs `params` on the scenario in a fresh in-process simulated world seeded with `seed` (the
// scenario's own seed when absent), assembled by the station builder
// (devices/session/Station.h) from the "sim" devices. Throws a BadInput Failure for unusable
// parameters. A refused calibration gives status calibration-failed with its reason.
SimulatedRun runSimulated(const Scenario& scenario, const RunParameters& params,
                          CalibrationMode calibration, std::optional<unsigned long long> seed,
                          const std::function<void(const StepEvent&)>& onEvent = {});

// ---- Monte Carlo ---------------------------------------------------------------------------

struct Statistic {
    double mean = 0.0, sd = 0.0, median = 0.0, p95 = 0.0, min = 0.0, max = 0.0;
    int n = 0;
};
Statistic summarize(std::vector<double> values);

struct MonteCarloResult {
    std::vector<RunResult> runs;     // in trial order (trial i used seed baseSeed + i)
    int ok = 0;                      // runs with status ok
    Statistic angleErrorDeg, entryErrorMm, targetDisplacementMm, rotationSteps,
        translationSteps, simTimeS, computeTimeMs;
    double wallTimeS = 0.0;
    int threads = 1;
};
// The statistics of m.runs (over the runs with status ok), m.ok included.
void fillStatistics(MonteCarloResult& m);
// `threads` <= 0: std::thread::hardware_concurrency(). progress(done, total) is called from
// worker threads (serialised) as trials finish. Statistics are over the runs with status ok.
MonteCarloResult runMonteCarlo(const Scenario& scenario, const RunParameters& params,
                               CalibrationMode calibration, int trials,
                               unsigned long long baseSeed, int threads,
                               const std::function<void(int, int)>& progress = {});

// ---- Table I -------------------------------------------------------------------------------

// The article's published figures (Boctor et al. 2004, Table I) for one set and workflow.
struct ArticleFigures {
    double initialAngleDeg = 0.0;
    double initialDisplacementMm = 0.0;
    int rotation = 0;         // Align/Move, Virtual RCM; Hybrid: coarse
    int fineRotation = 0;     // Hybrid only
    int translation = 0;
    double angleErrorDeg = 0.0;
    double targetDisplacementMm = 0.0;
};
ArticleFigures articleTable1(int set /* 1..3 */, WorkflowKind workflow);

struct Table1Cell {
    int set = 1;
    WorkflowKind workflow = WorkflowKind::AlignMove;
    ArticleFigures article;
    MonteCarloResult ours;
    Statistic coarseRotation, fineRotation, initialAngleDeg, initialDisplacementMm;
};
// What a Table I study changes in the article's sets as stored: another tracker (e.g. a
// preset's, `vrcm table1 --tracker-preset`) and the frame the plan is true in.
struct Table1Variant {
    std::optional<TrackerSpec> tracker;
    std::optional<PlanFrame> planFrame;
    // The set's scenario with the variant applied.
    Scenario apply(Scenario s) const;
};

// The three sets (scenarios table1-set1..3) x the three workflows, N seeded trials each.
std::vector<Table1Cell> runTable1(const RunParameters& params, CalibrationMode calibration,
                                  int trials, unsigned long long baseSeed, int threads,
                                  const std::function<void(int, int)>& progress = {},
                                  const Table1Variant& variant = {});

// The article's range of a workflow's angle error (deg) and target displacement (mm) over
// its three sets, and whether a figure is within a factor `factor` of it:
// range.min / factor <= x <= range.max * factor.
struct ArticleRange {
    double angleMinDeg = 0.0, angleMaxDeg = 0.0;
    double displacementMinMm = 0.0, displacementMaxMm = 0.0;
};
ArticleRange articleRange(WorkflowKind workflow);
bool withinFactor(double x, double min, double max, double factor);

}  // namespace vrcm
