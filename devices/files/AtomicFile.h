#pragma once
// Reading a file whole, and writing a file so that a failure never leaves a partial one: the text
// goes to a temporary file beside the target, which is then renamed over it. Every output file of
// the station (CSV, JSON, PNG bytes, scenario exports, calibration and plan files) is written this
// way.
#include <string>
#include <utility>
#include <vector>

#include "control/core/Error.h"

namespace vrcm {

// The whole of a (text) file, as the station's readers take it; Io "cannot read PATH" when it
// cannot be opened or read.
Result<std::string> readTextFile(const std::string& path);

// Io error naming the path when the file cannot be written; nothing is left behind then.
Status writeFileAtomically(const std::string& path, const std::string& bytes);

// Several files that belong together (a report and its images, an export and its tables): all
// are written to temporary files first, and renamed into place only when every one was
// written, so a failure leaves none of them. Io naming the path that could not be written.
Status writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& pathsAndBytes);

}  // namespace vrcm
