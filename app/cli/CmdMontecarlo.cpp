// `vrcm montecarlo`: many seeded runs of one scenario, spread over all cores.
//   vrcm montecarlo --scenario FILE --trials N [--workflow W] [--strategy S] [--heuristic H]
//                   [--calibration C] [--seed N] [--threads N] [--png FILE] [--csv FILE]
//                   [--json] [--param KEY=VALUE]
// Prints mean, sd, median and 95th percentile of the angle error, entry error, target
// displacement, steps and simulated time; writes a histogram PNG (and, on request, one CSV
// row per trial). A progress bar goes to stderr.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/Plot.h"
#include "app/cli/Options.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/studies/Study.h"

namespace vrcm::cli {

namespace {

nlohmann::ordered_json statJson(const Statistic& s) {
    return {{"mean", s.mean}, {"sd", s.sd}, {"median", s.median}, {"p95", s.p95},
            {"min", s.min}, {"max", s.max}};
}

}  // namespace

int cmdMontecarlo(const Args& args) {
    std::string scenarioArg, png, csv;
    RunParameters params;
    CalibrationMode calibration = CalibrationMode::Simulate;
    std::optional<unsigned long long> seed;
    long trials = 0, threads = 0;
    bool json = false;
    Scenario scenario;
    try {
        Options o("montecarlo", "Usage: vrcm montecarlo --scenario NAME|FILE --trials N [options]",
                  "N seeded runs (seeds SEED .. SEED+N-1) of one scenario, spread over all cores;\n"
                  "mean, sd, median and 95th percentile of the metrics over the runs that ended ok.");
        o.text("--scenario", "S", "built-in scenario name or scenario file", scenarioArg).required();
        o.integer("--trials", "N", "number of runs (1..1000000)", trials, 1, 1000000).required();
        o.controller(params, calibration);
        o.seed("--seed", "N", "first seed (default: the scenario's)", seed);
        o.integer("--threads", "N", "worker threads (default: all cores)", threads, 1, 1024);
        o.text("--png", "FILE", "histogram PNG (default montecarlo-SCENARIO.png)", png).nonEmpty();
        o.text("--csv", "FILE", "one row per trial", csv).nonEmpty();
        o.flag("--json", "print the summary as one JSON object instead of the table", json);
        if (!o.parse(args)) return 0;
        if (const Status s = validate(params); !s) badArgs(s.message());
        scenario = loadScenario(scenarioArg);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm montecarlo: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    if (png.empty()) png = "montecarlo-" + scenario.name + ".png";
    const unsigned long long first = seed ? *seed : scenario.seed;

    MonteCarloResult m;
    try {
        m = runMonteCarlo(scenario, params, calibration, static_cast<int>(trials), first,
                          static_cast<int>(threads), [](int d, int t) { printProgress("montecarlo", d, t); });
    } catch (const std::exception& e) {
        std::fprintf(stderr, "\nvrcm montecarlo: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    std::fprintf(stderr, "\n");

    // Files first: a failure to write is reported before the summary.
    try {
        std::vector<double> a, e, t, rot, st;
        for (const RunResult& r : m.runs) {
            if (r.status != RunStatus::Ok) continue;
            a.push_back(r.finalAngleErrorDeg);
            e.push_back(r.finalEntryErrorMm);
            t.push_back(r.finalTargetDisplacementMm);
            rot.push_back(r.steps.rotation);
            st.push_back(r.simTimeS);
        }
        char title[256];
        std::snprintf(title, sizeof title, "%s: %s / %s / %s, %d of %ld runs ok (seeds %llu..%llu)",
                      scenario.name.c_str(), toString(params.workflow), toString(params.strategy),
                      toString(params.heuristic), m.ok, trials, first,
                      first + static_cast<unsigned long long>(trials) - 1);
        writeHistogramsPng(png,
                           {{"angle error", "angle error (deg)", a},
                            {"entry error", "tip to entry when aligned (mm)", e},
                            {"target displacement", "tip to target after insertion (mm)", t},
                            {"rotation steps", "rotation steps", rot},
                            {"simulated time", "simulated time (s)", st}},
                           title);
        if (!csv.empty()) {
            std::ostringstream os;
    os.precision(12);
            os << "trial,seed,status,converged,initial_angle_error_deg,initial_target_displacement_mm,"
                  "rotation,coarse_rotation,translation,insertion,readings,samples,angle_error_deg,"
                  "entry_error_mm,target_displacement_mm,sim_time_s,compute_time_ms\n";
            for (size_t i = 0; i < m.runs.size(); ++i) {
                const RunResult& r = m.runs[i];
                os << i << ',' << first + i << ',' << toString(r.status) << ',' << (r.converged ? 1 : 0) << ','
                   << r.initialAngleErrorDeg << ',' << r.initialTargetDisplacementMm << ',' << r.steps.rotation
                   << ',' << r.steps.coarseRotation << ',' << r.steps.translation << ',' << r.steps.insertion
                   << ',' << r.steps.readings << ',' << r.steps.samples << ',' << r.finalAngleErrorDeg << ','
                   << r.finalEntryErrorMm << ',' << r.finalTargetDisplacementMm << ',' << r.simTimeS << ','
                   << r.computeTimeMs << '\n';
            }
            writeFileAtomically(csv, os.str()).orThrow();
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm montecarlo: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }

    std::map<std::string, int> statuses;
    for (const RunResult& r : m.runs) statuses[toString(r.status)]++;
    // The excursion bound over every trial, whatever its status (a run that stopped may have
    // left the bound before it did): the worst true and estimated excursions at the skin and
    // the number of trials whose true excursion exceeded the bound, both from the true entry
    // (X) and from the point the tip rested on (what the controller bounds; docs/controller.md).
    double worstTrue = 0.0, worstFromRest = 0.0, worstEstimated = 0.0;
    int exceeding = 0, exceedingFromRest = 0;
    for (const RunResult& r : m.runs) {
        worstTrue = std::max(worstTrue, r.maxExcursionMm);
        worstFromRest = std::max(worstFromRest, r.maxExcursionFromRestMm);
        worstEstimated = std::max(worstEstimated, r.maxEstimatedExcursionMm);
        if (r.maxExcursionMm > r.excursionBoundMm) ++exceeding;
        if (r.maxExcursionFromRestMm > r.excursionBoundMm) ++exceedingFromRest;
    }
    const bool virtualRcm = !m.runs.empty() && m.runs.front().haveVirtualRcm;
    if (json) {
        nlohmann::ordered_json j;
        j["scenario"] = scenario.name;
        j["workflow"] = toString(params.workflow);
        j["strategy"] = toString(params.strategy);
        j["heuristic"] = toString(params.heuristic);
        j["calibration"] = toString(calibration);
        j["trials"] = trials;
        j["first_seed"] = first;
        j["ok"] = m.ok;
        j["statuses"] = statuses;
        j["angle_error_deg"] = statJson(m.angleErrorDeg);
        j["entry_error_mm"] = statJson(m.entryErrorMm);
        j["target_displacement_mm"] = statJson(m.targetDisplacementMm);
        j["rotation_steps"] = statJson(m.rotationSteps);
        j["translation_steps"] = statJson(m.translationSteps);
        j["sim_time_s"] = statJson(m.simTimeS);
        j["compute_time_ms"] = statJson(m.computeTimeMs);
        j["wall_time_s"] = m.wallTimeS;
        j["threads"] = m.threads;
        j["png"] = png;
        j["safety"] = {{"bound_mm", params.excursionBoundMm},
                       {"max_excursion_mm", worstTrue},
                       {"max_estimated_excursion_mm", worstEstimated},
                       {"trials_exceeding_bound", exceeding},
                       {"max_excursion_from_rest_mm", worstFromRest},
                       {"trials_exceeding_bound_from_rest", exceedingFromRest}};
        std::printf("%s\n", j.dump().c_str());
        return 0;
    }
    std::printf("Monte Carlo: scenario %s, workflow %s, strategy %s, heuristic %s, calibration %s\n",
                scenario.name.c_str(), toString(params.workflow), toString(params.strategy),
                toString(params.heuristic), toString(calibration));
    std::printf("%ld trials (seeds %llu..%llu), %d ok", trials, first,
                first + static_cast<unsigned long long>(trials) - 1, m.ok);
    for (const auto& [k, v] : statuses)
        if (k != "ok") std::printf(", %d %s", v, k.c_str());
    std::printf("; %.2f s wall on %d threads (%.0f trials/s)\n\n", m.wallTimeS, m.threads,
                trials / std::max(m.wallTimeS, 1e-9));
    std::printf("%-34s %10s %10s %10s %10s\n", "metric (runs ok)", "mean", "sd", "median", "p95");
    auto row = [](const char* name, const Statistic& s) {
        std::printf("%-34s %10.4g %10.4g %10.4g %10.4g\n", name, s.mean, s.sd, s.median, s.p95);
    };
    row("angle error (deg)", m.angleErrorDeg);
    row("entry error (mm)", m.entryErrorMm);
    row("target displacement (mm)", m.targetDisplacementMm);
    row("rotation steps", m.rotationSteps);
    row("translation steps", m.translationSteps);
    row("simulated time (s)", m.simTimeS);
    row("controller compute (ms)", m.computeTimeMs);
    if (virtualRcm)
        std::printf(
            "\nsafety (all trials): bound %.3f mm; worst excursion %.3f mm true, %.3f mm "
            "estimated; %d of %ld trials exceeded the bound; from the point the tip rested on: "
            "worst %.3f mm true, %d of %ld trials exceeded the bound\n",
            params.excursionBoundMm, worstTrue, worstEstimated, exceeding, trials, worstFromRest,
            exceedingFromRest, trials);
    else
        std::printf("\nsafety (all trials): bound %.3f mm; no Virtual RCM phase: excursion 0 mm\n",
                    params.excursionBoundMm);
    std::printf("\nhistograms: %s%s%s\n", png.c_str(), csv.empty() ? "" : ", per-trial CSV: ", csv.c_str());
    return 0;
}

}  // namespace vrcm::cli
