#pragma once
// What `vrcm run` reports of a finished run: the contract's JSON object (../shared/contract.md,
// "The command line"; written by runResultJson, devices/session/SessionLog.h, field order exactly
// the contract's) and the status the exit code follows. A figure that is not a finite number is
// written as JSON null, never as a made-up number, and a run whose figures are not all finite
// cannot be "ok": its status becomes "non-finite" (exit code 1), converged false, and the message
// names the fields.
#include <string>

#include "control/workflow/RunTypes.h"

namespace vrcm::cli {

struct RunReport {
    std::string json;     // one line, no newline
    std::string status;   // the contract's status, or "non-finite"
    std::string message;  // why the run stopped (empty for ok)
    bool converged = false;
    bool ok = false;      // exit code 0
};

RunReport reportRun(const RunResult& r);

}  // namespace vrcm::cli
