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
    std::string scenarioArg, csv, png, sweepPng;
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

    // Alpha sweeps at beta = 5 and 50 deg, 0.25 deg resolution.
    std::vector<LineSeries> sweeps;
    std::vector<double> sweepMin;
    const std::vector<double> sweepAxis = axisByStep(-180.0, 0.25, 1441);
    for (double beta : {5.0, 50.0}) {
        const HeuristicMap sweep = heuristicMap(needle, plan, spec, sweepAxis, {beta});
        LineSeries s;
        s.x = sweepAxis;
        s.y = sweep.values;
        double mn = HUGE_VAL;
        for (double y : s.y) mn = std::min(mn, y);
        char full[96];
        std::snprintf(full, sizeof full, "beta = %g deg (min %.3g)", beta, mn);
        s.name = full;
        sweepMin.push_back(mn);
        sweeps.push_back(std::move(s));
    }

    const std::string what = kind == HeuristicKind::Distance
                                 ? "distance metric d_normal (mm)"
                                 : (raw ? "cross product |(base-tip) x (entry-target)| (mm^2)"
                                        : "normalised cross product (sin of angle)");
    std::vector<std::pair<double, double>> marks, wrongMarks;
    for (const MapMinimum& x : minima) (x.wrongWay ? wrongMarks : marks).emplace_back(x.alphaDeg, x.betaDeg);
    try {
        writeFileAtomically(csv, os.str()).orThrow();
        writeHeatMapPng(png, axis, axis, map.values, scenario.name + ": " + what + " over alpha and beta",
                        "alpha (deg)", "beta (deg)", what, marks, wrongMarks);
        writeLinePlotPng(sweepPng, sweeps, scenario.name + ": " + what + " versus alpha",
                         "alpha (deg)", what);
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
    std::printf("alpha sweep minima: beta = 5 deg: %.4g, beta = 50 deg: %.4g\n", sweepMin[0], sweepMin[1]);
    std::printf("files: %s, %s, %s\n", csv.c_str(), png.c_str(), sweepPng.c_str());
    return 0;
}

}  // namespace vrcm::cli
