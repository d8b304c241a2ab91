#pragma once
// The planner logic's one log path: every logic class reports what it did and what it refused
// through a LogSink (one line per call); the main window shows the lines in its log, the tests
// collect them. A sink may be empty (nothing is reported then).
#include <functional>
#include <string>

namespace vrcm {

enum class LogLevel { Info, Warning, Error };
using LogSink = std::function<void(LogLevel, const std::string&)>;

}  // namespace vrcm
