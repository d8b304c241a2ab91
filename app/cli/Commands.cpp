#include "app/cli/Commands.h"

namespace vrcm::cli {

// Each subcommand lives in its own file (Cmd<Name>.cpp).
int cmdVersion(const Args& args);
int cmdScenario(const Args& args);
int cmdCalibrate(const Args& args);
int cmdRun(const Args& args);

const std::vector<Command>& commands() {
    static const std::vector<Command> all = {
        {"version", "print the version", cmdVersion},
        {"scenario", "show, export or list scenarios", cmdScenario},
        {"calibrate", "pivot, spin or stage calibration in the simulator", cmdCalibrate},
        {"run", "one simulated needle placement (workflow, strategy, metrics)", cmdRun},
    };
    return all;
}

}  // namespace vrcm::cli
