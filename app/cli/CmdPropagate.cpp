// `vrcm propagate`: first-order error propagation of the heuristics at a pose, with a Monte
// Carlo check, for the scenario's tracker noise.
//   vrcm propagate --scenario FILE [--alpha DEG --beta DEG] [--trials N] [--seed N] [--json]
// The pose is the scenario's start (or the given angles) with the Cartesian stage where it puts
// the tip on the entry, so both the cross product and the distance metric are meaningful there.
#include <cmath>
#include <cstdio>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "control/heuristic/ErrorPropagation.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm::cli {

namespace {

}  // namespace

int cmdPropagate(const Args& args) {
    std::string scenarioArg;
    std::optional<double> alpha, beta;
    long trials = 20000;
    unsigned long long seed = 1;
    bool json = false;
    Scenario s;
    try {
        std::optional<unsigned long long> mcSeed;
        Options o("propagate", "Usage: vrcm propagate --scenario NAME|FILE [options]",
                  "First-order error propagation sigma_f^2 = sum_i (df/dx_i)^2 sigma_i^2 of the cross product\n"
                  "and the distance metric at a pose, for the scenario's tracker noise, beside a Monte Carlo\n"
                  "estimate. Readings x_i: the sensor pose's translation and rotation noise (tip and base\n"
                  "move together), and, as the article writes it, independent noise on each coordinate of\n"
                  "tip and base (sigma = position_rms / sqrt(3)).");
        o.text("--scenario", "S", "built-in scenario name or scenario file", scenarioArg).required();
        o.number("--alpha", "A", "joint angle alpha in degrees (default: the scenario's start)", alpha);
        o.number("--beta", "B", "joint angle beta in degrees (with --alpha)", beta);
        o.integer("--trials", "N", "Monte Carlo samples (default 20000)", trials, 2, 10000000);
        o.seed("--seed", "N", "Monte Carlo seed (default 1)", mcSeed);
        o.flag("--json", "one JSON object", json);
        if (!o.parse(args)) return 0;
        if (mcSeed) seed = *mcSeed;
        if (alpha.has_value() != beta.has_value()) badArgs("--alpha and --beta go together");
        s = loadScenario(scenarioArg);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm propagate: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    JointValues j = simStartJoints(s.robot);
    if (alpha) {
        j.alphaDeg = *alpha;
        j.betaDeg = *beta;
    }
    Plan plan;
    plan.entryMm = s.plan.entryMm;
    plan.targetMm = s.plan.targetMm;
    // Put the tip on the entry (translate the stage): the distance metric's operating point.
    Pose sensor = simSensorToTracker(s.robot, j);
    const Pose rcm = simRcmToTracker(s.robot, j);
    ControllerKnowledge k;
    k.tipInSensorMm = sensor.inverse() * (rcm * simTipInRcm(s.robot, 0.0));
    k.baseInSensorMm = sensor.inverse() * (rcm * simBaseInRcm(s.robot, 0.0));
    sensor.translation() += plan.entryMm - sensor * k.tipInSensorMm;
    const NeedleMeasurement n = measureNeedle(sensor, k);
    const double pos = s.tracker.positionRmsMm, ori = s.tracker.orientationRmsDeg;
    const double angle = angleBetweenDeg(n.direction(), plan.direction());

    nlohmann::ordered_json out;
    out["scenario"] = s.name;
    out["alpha_deg"] = j.alphaDeg;
    out["beta_deg"] = j.betaDeg;
    out["angle_deg"] = angle;
    out["position_rms_mm"] = pos;
    out["orientation_rms_deg"] = ori;
    if (!json) {
        std::printf("error propagation: scenario %s, alpha %.2f beta %.2f deg (angle to the path %.2f deg),\n"
                    "tip on the entry; tracker %s: %.3g mm RMS, %.3g deg RMS; %ld Monte Carlo samples\n\n",
                    s.name.c_str(), j.alphaDeg, j.betaDeg, angle, s.tracker.preset.c_str(), pos, ori, trials);
        std::printf("%-20s %12s %14s %14s %16s\n", "function", "value", "sigma 1st ord", "sigma MC",
                    "sigma indep.xyz");
    }
    for (HeuristicFunction f : {HeuristicFunction::CrossRaw, HeuristicFunction::CrossNormalised,
                                HeuristicFunction::TipToEntry, HeuristicFunction::LineToTarget}) {
        const PropagationReport rep = propagate(f, sensor, k, plan, pos, ori, static_cast<int>(trials), seed);
        const double indep = sigmaIndependentCoordinates(f, n, plan, pos / std::sqrt(3.0));
        if (json) {
            out["functions"][toString(f)] = {{"value", rep.value},
                                             {"sigma_first_order", rep.sigmaFirstOrder},
                                             {"sigma_monte_carlo", rep.sigmaMonteCarlo},
                                             {"mean_monte_carlo", rep.meanMonteCarlo},
                                             {"sigma_independent_coordinates", indep}};
        } else {
            std::printf("%-20s %12.5g %14.5g %14.5g %16.5g\n", toString(f), rep.value, rep.sigmaFirstOrder,
                        rep.sigmaMonteCarlo, indep);
        }
    }
    if (json) {
        std::printf("%s\n", out.dump().c_str());
    } else {
        std::printf("\nThe cross product sees only the rotation noise (tip and base move together under\n"
                    "translation noise); d and d_normal take the full position noise. At d = 0 (tip exactly\n"
                    "on the entry) d is not differentiable: its first-order sigma is 0 and only the Monte\n"
                    "Carlo figure (a chi distribution's) is meaningful.\n");
    }
    return 0;
}

}  // namespace vrcm::cli
