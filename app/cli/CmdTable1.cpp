// `vrcm table1`: the article's Table I (three sets x three workflows) with our figures beside
// the published ones: mean +- standard deviation over N seeded trials per cell.
//   vrcm table1 [--strategy S] [--trials N] [--seed N] [--csv FILE] [--threads N]
//               [--heuristic H] [--calibration C] [--param KEY=VALUE]
//               [--tracker-preset NAME] [--plan-frame tracker|world]
// With --tracker-preset the sets run with that tracker model (docs/scenario-format.md) and a
// magnitude check follows the table: each workflow's mean figures against the article's
// range, within a factor of 2.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/Options.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "control/core/Text.h"
#include "control/workflow/WorkflowPhases.h"
#include "devices/studies/Study.h"

namespace vrcm::cli {

namespace {

std::string pm(const Statistic& s, int decimals) {
    if (s.n == 0) return "n/a";
    char b[96];
    std::snprintf(b, sizeof b, "%.*f +- %.*f", decimals, s.mean, decimals, s.sd);
    return b;
}

struct Row {
    std::string label;
    std::string cells[6];  // article / ours for sets I..III
};

}  // namespace

int cmdTable1(const Args& args) {
    RunParameters params;
    params.strategy = StrategyName("fixed");  // the article's search
    CalibrationMode calibration = CalibrationMode::Simulate;
    long trials = 20, threads = 0;
    unsigned long long seed = 1;
    std::string csv, presetName, planFrameName;
    Table1Variant variant;
    try {
        std::optional<unsigned long long> firstSeed;
        Options o("table1", "Usage: vrcm table1 [options]",
                  "Runs the article's three sets (scenarios table1-set1..3: 15.6, 28.7 and 51.4 deg initial\n"
                  "deviation, FOB-2004 tracker) with the three workflows, N seeded trials per cell, and\n"
                  "prints the article's published figures beside ours (mean +- sd of the trials).");
        o.controller(params, calibration);
        o.custom("--strategy", "S", strategyHelp(params.strategy.str() + ", the article's search").c_str(),
                 [&params](const std::string& v) { params.strategy = parseStrategy(v); });
        o.custom("--workflow", "", "", [](const std::string&) {
            badArgs("--workflow: table1 always runs all three workflows");
        });
        o.integer("--trials", "N", "trials per cell (default 20; seeds SEED .. SEED+N-1)", trials, 1, 100000);
        o.seed("--seed", "N", "first seed (default 1)", firstSeed);
        o.text("--csv", "FILE", "CSV output (default table1-STRATEGY.csv in the current folder)", csv).nonEmpty();
        o.integer("--threads", "N", "worker threads (default: all cores)", threads, 1, 1024);
        std::string presets;
        for (const std::string& n : trackerPresetNames()) presets += (presets.empty() ? "" : " | ") + n;
        const std::string presetHelp =
            "run the sets with this tracker preset instead of their fob-2004:\n" + presets +
            "\n(the -field presets add a static distortion field and correlated jitter)";
        o.custom("--tracker-preset", "NAME", presetHelp.c_str(), [&](const std::string& v) {
            try {
                variant.tracker = trackerPreset(v);
            } catch (const Failure& f) {
                badArgs("--tracker-preset: " + f.error().message);
            }
            presetName = v;
        });
        o.custom("--plan-frame", "F",
                 "tracker: the plan digitised through the same tracker (the article's; default\n"
                 "with --tracker-preset) | world: the plan in the undistorted world",
                 [&](const std::string& v) {
                     if (v != "tracker" && v != "world") badArgs("--plan-frame: '" + v + "' is not tracker or world");
                     planFrameName = v;
                 });
        if (!o.parse(args)) return 0;
        if (!planFrameName.empty())
            variant.planFrame = planFrameName == "tracker" ? PlanFrame::Tracker : PlanFrame::World;
        else if (variant.tracker)
            variant.planFrame = PlanFrame::Tracker;
        if (firstSeed) seed = *firstSeed;
        RunParameters check = params;
        check.workflow = WorkflowKind::Hybrid;
        if (const Status s = validate(check); !s) badArgs(s.message());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm table1: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    if (csv.empty())
        csv = std::string("table1-") + toString(params.strategy) + (presetName.empty() ? "" : "-" + presetName) + ".csv";

    std::vector<Table1Cell> cells;
    try {
        cells = runTable1(params, calibration, static_cast<int>(trials), seed, static_cast<int>(threads),
                          [](int d, int t) { printProgress("table1", d, t); }, variant);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "\nvrcm table1: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    std::fprintf(stderr, "\n");

    auto cell = [&](int set, WorkflowKind w) -> const Table1Cell& {
        for (const Table1Cell& c : cells)
            if (c.set == set && c.workflow == w) return c;
        return cells.front();
    };

    // ---- CSV first (so a write failure is reported before anything is printed) ----
    std::ostringstream os;
    os.precision(12);
    os << "set,workflow,strategy,heuristic,calibration,trials,ok,"
          "article_initial_angle_deg,article_initial_displacement_mm,article_rotation,"
          "article_fine_rotation,article_translation,article_angle_error_deg,"
          "article_target_displacement_mm,initial_angle_deg_mean,initial_displacement_mm_mean,"
          "rotation_mean,rotation_sd,coarse_rotation_mean,coarse_rotation_sd,fine_rotation_mean,"
          "fine_rotation_sd,translation_mean,translation_sd,angle_error_deg_mean,"
          "angle_error_deg_sd,angle_error_deg_median,entry_error_mm_mean,entry_error_mm_sd,"
          "target_displacement_mm_mean,target_displacement_mm_sd,target_displacement_mm_median,"
          "sim_time_s_mean,sim_time_s_sd\n";
    for (const Table1Cell& c : cells) {
        const MonteCarloResult& m = c.ours;
        const HeuristicKind h = c.workflow == WorkflowKind::AlignMove ? HeuristicKind::Cross : params.heuristic;
        os << c.set << ',' << toString(c.workflow) << ',' << toString(params.strategy) << ','
           << toString(h) << ',' << toString(calibration) << ',' << trials << ',' << m.ok << ','
           << c.article.initialAngleDeg << ',' << c.article.initialDisplacementMm << ','
           << c.article.rotation << ',' << c.article.fineRotation << ',' << c.article.translation
           << ',' << c.article.angleErrorDeg << ',' << c.article.targetDisplacementMm << ','
           << c.initialAngleDeg.mean << ',' << c.initialDisplacementMm.mean << ','
           << m.rotationSteps.mean << ',' << m.rotationSteps.sd << ',' << c.coarseRotation.mean
           << ',' << c.coarseRotation.sd << ',' << c.fineRotation.mean << ',' << c.fineRotation.sd
           << ',' << m.translationSteps.mean << ',' << m.translationSteps.sd << ','
           << m.angleErrorDeg.mean << ',' << m.angleErrorDeg.sd << ',' << m.angleErrorDeg.median
           << ',' << m.entryErrorMm.mean << ',' << m.entryErrorMm.sd << ','
           << m.targetDisplacementMm.mean << ',' << m.targetDisplacementMm.sd << ','
           << m.targetDisplacementMm.median << ',' << m.simTimeS.mean << ',' << m.simTimeS.sd << '\n';
    }
    try {
        writeFileAtomically(csv, os.str()).orThrow();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm table1: --csv %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }

    // ---- text table in the article's layout ----
    std::vector<Row> rows;
    Row hdr{"", {"article", "ours", "article", "ours", "article", "ours"}};
    Row ia{"initial angle deviation (deg)", {}}, id{"initial target displacement (mm)", {}};
    for (int s = 1; s <= 3; ++s) {
        const Table1Cell& c = cell(s, WorkflowKind::AlignMove);
        ia.cells[2 * (s - 1)] = format("%.1f", c.article.initialAngleDeg);
        ia.cells[2 * (s - 1) + 1] = pm(c.initialAngleDeg, 1);
        id.cells[2 * (s - 1)] = format("%.1f", c.article.initialDisplacementMm);
        id.cells[2 * (s - 1) + 1] = pm(c.initialDisplacementMm, 1);
    }
    rows.push_back(hdr);
    rows.push_back(ia);
    rows.push_back(id);
    int notOk = 0;
    for (WorkflowKind w : allWorkflows()) {
        rows.push_back(Row{workflowLabel(w), {}});
        const bool hybrid = w == WorkflowKind::Hybrid;
        Row steps{hybrid ? "  rotation (coarse + fine) / translation" : "  rotation / translation steps", {}};
        Row ang{"  angle error (deg)", {}}, disp{"  target displacement (mm)", {}}, ok{"  runs ok", {}};
        for (int s = 1; s <= 3; ++s) {
            const Table1Cell& c = cell(s, w);
            const MonteCarloResult& m = c.ours;
            notOk += static_cast<int>(m.runs.size()) - m.ok;
            const int a = 2 * (s - 1), o = a + 1;
            if (hybrid) {
                steps.cells[a] = std::to_string(c.article.rotation) + "+" + std::to_string(c.article.fineRotation) +
                                 " / " + std::to_string(c.article.translation);
                steps.cells[o] = format("%.1f", c.coarseRotation.mean) + "+" + format("%.1f", c.fineRotation.mean) +
                                 " / " + format("%.1f", m.translationSteps.mean);
            } else {
                steps.cells[a] = std::to_string(c.article.rotation) + " / " + std::to_string(c.article.translation);
                steps.cells[o] = pm(m.rotationSteps, 1) + " / " + format("%.1f", m.translationSteps.mean);
            }
            ang.cells[a] = format("%.1f", c.article.angleErrorDeg);
            ang.cells[o] = pm(m.angleErrorDeg, 2);
            disp.cells[a] = format("%.2f", c.article.targetDisplacementMm);
            disp.cells[o] = pm(m.targetDisplacementMm, 2);
            ok.cells[a] = "";
            ok.cells[o] = std::to_string(m.ok) + "/" + std::to_string(m.runs.size());
        }
        rows.push_back(steps);
        rows.push_back(ang);
        rows.push_back(disp);
        rows.push_back(ok);
    }
    size_t w0 = 0, wc[6] = {0, 0, 0, 0, 0, 0};
    for (const Row& r : rows) {
        w0 = std::max(w0, r.label.size());
        for (int i = 0; i < 6; ++i) wc[i] = std::max(wc[i], r.cells[i].size());
    }
    std::printf("Table I (Boctor et al. 2004) beside ours: strategy %s, heuristic %s, calibration %s,\n"
                "%ld trials per cell (seeds %llu..%llu), mean +- sd; article: FOB tracker, fixed-step search\n",
                toString(params.strategy), toString(params.heuristic), toString(calibration), trials, seed,
                seed + static_cast<unsigned long long>(trials) - 1);
    if (variant.tracker || variant.planFrame) {
        const Scenario set1 = variant.apply(loadScenario("table1-set1"));
        const TrackerSpec& t = set1.tracker;
        std::string model = "ours: tracker " + t.preset + ", jitter " + significant(t.positionRmsMm, 3) + " mm / " +
                            significant(t.orientationRmsDeg, 3) + " deg RMS";
        model += t.jitterCorrelationS > 0 ? ", AR(1) " + significant(t.jitterCorrelationS, 3) + " s" : " (white)";
        if (t.distortion)
            model += "; static field " + significant(t.distortion->positionRmsMm, 3) + " mm / " +
                     significant(t.distortion->orientationRmsDeg, 3) + " deg RMS over " +
                     significant(t.distortion->volumeSizeMm, 3) + " mm, correlation length " +
                     significant(t.distortion->correlationLengthMm, 3) + " mm (a new field every seed)";
        std::printf("%s;\nplan %s\n", model.c_str(),
                    set1.plan.frame == PlanFrame::Tracker ? "digitised through the same tracker (plan.frame tracker)"
                                                          : "in the undistorted world (plan.frame world)");
    }
    std::printf("\n");
    std::printf("%-*s", static_cast<int>(w0), "");
    const char* sets[3] = {"Set I", "Set II", "Set III"};
    for (int s = 0; s < 3; ++s)
        std::printf(" | %-*s", static_cast<int>(wc[2 * s] + wc[2 * s + 1] + 2), sets[s]);
    std::printf("\n");
    for (const Row& r : rows) {
        std::printf("%-*s", static_cast<int>(w0), r.label.c_str());
        const bool title = r.cells[0].empty() && r.cells[1].empty() && r.label.rfind("  ", 0) != 0 && !r.label.empty();
        if (!title) {
            for (int s = 0; s < 3; ++s)
                std::printf(" | %*s  %*s", static_cast<int>(wc[2 * s]), r.cells[2 * s].c_str(),
                            static_cast<int>(wc[2 * s + 1]), r.cells[2 * s + 1].c_str());
        }
        std::printf("\n");
    }
    if (variant.tracker) {
        // Magnitude: each workflow's mean over its sets against the article's range, factor 2.
        std::printf("\nMagnitude check (mean over trials, each set; article's range over its sets; within a factor of 2):\n");
        double best = 1e300;
        WorkflowKind bestW = WorkflowKind::Hybrid;
        for (WorkflowKind w : allWorkflows()) {
            const ArticleRange ar = articleRange(w);
            bool angleOk = true, dispOk = true;
            std::string angles, disps;
            double angleSum = 0.0;
            for (int set = 1; set <= 3; ++set) {
                const MonteCarloResult& m = cell(set, w).ours;
                angles += (set > 1 ? " / " : "") + format("%.2f", m.angleErrorDeg.mean);
                disps += (set > 1 ? " / " : "") + format("%.2f", m.targetDisplacementMm.mean);
                angleOk = angleOk && withinFactor(m.angleErrorDeg.mean, ar.angleMinDeg, ar.angleMaxDeg, 2.0);
                dispOk = dispOk && withinFactor(m.targetDisplacementMm.mean, ar.displacementMinMm, ar.displacementMaxMm, 2.0);
                angleSum += m.angleErrorDeg.mean;
            }
            if (angleSum < best) {
                best = angleSum;
                bestW = w;
            }
            std::printf("  %-12s angle %s deg (article %.1f-%.1f): %s; target %s mm (article %.2f-%.2f): %s\n",
                        workflowLabel(w).c_str(), angles.c_str(), ar.angleMinDeg, ar.angleMaxDeg, angleOk ? "within" : "OUTSIDE",
                        disps.c_str(), ar.displacementMinMm, ar.displacementMaxMm, dispOk ? "within" : "OUTSIDE");
        }
        std::printf("  most accurate (smallest mean angle error over the sets): %s%s\n", workflowLabel(bestW).c_str(),
                    bestW == WorkflowKind::Hybrid ? " (as in the article)" : " (the article: Hybrid)");
        // Trial i of every cell uses the same seed, so the same field and jitter draws: the
        // workflows compare best paired, trial by trial (runs ok in both).
        for (WorkflowKind w : allWorkflows()) {
            if (w == bestW) continue;
            std::vector<double> d;
            for (int set = 1; set <= 3; ++set) {
                const std::vector<RunResult>& a = cell(set, w).ours.runs;
                const std::vector<RunResult>& b = cell(set, bestW).ours.runs;
                for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
                    if (a[i].status == RunStatus::Ok && b[i].status == RunStatus::Ok)
                        d.push_back(a[i].finalAngleErrorDeg - b[i].finalAngleErrorDeg);
            }
            if (d.size() < 2) continue;
            const Statistic st = summarize(d);
            const double se = st.sd / std::sqrt(static_cast<double>(d.size()));
            std::printf("  %s minus %s, paired over %zu trials: %+.3f +- %.3f deg (mean +- standard error)%s\n",
                        workflowLabel(w).c_str(), workflowLabel(bestW).c_str(), d.size(), st.mean, se,
                        std::abs(st.mean) < 2.0 * se ? ": not resolved" : "");
        }
    }
    std::printf("\nCSV: %s%s\n", csv.c_str(),
                notOk ? (" (" + std::to_string(notOk) + " runs did not end ok; statistics are over ok runs)").c_str() : "");
    return 0;
}

}  // namespace vrcm::cli
