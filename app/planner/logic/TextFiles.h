#pragma once
// Small text helpers of the planner's logic: a whole text file read in one piece (an Io error
// naming the path), a path's file name, text escaped for rich-text labels. Files are written
// with devices/files/AtomicFile.h (never a partial file).
#include <string>

#include "control/core/Error.h"

namespace vrcm {

Result<std::string> readTextFile(const std::string& path);

// The file name of a path without its folders ("calibration.json").
std::string fileNameOf(const std::string& path);

// Text for rich-text labels: &, <, > and quotes escaped.
std::string htmlEscaped(const std::string& text);

}  // namespace vrcm
