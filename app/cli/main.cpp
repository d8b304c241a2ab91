// vrcm: the headless command line. Same control/ and devices/ code as the planner.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "app/Version.h"
#include "app/cli/Commands.h"
#include "control/core/Error.h"

namespace {

void printHelp() {
    std::printf(
        "vrcm %s - Virtual Remote Center of Motion needle placement (command line)\n\n"
        "Usage: vrcm <command> [options]\n\nCommands:\n",
        VRCM_VERSION);
    for (const auto& c : vrcm::cli::commands()) std::printf("  %-12s %s\n", c.name, c.summary);
    std::printf(
        "\nRun 'vrcm <command> --help' for a command's options.\n"
        "Units: millimetres and degrees; all poses in the tracker frame.\n");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        printHelp();
        return 2;
    }
    const std::string first = argv[1];
    if (first == "--help" || first == "-h" || first == "help") {
        printHelp();
        return 0;
    }
    if (first == "--version" || first == "-V") {
        std::printf("vrcm %s\n", VRCM_VERSION);
        return 0;
    }
    for (const auto& c : vrcm::cli::commands()) {
        if (first == c.name) {
            vrcm::cli::Args args(argv + 2, argv + argc);
            try {
                return c.run(args);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "vrcm %s: %s\n", c.name, vrcm::oneLine(e.what()).c_str());
                return 2;
            }
        }
    }
    std::fprintf(stderr, "vrcm: unknown command '%s' (see 'vrcm --help')\n", vrcm::oneLine(first).c_str());
    return 2;
}
