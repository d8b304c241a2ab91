#pragma once
// Small text helpers of the planner's logic: a path's file name, and text escaped for the
// panels' rich-text labels (numbers go through control/core/Text.h).
#include <string>

namespace vrcm {

// The file name of a path without its folders ("calibration.json").
std::string fileNameOf(const std::string& path);

// Text for rich-text labels: &, <, > and quotes escaped.
std::string htmlEscaped(const std::string& text);

}  // namespace vrcm
