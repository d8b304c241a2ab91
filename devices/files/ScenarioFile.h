#pragma once
// Reading and writing scenario files (../shared/contract.md, "Scenario file"). Strict: unknown
// keys, wrong types, NaN, degenerate geometry and out-of-range starts are refused with a
// Failure (control/core/Error.h) of kind BadInput whose message names the field, e.g.
// "robot.stage.axes[2]: axes are coplanar"; a file that cannot be read is an Io Failure.
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "devices/files/Scenario.h"

namespace vrcm {

// The documented range of one numeric field (docs/scenario-format.md, "Ranges"). `path` is the
// field path with `[]` for every array element, e.g. "robot.stage.limits_mm[][]"; the bounds
// are included; `unit` is empty for plain numbers.
struct ScenarioFieldRange {
    std::string path;
    double min = 0.0;
    double max = 0.0;
    std::string unit;
};
// Every numeric field of a scenario with its range, in the order of the file.
const std::vector<ScenarioFieldRange>& scenarioFieldRanges();

// Checks every number of a scenario built in code against the same ranges a file is held to
// (the simulator does, so no caller can make it overflow or draw without bound). BadInput
// naming the field, e.g. "scenario 'x': tracker.rate_hz: must be within [0.1, 1000] Hz, got 1000000000".
Status checkScenarioRanges(const Scenario& s);

// Parses scenario JSON text (devices/files/StrictJson.h: size, NUL bytes, nesting, duplicate
// keys refused first). `origin` (a file name) prefixes messages.
Scenario parseScenario(const std::string& jsonText, const std::string& origin = "scenario");
// Loads a built-in scenario by name (resources/scenarios/NAME.json) or a file by path.
Scenario loadScenario(const std::string& nameOrPath);
// Serialises every field (defaults included) so the file can be edited and read back.
std::string scenarioToJson(const Scenario& s);
// A scenario's identity as a simulator reports it (vrcm-sim-server's HELLO, SimulatorInfo):
// FNV-1a 64 of scenarioToJson's text, 16 hex digits.
std::string scenarioHash(const std::string& scenarioJson);
// Names of the built-in scenarios.
std::vector<std::string> builtinScenarioNames();

// The tracker presets (docs/scenario-format.md): their names in table order, and the tracker
// model a preset sets (latency and dropouts at their defaults, no metal). An unknown name is a
// BadInput Failure listing the known ones.
std::vector<std::string> trackerPresetNames();
TrackerSpec trackerPreset(const std::string& name);

}  // namespace vrcm
