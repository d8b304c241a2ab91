// `vrcm timebudget`: the time-accuracy curve of the sensing's time budget (docs/controller.md,
// "Noise-aware sensing"): one scenario run with each tracker preset in place of its own and
// sensing.floorFraction (the fraction of the calibration floor a reading at the entry stops at)
// swept over the given values, the tip's sensing.floorFractionMm in proportion, N seeded trials
// per point. Median simulated procedure time (calibrations excluded, insertion included) against
// the median angle error and target displacement, one curve per preset, each point labelled with
// its fraction, the article's operating point (Hybrid, Table I: 0.8-1.2 s, 1.4-1.9 deg,
// 0.78-3.99 mm) marked; a CSV row per preset and fraction.
//   vrcm timebudget [--scenario S] [--trials N] [--fractions A,B,...] [--tracker-presets P,Q,...]
//                   [--workflow W] [--strategy S] [--heuristic H] [--calibration C]
//                   [--param KEY=VALUE] [--seed N] [--threads N] [--csv FILE] [--png FILE]
//                   [--json]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "app/cli/Plot.h"
#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/studies/Study.h"

namespace vrcm::cli {

namespace {

// The article's Hybrid operating point (../shared/method.md: about 40 ms a step, a solution in
// 0.8-1.2 s; Table I's Hybrid errors over its three sets).
constexpr double kArticleTimeMinS = 0.8, kArticleTimeMaxS = 1.2;
constexpr double kArticleAngleMinDeg = 1.4, kArticleAngleMaxDeg = 1.9;
constexpr double kArticleDispMinMm = 0.78, kArticleDispMaxMm = 3.99;

std::vector<std::string> splitList(const std::string& option, const std::string& text) {
    std::vector<std::string> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) v.push_back(item);
    if (v.empty()) badArgs(option + ": give at least one value");
    return v;
}

struct Point {
    std::string preset;
    double fraction = 0.0;
    double tipFraction = 0.0;  // sensing.floorFractionMm as run
    MonteCarloResult m;
};

// The mean of each part of the runs' time (over the runs ok: the parts sum to the mean time).
TimeBreakdown meanBreakdown(const MonteCarloResult& m) {
    TimeBreakdown b;
    int n = 0;
    for (const RunResult& r : m.runs) {
        if (r.status != RunStatus::Ok) continue;
        ++n;
        for (int k = 0; k < kReadPurposes; ++k) {
            b.readingS[k] += r.time.readingS[k];
            b.readings[k] += r.time.readings[k];
            b.samples[k] += r.time.samples[k];
        }
        b.rotationS += r.time.rotationS;
        b.translationS += r.time.translationS;
        b.insertionS += r.time.insertionS;
        b.otherS += r.time.otherS;
    }
    if (n == 0) return b;
    for (int k = 0; k < kReadPurposes; ++k) {
        b.readingS[k] /= n;
        b.readings[k] = static_cast<int>(std::lround(double(b.readings[k]) / n));
        b.samples[k] = static_cast<int>(std::lround(double(b.samples[k]) / n));
    }
    b.rotationS /= n;
    b.translationS /= n;
    b.insertionS /= n;
    b.otherS /= n;
    return b;
}

// The run ok whose time is the median (the lower one of an even count); null: none ok.
const RunResult* medianRun(const MonteCarloResult& m) {
    std::vector<const RunResult*> ok;
    for (const RunResult& r : m.runs)
        if (r.status == RunStatus::Ok) ok.push_back(&r);
    if (ok.empty()) return nullptr;
    std::sort(ok.begin(), ok.end(),
              [](const RunResult* a, const RunResult* b) { return a->simTimeS < b->simTimeS; });
    return ok[(ok.size() - 1) / 2];
}

nlohmann::ordered_json breakdownJson(const TimeBreakdown& b) {
    nlohmann::ordered_json readings, motions;
    for (int k = 0; k < kReadPurposes; ++k)
        readings[toString(static_cast<ReadPurpose>(k))] = {
            {"s", b.readingS[k]}, {"readings", b.readings[k]}, {"samples", b.samples[k]}};
    motions = {{"rotation_s", b.rotationS},
               {"translation_s", b.translationS},
               {"insertion_s", b.insertionS}};
    return {{"readings", readings}, {"motions", motions}, {"other_s", b.otherS}};
}

// "coarse 0.41 (3/90) fine ... | rotation 0.20 ..."
std::string breakdownText(const TimeBreakdown& b) {
    char buf[512];
    std::string t;
    for (int k = 0; k < kReadPurposes; ++k) {
        std::snprintf(buf, sizeof buf, "%s %.2f (%d/%d) ", toString(static_cast<ReadPurpose>(k)),
                      b.readingS[k], b.readings[k], b.samples[k]);
        t += buf;
    }
    std::snprintf(buf, sizeof buf, "| rotation %.2f translation %.2f insertion %.2f | other %.2f",
                  b.rotationS, b.translationS, b.insertionS, b.otherS);
    return t + buf;
}

LineSeries box(const std::string& name, double x0, double x1, double y0, double y1) {
    LineSeries s{name, {x0, x1, x1, x0, x0}, {y0, y0, y1, y1, y0}};
    s.dashed = true;
    return s;
}

}  // namespace

