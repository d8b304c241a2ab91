#include "app/cli/Commands.h"

namespace vrcm::cli {

// Each subcommand lives in its own file (Cmd<Name>.cpp).
int cmdVersion(const Args& args);

const std::vector<Command>& commands() {
    static const std::vector<Command> all = {
        {"version", "print the version", cmdVersion},
    };
    return all;
}

}  // namespace vrcm::cli
