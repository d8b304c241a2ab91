#pragma once
// The `vrcm` subcommands. Each takes the arguments after its own name and returns the
// process exit code: 0 ok, 1 a run that stopped, 2 bad input (with one message on stderr).
#include <string>
#include <vector>

namespace vrcm::cli {

using Args = std::vector<std::string>;

struct Command {
    const char* name;
    const char* summary;
    int (*run)(const Args& args);
};

// All subcommands, in the order `vrcm --help` lists them.
const std::vector<Command>& commands();

// A progress bar on stderr ("what [####    ]  40% (4/10)"), redrawn when the percentage
// changes; safe from several threads.
void printProgress(const char* what, int done, int total);

}  // namespace vrcm::cli
