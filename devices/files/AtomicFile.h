#pragma once
// Writing a file so that a failure never leaves a partial one: the text goes to a temporary
// file beside the target, which is then renamed over it. Every output file of the station
// (CSV, JSON, PNG bytes, scenario exports, calibration and plan files) is written this way.
#include <string>

#include "control/core/Error.h"

namespace vrcm {

// Io error naming the path when the file cannot be written; nothing is left behind then.
Status writeFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace vrcm