int cmdTimeBudget(const Args& args) {
    RunParameters params;
    CalibrationMode calibration = CalibrationMode::Simulate;
    std::string scenarioArg = "default", csv = "timebudget.csv", png = "timebudget.png";
    std::vector<double> fractions{0.25, 0.5, 1, 2, 4};
    std::vector<std::string> presets = trackerPresetNames();
    std::optional<unsigned long long> seed;
    long trials = 50, threads = 0;
    bool json = false;
    Scenario scenario;
    try {
        Options o(
            "timebudget", "Usage: vrcm timebudget [options]",
            "The time budget: simulated procedure time (calibrations excluded, insertion\n"
            "included) against accuracy as sensing.floorFraction, the fraction of the\n"
            "calibration floor at which a reading at the entry stops, is swept (the tip's\n"
            "sensing.floorFractionMm in proportion); one curve per\n"
            "tracker preset (the scenario's tracker replaced by it), the article's operating\n"
            "point (0.8-1.2 s; 1.4-1.9 deg, 0.78-3.99 mm) marked. N seeded trials per point;\n"
            "medians over the runs that ended ok.");
        o.text("--scenario", "S", "built-in scenario name or scenario file (default default)",
               scenarioArg)
            .nonEmpty();
        o.integer("--trials", "N", "trials per preset and fraction (default 50)", trials, 1,
                  1000000);
        o.custom("--fractions", "A,B,...",
                 "values of sensing.floorFraction (default 0.25,0.5,1,2,4)",
                 [&fractions](const std::string& v) {
                     fractions.clear();
                     for (const std::string& t : splitList("--fractions", v)) {
                         const double x = parseNumber("--fractions", t);
                         if (!(x > 0.0 && x <= 10.0))
                             badArgs("--fractions: each must be in (0, 10], got " + t);
                         fractions.push_back(x);
                     }
                 });
        o.custom("--tracker-presets", "P,Q,...",
                 "tracker presets (default: all, see docs/scenario-format.md)",
                 [&presets](const std::string& v) {
                     presets = splitList("--tracker-presets", v);
                     for (const std::string& p : presets) trackerPreset(p);  // unknown: BadInput
                 });
        o.controller(params, calibration);
        o.custom("--param", "KEY=VALUE",
                 "set a controller parameter (repeatable; sensing.floorFraction is the swept one)",
                 [&params](const std::string& v) {
                     const std::size_t eq = v.find('=');
                     if (eq == std::string::npos || eq == 0)
                         badArgs("--param: expected KEY=VALUE, got '" + v + "'");
                     const std::string key = v.substr(0, eq);
                     if (key == "sensing.floorFraction")
                         badArgs("--param: sensing.floorFraction is swept: use --fractions");
                     if (const Status s = setParameter(
                             params, key, parseNumber("--param " + key, v.substr(eq + 1)));
                         !s)
                         badArgs("--param " + s.message());
                 });
        o.seed("--seed", "N", "first seed (default: the scenario's)", seed);
        o.integer("--threads", "N", "worker threads (default: all cores)", threads, 1, 1024);
        o.text("--csv", "FILE", "one row per preset and fraction (default timebudget.csv)", csv)
            .nonEmpty();
        o.text("--png", "FILE", "the time-accuracy curves (default timebudget.png)", png)
            .nonEmpty();
        o.flag("--json", "print the summary as one JSON object instead of the table", json);
        o.footer("Exit codes: 0 ok, 2 bad input.");
        if (!o.parse(args)) return 0;
        if (const Status s = validate(params); !s) badArgs(s.message());
        scenario = loadScenario(scenarioArg);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm timebudget: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    const unsigned long long first = seed ? *seed : scenario.seed;

    std::vector<Point> points;
    const int total =
        static_cast<int>(presets.size() * fractions.size() * static_cast<std::size_t>(trials));
    int done = 0;
    try {
        for (const std::string& preset : presets) {
            Scenario s = scenario;
            s.tracker = trackerPreset(preset);
            for (double f : fractions) {
                RunParameters p = params;
                p.sensing.floorFraction = f;
                // The tip's fraction keeps its ratio to the swept one (2 / 1.75 by default), so
                // that the default's point is on the curve.
                if (params.sensing.floorFractionMm > 0.0 && params.sensing.floorFraction > 0.0)
                    p.sensing.floorFractionMm =
                        f * params.sensing.floorFractionMm / params.sensing.floorFraction;
                Point pt{preset, f, p.sensing.floorFractionMm, {}};
                pt.m = runMonteCarlo(
                    s, p, calibration, static_cast<int>(trials), first, static_cast<int>(threads),
                    [&done, total](int d, int) { printProgress("timebudget", done + d, total); });
                done += static_cast<int>(trials);
                points.push_back(std::move(pt));
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "\nvrcm timebudget: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    std::fprintf(stderr, "\n");

    const std::string what = scenario.name + ", " + toString(params.workflow) + " / " +
                             toString(params.strategy) + ", " + std::to_string(trials) +
                             " trials per point";
    try {
        std::ostringstream os;
        os.precision(12);
        os << "tracker_preset,floor_fraction,workflow,strategy,runs,ok,sim_time_s_median,sim_time_"
              "s_p95,"
              "angle_error_deg_median,entry_error_mm_median,target_displacement_mm_median,rotation_"
              "median,"
              "samples_mean,time_coarse_s_mean,time_fine_s_mean,time_final_s_mean,time_post_"
              "insertion_s_mean,time_rotation_s_mean,time_translation_s_mean,time_insertion_s_"
              "mean,time_other_s_mean\n";
        std::vector<LineSeries> angle, disp;
        for (const std::string& preset : presets) {
            LineSeries a{preset, {}, {}}, d{preset, {}, {}};
            for (const Point& pt : points) {
                if (pt.preset != preset) continue;
                const MonteCarloResult& m = pt.m;
                double samples = 0.0;
                for (const RunResult& r : m.runs) samples += r.steps.samples;
                samples /= std::max<std::size_t>(1, m.runs.size());
                os << preset << ',' << pt.fraction << ',' << toString(params.workflow) << ','
                   << toString(params.strategy) << ',' << m.runs.size() << ',' << m.ok << ','
                   << m.simTimeS.median << ',' << m.simTimeS.p95 << ',' << m.angleErrorDeg.median
                   << ',' << m.entryErrorMm.median << ',' << m.targetDisplacementMm.median << ','
                   << m.rotationSteps.median << ',' << samples;
                const TimeBreakdown b = meanBreakdown(m);
                for (double v : b.readingS) os << ',' << v;
                os << ',' << b.rotationS << ',' << b.translationS << ',' << b.insertionS << ','
                   << b.otherS << '\n';
                if (m.ok > 0) {
                    a.x.push_back(m.simTimeS.median);
                    a.y.push_back(m.angleErrorDeg.median);
                    d.x.push_back(m.simTimeS.median);
                    d.y.push_back(m.targetDisplacementMm.median);
                    // Each point names its fraction; the default's is emphasised.
                    const bool isDefault = pt.fraction == RunParameters{}.sensing.floorFraction;
                    const std::string label =
                        "f " + shortest(pt.fraction) + (isDefault ? " (default)" : "");
                    for (LineSeries* l : {&a, &d}) {
                        l->labels.push_back(label);
                        l->emphasised.push_back(isDefault ? 1 : 0);
                    }
                }
            }
            angle.push_back(a);
            disp.push_back(d);
        }
        writeFileAtomically(csv, os.str()).orThrow();
        angle.push_back(box("article (Hybrid)", kArticleTimeMinS, kArticleTimeMaxS,
                            kArticleAngleMinDeg, kArticleAngleMaxDeg));
        disp.push_back(box("article (Hybrid)", kArticleTimeMinS, kArticleTimeMaxS,
                           kArticleDispMinMm, kArticleDispMaxMm));
        PlotOptions po;
        po.logY = true;
        po.height = 600;
        po.xFromZero = true;  // the article's 0.8-1.2 s box off the left edge
        const std::string xLabel =
            "median simulated procedure time (s; calibrations excluded, insertion included); "
            "f: sensing.floorFraction";
        writeStackedPng(png, {linePlotPng(angle, "Time budget: angle error (" + what + ")", xLabel,
                                          "median angle error (deg)", po),
                              linePlotPng(disp, "Time budget: target displacement (" + what + ")",
                                          xLabel, "median target displacement (mm)", po)});
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm timebudget: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }

    if (json) {
        nlohmann::ordered_json j;
        j["scenario"] = scenario.name;
        j["workflow"] = toString(params.workflow);
        j["strategy"] = toString(params.strategy);
        j["calibration"] = toString(calibration);
        j["trials"] = trials;
        j["first_seed"] = first;
        j["article"] = {{"time_s", {kArticleTimeMinS, kArticleTimeMaxS}},
                        {"angle_error_deg", {kArticleAngleMinDeg, kArticleAngleMaxDeg}},
                        {"target_displacement_mm", {kArticleDispMinMm, kArticleDispMaxMm}}};
        nlohmann::ordered_json pts = nlohmann::ordered_json::array();
        for (const Point& pt : points) {
            nlohmann::ordered_json q = {
                {"tracker_preset", pt.preset},
                {"floor_fraction", pt.fraction},
                {"floor_fraction_mm", pt.tipFraction},
                {"ok", pt.m.ok},
                {"sim_time_s", pt.m.simTimeS.median},
                {"angle_error_deg", pt.m.angleErrorDeg.median},
                {"entry_error_mm", pt.m.entryErrorMm.median},
                {"target_displacement_mm", pt.m.targetDisplacementMm.median},
                {"time_mean", breakdownJson(meanBreakdown(pt.m))}};
            if (const RunResult* r = medianRun(pt.m)) {
                nlohmann::ordered_json mr = breakdownJson(r->time);
                mr["sim_time_s"] = r->simTimeS;
                mr["angle_error_deg"] = r->finalAngleErrorDeg;
                mr["target_displacement_mm"] = r->finalTargetDisplacementMm;
                q["time_median_run"] = mr;
            }
            pts.push_back(q);
        }
        j["points"] = pts;
        j["csv"] = csv;
        j["png"] = png;
        std::printf("%s\n", j.dump().c_str());
        return 0;
    }
    std::printf(
        "Time budget: scenario %s, workflow %s, strategy %s, calibration %s, %ld trials per point "
        "(seeds %llu..%llu); medians over the runs ok\n\n",
        scenario.name.c_str(), toString(params.workflow), toString(params.strategy),
        toString(calibration), trials, first, first + static_cast<unsigned long long>(trials) - 1);
    std::printf("%-20s %9s %8s %10s %11s %11s %12s\n", "tracker preset", "fraction", "ok",
                "time (s)", "angle (deg)", "entry (mm)", "target (mm)");
    for (const Point& pt : points)
        std::printf("%-20s %9s %8s %10.2f %11.4f %11.4f %12.4f\n", pt.preset.c_str(),
                    significant(pt.fraction, 3).c_str(),
                    (std::to_string(pt.m.ok) + "/" + std::to_string(pt.m.runs.size())).c_str(),
                    pt.m.simTimeS.median, pt.m.angleErrorDeg.median, pt.m.entryErrorMm.median,
                    pt.m.targetDisplacementMm.median);
    std::printf(
        "\nWhere the time goes (s; readings by purpose with (readings/OK samples), then motions "
        "and the rest):\n");
    for (const Point& pt : points) {
        std::printf("%-20s %9s mean        %s\n", pt.preset.c_str(),
                    significant(pt.fraction, 3).c_str(),
                    breakdownText(meanBreakdown(pt.m)).c_str());
        if (const RunResult* r = medianRun(pt.m))
            std::printf("%-20s %9s median run  %s (%.2f s)\n", "", "",
                        breakdownText(r->time).c_str(), r->simTimeS);
    }
    std::printf("\nThe article (Hybrid, Table I): %.1f-%.1f s; %.1f-%.1f deg, %.2f-%.2f mm\n",
                kArticleTimeMinS, kArticleTimeMaxS, kArticleAngleMinDeg, kArticleAngleMaxDeg,
                kArticleDispMinMm, kArticleDispMaxMm);
    std::printf("CSV: %s, PNG: %s\n", csv.c_str(), png.c_str());
    return 0;
}

}  // namespace vrcm::cli
