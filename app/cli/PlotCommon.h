#pragma once
// Shared by the study commands (run, table1, landscape, montecarlo, propagate): strict option
// parsing (every problem is one BadArgs message naming the option; the command then exits 2
// with nothing on stdout) and the controller options they have in common.
#include <stdexcept>
#include <string>

#include "app/cli/Commands.h"
#include "control/workflow/RunTypes.h"
#include "devices/studies/Study.h"

namespace vrcm::cli {

class BadArgs : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class ArgReader {
public:
    explicit ArgReader(const Args& a) : args_(a) {}
    // The next option name ("--x"); false at the end. A bare word is refused.
    bool next(std::string& flag);
    // The value following the current option.
    std::string value(const std::string& flag);

private:
    const Args& args_;
    size_t i_ = 0;
};

unsigned long long parseUnsigned(const std::string& flag, const std::string& text);
long parseInteger(const std::string& flag, const std::string& text, long lo, long hi);
double parseNumber(const std::string& flag, const std::string& text);

// Handles --workflow, --strategy, --heuristic, --calibration and --param KEY=VALUE; returns
// false when `flag` is none of them.
bool controllerOption(const std::string& flag, ArgReader& r, RunParameters& p,
                      CalibrationMode& calibration);
// Help text for those options.
const char* controllerOptionsHelp();

// Writes `text` to `path` atomically (a temporary file renamed over it), so a failure never
// leaves a partial file. Throws BadArgs naming the path on failure.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace vrcm::cli
