// `vrcm landscape`: a heuristic over the alpha-beta grid (the article's Figure 6) and its
// alpha sweeps at beta = 5 and 50 deg (Figure 5), computed noise-free from the scenario's
// kinematics and true tool transform.
//   vrcm landscape --scenario FILE [--heuristic cross|distance] [--step DEG] [--raw]
//                  [--csv FILE] [--png FILE] [--sweep-png FILE]
// cross: the normalised cross product sin(theta) (or, with --raw, |(base - tip) x (entry -
// target)| in mm^2). distance: d_normal, the target's distance from the needle line, with the
// Cartesian stage fixed where it puts the tip on the entry at the scenario's start angles
// (no compensation, so the off-fulcrum tip moves as alpha and beta change; d is in the CSV).
// The grid covers alpha, beta in [-180, 180] deg (the whole rotation space, beyond the joint
// limits). Wrong-way points (needle base toward the target) are flagged in the CSV.
// The sweeps (0.25 deg steps) go to --sweep-csv (alpha, beta, value, wrong_way, local_min:
// 1 right-way minimum, -1 wrong-way minimum, 0 none); their plot shades each sweep's wrong-way
// alpha ranges and labels only the right-way minima "min" (a wrong-way minimum is discarded
// by the search), and the summary prints each sweep's lowest right-way minimum beside the
// article's (about 0.3 at beta = 5 deg and 0.55 at beta = 50 deg, for its own geometry).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "app/cli/Plot.h"
#include "app/cli/Options.h"
#include "devices/files/AtomicFile.h"
#include "control/heuristic/HeuristicMap.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm::cli {

