#include "app/cli/Commands.h"

namespace vrcm::cli {

// Each subcommand lives in its own file (Cmd<Name>.cpp).
int cmdVersion(const Args& args);
int cmdScenario(const Args& args);
int cmdCalibrate(const Args& args);
int cmdRun(const Args& args);
int cmdTable1(const Args& args);
int cmdLandscape(const Args& args);
int cmdMontecarlo(const Args& args);
int cmdPropagate(const Args& args);

const std::vector<Command>& commands() {
    static const std::vector<Command> all = {
        {"version", "print the version", cmdVersion},
        {"scenario", "show, export or list scenarios", cmdScenario},
        {"calibrate", "pivot, spin or stage calibration in the simulator", cmdCalibrate},
        {"run", "one simulated needle placement (workflow, strategy, metrics)", cmdRun},
        {"table1", "the article's Table I beside ours (three sets x three workflows)", cmdTable1},
        {"landscape", "a heuristic over the alpha-beta grid (CSV, heat map, sweeps)", cmdLandscape},
        {"montecarlo", "many seeded runs: statistics, histograms", cmdMontecarlo},
        {"propagate", "error propagation of the heuristics at a pose", cmdPropagate},
    };
    return all;
}

}  // namespace vrcm::cli