int cmdLandscape(const Args& args) {
    std::string scenarioArg, csv, png, sweepPng, sweepCsv;
    HeuristicKind kind = HeuristicKind::Cross;
    bool raw = false;
    double step = 2.0;
    Scenario scenario;
    try {
        Options o("landscape", "Usage: vrcm landscape --scenario NAME|FILE [options]",
                  "The heuristic over the whole alpha-beta grid as CSV and a heat map PNG (Figure 6), and\n"
                  "its alpha sweeps at beta = 5 and 50 deg as a line plot PNG (Figure 5). Noise-free, from\n"
                  "the scenario's kinematics.");
        o.text("--scenario", "S", "built-in scenario name or scenario file", scenarioArg).required();
        o.custom("--heuristic", "H",
                 "cross (default: normalised cross product, sin of the angle) |\n"
                 "distance (d_normal with the stage fixed, tip on the entry at start)",
                 [&kind](const std::string& v) {
                     const auto h = heuristicFromString(v);
                     if (!h) badArgs("--heuristic: '" + v + "' is not cross or distance");
                     kind = *h;
                 });
        o.flag("--raw", "cross: the article's raw |(base - tip) x (entry - target)| in mm^2", raw);
        o.number("--step", "DEG", "grid step (default 2, 0.1..30)", step, 0.1, 30, "deg");
        o.text("--csv", "FILE", "default landscape-SCENARIO-HEURISTIC.csv", csv);
        o.text("--png", "FILE", "heat map, default landscape-SCENARIO-HEURISTIC.png", png);
        o.text("--sweep-png", "FILE", "alpha sweeps, default landscape-SCENARIO-HEURISTIC-sweep.png", sweepPng);
        o.text("--sweep-csv", "FILE",
               "alpha sweeps with minima, default landscape-SCENARIO-HEURISTIC-sweep.csv",
               sweepCsv);
        if (!o.parse(args)) return 0;
        if (raw && kind != HeuristicKind::Cross) badArgs("--raw applies to the cross heuristic only");
        scenario = loadScenario(scenarioArg);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm landscape: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    const std::string stem = "landscape-" + scenario.name + "-" + toString(kind);
    if (csv.empty()) csv = stem + ".csv";
    if (png.empty()) png = stem + ".png";
    if (sweepPng.empty()) sweepPng = stem + "-sweep.png";
    if (sweepCsv.empty()) sweepCsv = stem + "-sweep.csv";

    // Figure 6's meaning (control/heuristic/HeuristicMap.h): the distance metric with the
    // stage fixed where it puts the tip on the entry at the start angles, no compensation.
    Plan plan;
    plan.entryMm = scenario.plan.entryMm;
    plan.targetMm = scenario.plan.targetMm;
    const JointValues j0 = simStartJoints(scenario.robot);
    HeuristicMapSpec spec;
    spec.kind = kind;
    spec.raw = raw;
    spec.tip = TipHeld::StageFixed;
    spec.startAlphaDeg = j0.alphaDeg;
    spec.startBetaDeg = j0.betaDeg;
    const NeedleAtAngles needle = [&scenario](double a, double b) { return simNeedleAt(scenario.robot, a, b); };

    const int n = static_cast<int>(std::floor(360.0 / step + 1e-9)) + 1;
    const std::vector<double> axis = axisByStep(-180.0, step, n);
    const HeuristicMap map = heuristicMap(needle, plan, spec, axis, axis);
    std::ostringstream os;
    os.precision(12);
    os << "alpha_deg,beta_deg," << (kind == HeuristicKind::Cross ? (raw ? "cross_raw_mm2" : "cross_normalised") : "d_normal_mm")
       << ",wrong_way" << (kind == HeuristicKind::Distance ? ",d_mm" : "") << "\n";
    for (int ib = 0; ib < n; ++ib)
        for (int ia = 0; ia < n; ++ia) {
            const size_t k = static_cast<size_t>(ib) * n + ia;
            os << axis[static_cast<size_t>(ia)] << ',' << axis[static_cast<size_t>(ib)] << ',' << map.values[k] << ','
               << (map.wrongWay[k] ? 1 : 0);
            if (kind == HeuristicKind::Distance) os << ',' << map.tipToEntryMm[k];
            os << '\n';
        }
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (double v : map.values) lo = std::min(lo, v), hi = std::max(hi, v);
    // Local minima of the grid (8-neighbourhood, periodic), the lowest first.
    const std::vector<MapMinimum> minima = localMinima(map, true);

    // Alpha sweeps at beta = 5 and 50 deg, 0.25 deg resolution (the article's Figure 5). The
    // article's figure shows the normalised cross product; its curves' minima are about 0.3
    // and 0.55 for its own geometry (../shared/method.md).
    struct Sweep {
        double betaDeg = 0.0;
        double articleMin = 0.0;
        HeuristicMap map;
        std::vector<MapMinimum> minima;
        MapMinimum right;
    };
    std::vector<Sweep> sweepRows;
    std::vector<LineSeries> sweeps;
    std::vector<LineDecoration> sweepMarks;
    const std::vector<double> sweepAxis = axisByStep(-180.0, 0.25, 1441);
    std::ostringstream ss;
    ss.precision(12);
    ss << "alpha_deg,beta_deg,"
       << (kind == HeuristicKind::Cross ? (raw ? "cross_raw_mm2" : "cross_normalised")
                                        : "d_normal_mm")
       << ",wrong_way,local_min\n";
    for (const auto& [beta, article] :
         {std::pair<double, double>{5.0, 0.3}, std::pair<double, double>{50.0, 0.55}}) {
        Sweep w;
        w.betaDeg = beta;
        w.articleMin = article;
        w.map = heuristicMap(needle, plan, spec, sweepAxis, {beta});
        w.minima = sweepMinima(w.map, 0, true);
        w.right = lowestRightWay(w.minima);
        LineSeries s;
        s.x = sweepAxis;
        s.y = w.map.values;
        LineDecoration d;
        d.shaded = w.map.wrongWay;
        char full[160];
        if (std::isfinite(w.right.value))
            std::snprintf(full, sizeof full, "beta = %g deg (min %.3g at alpha %.1f)", beta,
                          w.right.value, w.right.alphaDeg);
        else
            std::snprintf(full, sizeof full, "beta = %g deg (no right-way minimum)", beta);
        s.name = full;
        std::snprintf(full, sizeof full, "beta = %g deg: wrong way (discarded)", beta);
        d.shadedName = full;
        for (const MapMinimum& m : w.minima) {
            if (m.wrongWay) continue;  // discarded by the search: no "min" label
            char label[64];
            std::snprintf(label, sizeof label, "min %.3g", m.value);
            d.marks.push_back({m.alphaDeg, m.value, label});
        }
        std::vector<int> flag(sweepAxis.size(), 0);
        for (const MapMinimum& m : w.minima) {
            const auto it = std::find(sweepAxis.begin(), sweepAxis.end(), m.alphaDeg);
            if (it != sweepAxis.end())
                flag[static_cast<size_t>(it - sweepAxis.begin())] = m.wrongWay ? -1 : 1;
        }
        for (size_t i = 0; i < sweepAxis.size(); ++i)
            ss << sweepAxis[i] << ',' << beta << ',' << w.map.values[i] << ','
               << (w.map.wrongWay[i] ? 1 : 0) << ',' << flag[i] << '\n';
        sweeps.push_back(std::move(s));
        sweepMarks.push_back(std::move(d));
        sweepRows.push_back(std::move(w));
    }

    const std::string what = kind == HeuristicKind::Distance
                                 ? "distance metric d_normal (mm)"
                                 : (raw ? "cross product |(base-tip) x (entry-target)| (mm^2)"
                                        : "normalised cross product (sin of angle)");
    std::vector<std::pair<double, double>> marks, wrongMarks;
    for (const MapMinimum& x : minima) (x.wrongWay ? wrongMarks : marks).emplace_back(x.alphaDeg, x.betaDeg);
    try {
        writeFileAtomically(csv, os.str()).orThrow();
        writeFileAtomically(sweepCsv, ss.str()).orThrow();
        writeHeatMapPng(png, axis, axis, map.values, scenario.name + ": " + what + " over alpha and beta",
                        "alpha (deg)", "beta (deg)", what, marks, wrongMarks);
        writeLinePlotPng(sweepPng, sweeps, scenario.name + ": " + what + " versus alpha",
                         "alpha (deg)", what, sweepMarks);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm landscape: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    std::printf("landscape: scenario %s, %s, %d x %d grid (step %g deg), start alpha %.2f beta %.2f\n",
                scenario.name.c_str(), what.c_str(), n, n, step, j0.alphaDeg, j0.betaDeg);
    std::printf("range %.4g .. %.4g; local minima (lowest first, x on the heat map):\n", lo, hi);
    for (const MapMinimum& x : minima)
        std::printf("  alpha %7.1f  beta %7.1f  value %.4g%s\n", x.alphaDeg, x.betaDeg, x.value,
                    x.wrongWay ? "  (wrong way: discarded)" : "");
    // The sweeps' minima; the article's values are for the normalised cross product.
    const bool comparable = kind == HeuristicKind::Cross && !raw;
    std::printf("alpha sweeps (Figure 5; the plot shades each sweep's wrong-way range):\n");
    for (const Sweep& w : sweepRows) {
        if (std::isfinite(w.right.value))
            std::printf("  beta = %g deg: right-way minimum %.4g at alpha %.2f", w.betaDeg,
                        w.right.value, w.right.alphaDeg);
        else
            std::printf("  beta = %g deg: no right-way minimum", w.betaDeg);
        if (comparable) std::printf(" (article: about %.2g for its geometry)", w.articleMin);
        std::printf("\n");
        for (const MapMinimum& m : w.minima)
            if (m.wrongWay)
                std::printf(
                    "    wrong-way minimum %.4g at alpha %.2f (discarded, not a solution)\n",
                    m.value, m.alphaDeg);
    }
    std::printf("files: %s, %s, %s, %s\n", csv.c_str(), png.c_str(), sweepPng.c_str(),
                sweepCsv.c_str());
    return 0;
}

}  // namespace vrcm::cli
